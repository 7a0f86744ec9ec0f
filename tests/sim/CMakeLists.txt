sg_add_gtest(test_sim
  SOURCES renderer_test.cpp scene_test.cpp lighting_test.cpp
  LIBS sg_sim sg_calib
  LABELS unit)
