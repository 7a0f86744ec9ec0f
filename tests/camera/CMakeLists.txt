sg_add_gtest(test_camera
  SOURCES camera_config_test.cpp frame_pairer_test.cpp libcamera_source_test.cpp files_source_test.cpp
          make_source_test.cpp
  LIBS sg_camera
  LABELS unit)
