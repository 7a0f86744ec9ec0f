sg_add_gtest(test_calib
  SOURCES test_calib_real.cpp test_calib_generated.cpp test_calibration_yaml.cpp test_handeye.cpp
  LIBS sg_calib sg_sim
  LABELS unit)

sg_add_gtest(test_calib_cli
  SOURCES test_bad_input_cli.cpp
  LIBS sg_calib sg_sim
  LABELS integration)
