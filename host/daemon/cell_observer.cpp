#include "daemon/cell_observer.hpp"

#include <cmath>

#include "geometry/rotation.hpp"
#include "link/arm_client.hpp"

namespace sg::daemon {
namespace {

double r6(double v) {
  return std::round(v * 1e6) / 1e6;
}

nlohmann::json vec3(const cv::Vec3d& v, double scale = 1.0) {
  return {r6(v[0] * scale), r6(v[1] * scale), r6(v[2] * scale)};
}

nlohmann::json floats(const float* v, pb_size_t n) {
  nlohmann::json a = nlohmann::json::array();
  for (pb_size_t i = 0; i < n; ++i) a.push_back(r6(v[i]));
  return a;
}

nlohmann::json telemetry_json(const armlink_Telemetry& t) {
  nlohmann::json j = {{"uptime_ms", t.uptime_ms},
                      {"state", link::state_name(t.state)},
                      {"phase", link::phase_name(t.phase)},
                      {"q", floats(t.q, t.q_count)},
                      {"q_cmd", floats(t.q_cmd, t.q_cmd_count)},
                      {"gripper_closed", t.gripper_closed},
                      {"fault", link::fault_name(t.fault)},
                      {"last_seq", t.last_seq},
                      {"rx_errors", t.rx_errors},
                      {"rx_overruns", t.rx_overruns},
                      {"motion_remaining_s", r6(t.motion_remaining_s)}};
  if (t.has_tcp) {
    const armlink_Vec3& p = t.tcp.position;
    const armlink_Quat& q = t.tcp.orientation;
    j["tcp"] = {{"position", {r6(p.x), r6(p.y), r6(p.z)}},
                {"quaternion", {r6(q.w), r6(q.x), r6(q.y), r6(q.z)}}};
  }
  return j;
}

}  // namespace

nlohmann::json pose_to_json(const cv::Affine3d& T) {
  const cv::Vec4d q = geometry::quaternion_wxyz(T.rotation());
  return {{"position", vec3(T.translation())},
          {"quaternion", {r6(q[0]), r6(q[1]), r6(q[2]), r6(q[3])}}};
}

nlohmann::json PoseEvent::to_json() const {
  const locate::Instance& in = instance;
  return {{"t", r6(t)},
          {"frame", frame},
          {"camera", pose_to_json(in.T_cam_obj)},
          {"base", pose_to_json(in.T_base_obj)},
          {"sigma_position_m", vec3(in.sigma_position)},
          {"sigma_rotation_deg", vec3(in.sigma_rotation, 180.0 / CV_PI)},
          {"inliers", in.inliers},
          {"stereo_points", in.stereo_points},
          {"reprojection_px", r6(in.reprojection_px)},
          {"pose_source", in.pose_source},
          {"joint_refined", in.joint_refined},
          {"tilt_from_table", in.tilt_from_table},
          {"found_by", in.found_by},
          {"correlation", r6(in.correlation)},
          {"lr_disagreement_px", r6(in.lr_disagreement_px)}};
}

nlohmann::json CellStatus::to_json() const {
  nlohmann::json stage = nlohmann::json::object();
  for (const auto& [k, s] : stages)
    stage[k] = {{"n", s.n},
                {"last_ms", r6(s.last_ms)},
                {"mean_ms", r6(s.mean_ms())},
                {"max_ms", r6(s.max_ms)}};
  return {{"t", r6(t)},
          {"state", state},
          {"running", running},
          {"model", model},
          {"frames", frames},
          {"frames_captured", frames_captured},
          {"frames_dropped", frames_dropped},
          {"fps", r6(fps)},
          {"camera", {{"ok", camera_ok}}},
          {"link",
           {{"up", link_up},
            {"frames_rx", link.frames_rx},
            {"frames_tx", link.frames_tx},
            {"retransmits", link.retransmits},
            {"rx_errors", link.rx_errors}}},
          {"grasps", {{"succeeded", succeeded}, {"failed", failed}}},
          {"arm", arm ? telemetry_json(*arm) : nlohmann::json(nullptr)},
          {"pose", pose ? pose->to_json() : nlohmann::json(nullptr)},
          {"stages", stage}};
}

}  // namespace sg::daemon
