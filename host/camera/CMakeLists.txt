# sg_camera: stereo frame sources (files, v4l2, libcamera) behind StereoSource, and the factory.
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera)
sg_host_library(sg_camera
  camera_config.cpp
  frame_pairer.cpp
  files_source.cpp
  v4l2_source.cpp
  libcamera_source.cpp
  make_source.cpp)
target_link_libraries(sg_camera PUBLIC ${OpenCV_LIBS} PRIVATE PkgConfig::LIBCAMERA Threads::Threads)
