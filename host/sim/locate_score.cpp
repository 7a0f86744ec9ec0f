#include "sim/locate_score.hpp"

#include "geometry/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace sg::sim {

PoseError pose_error(const cv::Affine3d& est, const cv::Affine3d& truth) {
  PoseError e;
  e.position_m = cv::norm(est.translation() - truth.translation());
  e.rotation_rad = geometry::rotation_angle_between(truth.rotation(), est.rotation());
  return e;
}

SceneScore score_scene(const locate::LocateResult& result, const sim::SimScene& truth,
                       double match_radius_m) {
  SceneScore s;
  std::vector<const sim::SimObject*> parts;
  std::vector<int> object;  // parts[i] is truth.objects[object[i]]
  for (size_t i = 0; i < truth.objects.size(); ++i)
    if (truth.objects[i].workpiece) {
      parts.push_back(&truth.objects[i]);
      object.push_back(static_cast<int>(i));
    }
  s.workpieces = static_cast<int>(parts.size());
  std::vector<bool> taken(parts.size(), false);
  for (size_t k = 0; k < result.instances.size(); ++k) {
    const locate::Instance& in = result.instances[k];
    int best = -1;
    double best_d = match_radius_m;
    for (size_t i = 0; i < parts.size(); ++i) {
      const double d = cv::norm(in.T_cam_obj.translation() - parts[i]->T_cam_obj.translation());
      if (!taken[i] && d < best_d) {
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    if (best < 0) {
      ++s.false_detections;
      continue;
    }
    taken[static_cast<size_t>(best)] = true;
    ++s.detected;
    s.errors.push_back(pose_error(in.T_cam_obj, parts[static_cast<size_t>(best)]->T_cam_obj));
    s.errors.back().instance = static_cast<int>(k);
    s.errors.back().object = object[static_cast<size_t>(best)];
  }
  return s;
}

}  // namespace sg::sim
