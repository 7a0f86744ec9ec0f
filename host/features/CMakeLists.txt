# Features: our SURF (Fast-Hessian + descriptor) and FREAK, OpenCV's SIFT/ORB/BRISK/AKAZE behind one
# interface, matching, robust models and the evaluation against ground-truth homographies.
sg_host_library(sg_features
  integral_image.cpp
  hessian.cpp
  fast_hessian.cpp
  surf_descriptor.cpp
  freak.cpp
  freak_pairs.cpp
  extractor.cpp
  matching.cpp
  binary_index.cpp
  robust_model.cpp
  evaluation.cpp)
target_link_libraries(sg_features PUBLIC ${OpenCV_LIBS})

# Regenerates freak_pairs.cpp from training images (see tools/freak-train/README.md).
add_executable(sg-freak-train ${PROJECT_SOURCE_DIR}/tools/freak-train/main.cpp)
target_link_libraries(sg-freak-train PRIVATE sg_features)
sg_warnings(sg-freak-train)
