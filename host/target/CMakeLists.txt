# Workpiece model and locate: recognition (model matching + MSAC), stereo points in the region,
# edge centre, 6-D pose, grasp pose in the robot base frame.
sg_host_library(sg_target
  workpiece_model.cpp
  hand_eye.cpp
  recognise.cpp
  stereo_region.cpp
  pose.cpp
  align.cpp
  locator.cpp
  sim_reference.cpp
  evaluation.cpp)
target_link_libraries(sg_target PUBLIC sg_features sg_stereo sg_calib sg_sim ${OpenCV_LIBS}
  Eigen3::Eigen Threads::Threads)

# Accuracy over generated scenes, SURF_FREAK next to OpenCV peers (tools/locate-accuracy).
add_executable(sg-locate-accuracy ${PROJECT_SOURCE_DIR}/tools/locate-accuracy/main.cpp)
target_link_libraries(sg-locate-accuracy PRIVATE sg_target CLI11::CLI11 nlohmann_json::nlohmann_json)
sg_warnings(sg-locate-accuracy)
