#include "sim/demo_cell.hpp"

#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "sim/default_rig.hpp"
#include "sim/workpiece_reference.hpp"

namespace sg::sim {
namespace {

cv::Affine3d look_at(const cv::Vec3d& eye, const cv::Vec3d& target) {
  const cv::Vec3d z = cv::normalize(target - eye);
  const cv::Vec3d x = cv::normalize(cv::Vec3d(0, 0, -1).cross(z));  // level camera: x horizontal
  const cv::Vec3d y = z.cross(x);
  const cv::Matx33d R(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
  return cv::Affine3d(R, eye);
}

cv::Affine3d yaw_at(double yaw, const cv::Vec3d& p) {
  return cv::Affine3d(cv::Vec3d(0, 0, yaw), p);
}

}  // namespace

DemoCell demo_cell() {
  DemoCell c;
  c.rig = sim::default_rig();
  c.T_base_cam = look_at({0.20, -0.22, 0.56}, {0.20, 0.0, 0.0});
  c.part = sim::WorkpieceSpec{};
  c.T_obj_grasp = cv::Affine3d(cv::Vec3d(CV_PI, 0, 0), cv::Vec3d(0, 0, 0));
  return c;
}

sim::SimScene demo_scene(const DemoCell& cell, const sim::TextureSet& textures, uint64_t seed) {
  std::mt19937_64 g(seed * 0x9E3779B97F4A7C15ull + 17);
  auto uni = [&](double a, double b) {
    return a + (b - a) * (static_cast<double>(g() >> 11) * (1.0 / 9007199254740992.0));
  };
  const cv::Affine3d T_cam_base = cell.T_base_cam.inv();
  sim::SimScene s;
  s.seed = seed;
  s.T_cam_table = T_cam_base;  // table surface = base z = 0
  s.table_size = {1.2, 0.9};
  s.table_texture = "home";
  s.background_texture = "starry_night";
  s.light.direction =
      T_cam_base.rotation() * cv::normalize(cv::Vec3d(uni(-0.5, 0.5), uni(-0.5, 0.5), -1.0));
  s.light.ambient = uni(0.38, 0.52);
  s.light.diffuse = uni(0.5, 0.68);
  s.light.gain_left = uni(0.92, 1.08);
  s.light.gain_right = s.light.gain_left * uni(0.97, 1.03);
  s.noise_sigma = 1.5;
  s.blur_sigma = 0.5;

  sim::SimObject w;
  w.name = "workpiece0";
  w.shape = cell.part.shape;
  w.size = cell.part.size;
  w.texture = cell.part.texture;
  w.workpiece = true;
  const cv::Vec3d p(uni(0.16, 0.24), uni(-0.06, 0.06), 0.5 * w.size[2]);
  w.T_cam_obj = T_cam_base * yaw_at(uni(0, 2 * CV_PI), p);
  s.objects.push_back(w);

  // Clutter on spots around the work area, those too close to the part left out.
  const cv::Vec2d spots[] = {
      {0.02, 0.16}, {0.38, 0.14}, {0.36, -0.13}, {0.03, -0.14}, {0.20, 0.22}};
  const char* tex[] = {"fruits", "building", "butterfly", "fruits", "building"};
  int k = 0;
  for (const auto& spot : spots) {
    const double jx = spot[0] + uni(-0.02, 0.02), jy = spot[1] + uni(-0.02, 0.02);
    if (std::hypot(jx - p[0], jy - p[1]) < 0.13 || uni(0, 1) < 0.3) continue;
    sim::SimObject o;
    o.name = "clutter" + std::to_string(k);
    o.shape = uni(0, 1) < 0.5 ? sim::Shape::box : sim::Shape::cylinder;
    const double a = uni(0.035, 0.07), h = uni(0.03, 0.08);
    o.size = o.shape == sim::Shape::box ? cv::Vec3d(a, uni(0.035, 0.07), h) : cv::Vec3d(a, a, h);
    o.texture = textures.has(tex[k % 5]) ? tex[k % 5] : s.table_texture;
    o.texel_m = uni(0.0004, 0.0009);
    o.T_cam_obj = T_cam_base * yaw_at(uni(0, 2 * CV_PI), {jx, jy, 0.5 * h});
    s.objects.push_back(o);
    ++k;
  }
  return s;
}

locate::WorkpieceModel demo_model(const DemoCell& cell,
                                  std::shared_ptr<const sim::TextureSet> textures) {
  const locate::ModelSpec spec = sim::sim_model_spec(cell.part, cell.T_obj_grasp);
  return sim::build_sim_model(std::move(textures), cell.part, spec);
}

}  // namespace sg::sim
