# Workpiece model and locate, one file per stage (locate_stages.hpp lists them in order):
# model matching, Hough voting, a homography per candidate, stereo points in the region, edge
# centre, ECC alignment, 6-D pose, grasp pose in the robot base frame.
sg_host_library(sg_locate
  workpiece_model.cpp
  model_views.cpp
  face_rectify.cpp
  face_geometry.cpp
  reason.cpp
  model_matching.cpp
  hough_voting.cpp
  recognise.cpp
  guided_matching.cpp
  outline_quads.cpp
  outline_candidates.cpp
  plane_view.cpp
  stereo_region.cpp
  pose.cpp
  align.cpp
  align_covariance.cpp
  joint_refine.cpp
  table_prior.cpp
  face_template.cpp
  track_search.cpp
  candidate_check.cpp
  locator.cpp
  locate_option_table.cpp)

target_link_libraries(sg_locate PUBLIC sg_features sg_stereo sg_calib sg_geometry ${OpenCV_LIBS}
  Eigen3::Eigen Threads::Threads)

# Accuracy over generated scenes, SURF_FREAK next to OpenCV peers (tools/locate-accuracy).
add_executable(sg-locate-accuracy ${PROJECT_SOURCE_DIR}/tools/locate-accuracy/main.cpp
  ${PROJECT_SOURCE_DIR}/tools/locate-accuracy/generated_hand_eye.cpp
  ${PROJECT_SOURCE_DIR}/tools/locate-accuracy/scene_pool.cpp)
target_link_libraries(sg-locate-accuracy PRIVATE sg_sim_locate CLI11::CLI11 nlohmann_json::nlohmann_json)
sg_warnings(sg-locate-accuracy)
