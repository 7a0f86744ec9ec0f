# Workpiece model and locate: YAML round trip and bad files, locate on generated scenes against
# the simulator's ground truth, the dense refinement's covariance against a Monte-Carlo spread,
# the dense alignment's face template where it is halved first, the table's tilt taken for a far
# face's, and the CLI's handling of bad
# model / calibration / hand-eye files.
sg_add_gtest(test_locate
  SOURCES model_test.cpp locate_scenes_test.cpp reasons_test.cpp calibration_sigma_test.cpp
          face_photo_test.cpp dense_pose_sigma_test.cpp guided_matching_test.cpp
          alignment_covariance_test.cpp model_views_test.cpp face_template_test.cpp
          table_prior_test.cpp
  LIBS sg_sim_locate
  LABELS unit)

find_package(nlohmann_json 3.10 REQUIRED)
sg_add_gtest(test_locate_cli
  SOURCES cli_test.cpp
  LIBS sg_sim_locate nlohmann_json::nlohmann_json
  LABELS unit)
add_dependencies(test_locate_cli stereograsp)

# The `locate:` block of cell.yaml (read by the daemon's config loader).
sg_add_gtest(test_locate_config
  SOURCES locate_config_test.cpp
  LIBS sg_daemon
  LABELS unit)

# Held-out scenes of the accuracy benchmark's varied pool, and look-alike scenes; the coarse-to-fine
# pass and the steep model views on tuning scenes; the outline candidates on scenes past the range
# they were tuned on; the plane view, the left face's seed, the joint refinement and the table's
# tilt on such scenes.
sg_add_gtest(test_locate_held_out
  SOURCES held_out_scenes_test.cpp coarse_to_fine_test.cpp outline_candidates_test.cpp
          plane_view_test.cpp left_face_seed_test.cpp joint_refine_test.cpp
          table_prior_scenes_test.cpp
          ${PROJECT_SOURCE_DIR}/tools/locate-accuracy/scene_pool.cpp
  LIBS sg_sim_locate
  LABELS unit)
target_include_directories(test_locate_held_out PRIVATE ${PROJECT_SOURCE_DIR}/tools/locate-accuracy)

# The accuracy benchmark's generated hand-eye against the truth, and the benchmark's base-frame
# errors (it runs sg-locate-accuracy on two scenes), the same views through `stereograsp handeye`.
sg_add_gtest(test_locate_accuracy
  SOURCES generated_hand_eye_test.cpp locate_accuracy_tool_test.cpp
          ${PROJECT_SOURCE_DIR}/tools/locate-accuracy/generated_hand_eye.cpp
  LIBS sg_sim_locate nlohmann_json::nlohmann_json
  SUITE_LABELS "GeneratedHandEye*" unit 300 "LocateAccuracyTool*" integration 600)
target_include_directories(test_locate_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/tools/locate-accuracy)
add_dependencies(test_locate_accuracy sg-locate-accuracy stereograsp)
