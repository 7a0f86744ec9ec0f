# The vision daemon (`stereograsp run`, `stereograsp demo`): capture and processing threads, the
# cell state machine, reachability on the host IK, the grasp over the link, structured logs.
sg_host_library(sg_daemon
  json_log.cpp
  stage_metrics.cpp
  cell_observer.cpp
  cell_config.cpp
  pose_stability.cpp
  reachability.cpp
  link_keeper.cpp
  capture_thread.cpp
  cell_daemon.cpp
  cell_setup.cpp
  emulator_process.cpp
  annotate.cpp)
target_link_libraries(sg_daemon PUBLIC sg_locate sg_camera sg_link sg_arm sg_calib
  armfw_core nlohmann_json::nlohmann_json ${OpenCV_LIBS} Threads::Threads)
