sg_add_gtest(test_stereo
  SOURCES region_match_test.cpp triangulate_test.cpp epipolar_filter_test.cpp
    calibration_pose_covariance_test.cpp
  LIBS sg_stereo sg_calib
  LABELS unit)

sg_add_gtest(test_stereo_middlebury
  SOURCES middlebury_test.cpp
  LIBS sg_stereo sg_features
  LABELS unit)

sg_add_gtest(test_stereo_sim
  SOURCES sim_triangulation_test.cpp
  LIBS sg_stereo sg_sim sg_features
  LABELS unit)
