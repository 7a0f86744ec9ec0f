// Scoring locate against the simulator's ground truth: which detections are the workpieces,
// how far off each pose is, which detections are false.
#pragma once

#include <vector>

#include "locate/locator.hpp"
#include "sim/scene.hpp"

namespace sg::sim {

struct PoseError {
  double position_m = 0;    // |t_est - t_true|
  double rotation_rad = 0;  // angle of R_true^T R_est
  int instance = -1;        // score_scene: index into LocateResult::instances
  int object = -1;          // score_scene: index into SimScene::objects of the matched workpiece
};
PoseError pose_error(const cv::Affine3d& estimate, const cv::Affine3d& truth);

struct SceneScore {
  int workpieces = 0;             // in the scene (ground truth)
  int detected = 0;               // of them with a detection within `match_radius`
  int false_detections = 0;       // detections near no workpiece
  std::vector<PoseError> errors;  // one per detected workpiece (T_cam_obj, left camera frame)
};

// A detection counts for the nearest workpiece whose origin is within match_radius_m.
SceneScore score_scene(const locate::LocateResult& result, const sim::SimScene& truth,
                       double match_radius_m = 0.03);

}  // namespace sg::sim
