sg_add_gtest(test_calib
  SOURCES calib_real_test.cpp calib_generated_test.cpp calibration_yaml_test.cpp handeye_test.cpp
  LIBS sg_calib sg_sim
  LABELS unit)

sg_add_gtest(test_calib_cli
  SOURCES bad_input_cli_test.cpp
  LIBS sg_calib sg_sim
  LABELS integration)
