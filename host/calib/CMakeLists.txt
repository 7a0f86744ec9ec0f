sg_host_library(sg_calib
  stereo_calibration.cpp)
target_link_libraries(sg_calib PUBLIC ${OpenCV_LIBS} Eigen3::Eigen)
