sg_add_gtest(test_motion
  SOURCES scurve_test.cpp cartesian_line_test.cpp grasp_sequence_test.cpp servo_map_test.cpp
  LIBS armfw_core sg_arm
  LABELS unit)
