sg_host_library(sg_stereo
  rectifier.cpp
  epipolar_filter.cpp
  region_match.cpp
  stereo_matcher.cpp
  triangulate.cpp
  calibration_pose_covariance.cpp)
target_link_libraries(sg_stereo PUBLIC sg_calib ${OpenCV_LIBS} Eigen3::Eigen)
