sg_host_library(sg_calib
  stereo_calibration.cpp
  board.cpp
  calibrate_stereo.cpp
  calibration_parameters.cpp
  calibration_covariance.cpp
  calibration_report.cpp
  handeye.cpp
  hand_eye_file.cpp)
target_link_libraries(sg_calib PUBLIC sg_geometry ${OpenCV_LIBS} Eigen3::Eigen)
