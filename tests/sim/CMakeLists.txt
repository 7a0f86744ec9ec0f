sg_add_gtest(test_sim
  SOURCES test_renderer.cpp test_scene.cpp
  LIBS sg_sim sg_calib
  LABELS unit)
