# Features: every SURF/FREAK step alone, the synthetic warp, the Oxford graf/boat sequences
# (next to OpenCV's SIFT), matching, robust models, and the CLI's handling of bad input.
sg_add_gtest(test_features
  SOURCES surf_steps_test.cpp synthetic_warp_test.cpp oxford_test.cpp matching_test.cpp
          robust_model_test.cpp evaluation_test.cpp binary_index_test.cpp
          reusable_buffer_test.cpp
  LIBS sg_features
  LABELS unit)

find_package(nlohmann_json 3.10 REQUIRED)
sg_add_gtest(test_features_cli
  SOURCES cli_test.cpp
  LIBS sg_features nlohmann_json::nlohmann_json
  LABELS unit)
add_dependencies(test_features_cli stereograsp)
