# sg_track: image-based target detection and tracking (the IATS paper): the taught target,
# detection in a frame, the tracker, pixels to pointing angles and the camera calibration, the
# tracking loop of a robotic total station, and the evaluation against a reference track.
# Production code: it never links host/sim.
sg_host_library(sg_track
  target.cpp
  target_index.cpp
  detect.cpp
  motion_predictor.cpp
  tracker.cpp
  pixel_angles.cpp
  camera_calibration.cpp
  camera_config.cpp
  pointing_controller.cpp
  range_reduction.cpp
  tracking_loop.cpp
  track_eval.cpp)
target_link_libraries(sg_track PUBLIC sg_features sg_station ${OpenCV_LIBS} Eigen3::Eigen)
