#include "emu_scene.hpp"

#include <cmath>

#include "sim/ray_cast.hpp"

namespace sg::station_emu {

cv::Vec3d s_to_w(const cv::Vec3d& p) {
  return {p[0], -p[1], p[2]};
}

EmuScene::EmuScene(const EmuConfig& config) : cfg_(config) {}

cv::Vec3d EmuScene::target_position(double t) const {
  const cv::Vec3d d = cfg_.rail_end - cfg_.rail_start;
  const double len = cv::norm(d);
  const double s = cfg_.script.at(t);
  return len > 0 ? cfg_.rail_start + d * (s / len) : cfg_.rail_start;
}

sim::SimScene EmuScene::world_at(double t) const {
  sim::SimScene w;
  w.seed = 1;
  w.T_cam_table = cv::Affine3d(cv::Matx33d::eye(), cv::Vec3d(0, 0, cfg_.ground_z));
  w.table_size = {2000.0, 2000.0};
  w.table_texture = "home";
  w.table_texel_m = 0.01;
  w.background_texture = "starry_night";
  w.noise_sigma = 1.5;
  w.blur_sigma = 0.5;

  const cv::Vec3d c = s_to_w(target_position(t));
  // Large face (+z of the box) towards the instrument, horizontally; y down, x = y cross z.
  cv::Vec3d z(-c[0], -c[1], 0.0);
  z = cv::norm(z) > 1e-9 ? z / cv::norm(z) : cv::Vec3d(-1, 0, 0);
  const cv::Vec3d y(0, 0, -1);
  const cv::Vec3d x = y.cross(z);
  const cv::Matx33d R(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
  sim::SimObject target;
  target.name = "target";
  target.shape = sim::Shape::box;
  target.size = cfg_.target_size;
  target.T_cam_obj = cv::Affine3d(R, c);
  target.texture = cfg_.target_texture;
  target.texel_m = cfg_.target_texel_m;
  target.workpiece = true;
  w.objects.push_back(target);
  return w;
}

std::optional<double> EmuScene::distance_along(double hz, double v, double t) const {
  const sim::SimScene w = world_at(t);
  const cv::Vec3d dir =
      s_to_w({std::cos(hz) * std::sin(v), std::sin(hz) * std::sin(v), std::cos(v)});
  const sim::RayHit hit = sim::cast_ray(w, cv::Vec3d(0, 0, 0), dir);
  if (hit.object == sim::RayHit::kNothing || !std::isfinite(hit.t)) return std::nullopt;
  return hit.t * cv::norm(dir);
}

cv::Affine3d EmuScene::camera_in_world(double hz, double v) const {
  // Telescope axes in S: z along the sight, x towards increasing Hz (along the trunnion
  // axis), y towards increasing V (down in face I). Mirrored into W they form a proper
  // rotation.
  const double sh = std::sin(hz), ch = std::cos(hz), sv = std::sin(v), cvv = std::cos(v);
  const cv::Vec3d z = s_to_w({ch * sv, sh * sv, cvv});
  const cv::Vec3d x = s_to_w({-sh, ch, 0.0});
  const cv::Vec3d y = s_to_w({ch * cvv, sh * cvv, -sv});
  const cv::Matx33d R(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
  const cv::Vec3d centre = R * cfg_.camera.offset;
  return cv::Affine3d(R, centre);
}

sim::SimScene EmuScene::seen_from_camera(double t, double hz, double v) const {
  sim::SimScene s = world_at(t);
  const cv::Affine3d T_cam_w = camera_in_world(hz, v).inv();
  s.T_cam_table = T_cam_w * s.T_cam_table;
  for (auto& o : s.objects) o.T_cam_obj = T_cam_w * o.T_cam_obj;
  // Sunlight from above, a little from the instrument's side, fixed in the world.
  cv::Vec3d light(0.3, 0.2, -1.0);
  light /= cv::norm(light);
  s.light.direction = T_cam_w.rotation() * light;
  return s;
}

}  // namespace sg::station_emu
