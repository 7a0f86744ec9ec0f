sg_add_gtest(test_stereo_core
  SOURCES test_region_match.cpp test_triangulate.cpp test_epipolar_filter.cpp
  LIBS sg_stereo sg_calib
  LABELS unit)

sg_add_gtest(test_stereo_middlebury
  SOURCES test_middlebury.cpp
  LIBS sg_stereo sg_features
  LABELS unit)

sg_add_gtest(test_stereo_sim
  SOURCES test_sim_triangulation.cpp
  LIBS sg_stereo sg_sim sg_features
  LABELS unit)
