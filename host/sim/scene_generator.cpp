#include "sim/scene_generator.hpp"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace sg::sim {
namespace {

class Rand {
 public:
  explicit Rand(uint64_t seed) : g_(seed) {}
  double uni(double a, double b) {
    return a + (b - a) * (static_cast<double>(g_() >> 11) * (1.0 / 9007199254740992.0));
  }
  int integer(int a, int b) {
    return a + static_cast<int>(g_() % static_cast<uint64_t>(b - a + 1));
  }

 private:
  std::mt19937_64 g_;
};

cv::Matx33d rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

cv::Matx33d rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {1, 0, 0, 0, c, -s, 0, s, c};
}

// Projected bounding rectangle of an object's 8 box corners in one camera; false if any corner
// falls outside the image shrunk by `margin` or behind the camera.
bool project_box(const calib::StereoCalibration& c, const SimObject& o, bool right, int margin,
                 cv::Rect2d* box) {
  std::vector<cv::Point3d> pts;
  const cv::Vec3d h = o.size * 0.5;
  for (int i = 0; i < 8; ++i) {
    const cv::Vec3d p((i & 1) ? h[0] : -h[0], (i & 2) ? h[1] : -h[1], (i & 4) ? h[2] : -h[2]);
    pts.emplace_back(o.T_cam_obj * p);
  }
  cv::Affine3d T =
      right ? cv::Affine3d(cv::Matx33d(c.R), cv::Vec3d(c.T)) : cv::Affine3d::Identity();
  for (auto& p : pts) {
    p = T * cv::Vec3d(p);
    if (p.z < 0.05) return false;
  }
  std::vector<cv::Point2d> px;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), right ? c.K2 : c.K1,
                    right ? c.D2 : c.D1, px);
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  bool inside = true;
  for (const auto& q : px) {
    x0 = std::min(x0, q.x);
    y0 = std::min(y0, q.y);
    x1 = std::max(x1, q.x);
    y1 = std::max(y1, q.y);
    if (q.x < margin || q.y < margin || q.x > c.image_size.width - 1 - margin ||
        q.y > c.image_size.height - 1 - margin)
      inside = false;
  }
  if (box) *box = cv::Rect2d(x0, y0, x1 - x0, y1 - y0);
  return inside;
}

}  // namespace

SimScene generate_scene(const calib::StereoCalibration& calib, const TextureSet& textures,
                        const SceneOptions& opt, uint64_t seed) {
  Rand rnd(seed * 6364136223846793005ull + 1442695040888963407ull);
  SimScene s;
  s.seed = seed;
  s.noise_sigma = opt.noise_sigma;
  s.blur_sigma = opt.blur_sigma;

  // Table: the optical axis meets it at distance d0, pitched down by phi from the horizontal.
  const double phi = rnd.uni(opt.min_tilt_deg, opt.max_tilt_deg) * CV_PI / 180.0;
  const double d0 = rnd.uni(opt.min_table_distance, opt.max_table_distance);
  const cv::Vec3d n(0, -std::cos(phi), -std::sin(phi));  // table up, camera frame
  const cv::Vec3d x(1, 0, 0);
  const cv::Vec3d y = n.cross(x);
  cv::Matx33d R_ct(x[0], y[0], n[0], x[1], y[1], n[1], x[2], y[2], n[2]);
  R_ct = R_ct * rot_z(rnd.uni(-0.3, 0.3));
  s.T_cam_table = cv::Affine3d(R_ct, cv::Vec3d(0, 0, d0));
  s.table_size = {1.4, 1.0};

  const std::vector<std::string> surfaces =
      opt.surface_textures.empty() ? textures.names() : opt.surface_textures;
  for (const auto& nm : surfaces) textures.require(nm);
  std::vector<std::string> free_names;
  for (const auto& nm : surfaces) {
    bool used = false;
    for (const auto& w : opt.workpieces) used = used || w.texture == nm;
    if (!used) free_names.push_back(nm);
  }
  if (free_names.empty()) free_names = surfaces;
  auto pick = [&](const std::vector<std::string>& v) {
    return v[static_cast<size_t>(rnd.integer(0, static_cast<int>(v.size()) - 1))];
  };
  s.table_texture = pick(free_names);
  s.background_texture = pick(free_names);

  if (opt.vary_lighting) {
    s.light.direction =
        cv::normalize(cv::Vec3d(rnd.uni(-0.6, 0.6), rnd.uni(0.4, 1.0), rnd.uni(0.0, 0.8)));
    s.light.ambient = rnd.uni(0.35, 0.55);
    s.light.diffuse = rnd.uni(0.45, 0.7);
    s.light.gain_left = rnd.uni(0.9, 1.1);
    s.light.gain_right = s.light.gain_left * rnd.uni(0.95, 1.05);
  }

  std::vector<WorkpieceSpec> work = opt.workpieces;
  for (int i = 0; i < opt.random_workpieces; ++i) {
    WorkpieceSpec w;
    w.shape = rnd.uni(0, 1) < 0.5 ? Shape::box : Shape::cylinder;
    const double a = rnd.uni(opt.min_size, opt.max_size), b = rnd.uni(opt.min_size, opt.max_size);
    w.size = w.shape == Shape::box ? cv::Vec3d(a, b, rnd.uni(opt.min_size, opt.max_size * 0.7))
                                   : cv::Vec3d(a, a, rnd.uni(opt.min_size, opt.max_size));
    w.texture = pick(surfaces);
    work.push_back(w);
  }

  const cv::Matx33d Kinv = cv::Matx33d(calib.K1).inv();
  std::vector<cv::Rect2d> work_boxes;
  auto place = [&](SimObject o, bool is_work) -> bool {
    for (int attempt = 0; attempt < 200; ++attempt) {
      const double u = rnd.uni(0.12, 0.88) * calib.image_size.width;
      const double v = rnd.uni(0.15, 0.88) * calib.image_size.height;
      const cv::Vec3d ray = Kinv * cv::Vec3d(u, v, 1);
      const double denom = ray.dot(n);
      if (std::abs(denom) < 1e-6) continue;
      const double t = s.T_cam_table.translation().dot(n) / denom;
      if (t <= 0) continue;
      const cv::Vec3d foot = ray * t;
      // A leaning workpiece rests on its lower edge along x: its centre that edge's height up.
      const double lean = is_work ? opt.workpiece_lean_deg * CV_PI / 180 : 0.0;
      const cv::Vec3d centre =
          foot + n * (0.5 * o.size[1] * std::sin(lean) + 0.5 * o.size[2] * std::cos(lean));
      const double dist = cv::norm(centre);
      if (dist < opt.min_distance || dist > opt.max_distance) continue;
      const double r = 0.5 * std::hypot(o.size[0], o.size[1]);
      bool clash = false;
      for (const auto& other : s.objects) {
        const cv::Vec3d oc = other.T_cam_obj.translation();
        const cv::Vec3d dv = (centre - n * (0.5 * o.size[2])) - (oc - n * (0.5 * other.size[2]));
        if (cv::norm(dv) < r + 0.5 * std::hypot(other.size[0], other.size[1]) + 0.005) clash = true;
      }
      if (clash) continue;
      o.T_cam_obj = cv::Affine3d(R_ct * rot_z(rnd.uni(0, 2 * CV_PI)) * rot_x(lean), centre);
      cv::Rect2d bl;
      const bool in_left = project_box(calib, o, false, 8, &bl);
      const bool in_right = project_box(calib, o, true, 8, nullptr);
      if (is_work && !(in_left && in_right)) continue;
      if (!is_work && !opt.occlude_workpieces) {
        bool occludes = false;
        for (size_t i = 0; i < work_boxes.size(); ++i) {
          const double wd = cv::norm(s.objects[i].T_cam_obj.translation());
          if (dist < wd + 0.5 * cv::norm(o.size) && (bl & work_boxes[i]).area() > 0)
            occludes = true;
        }
        if (occludes) continue;
      }
      if (is_work) work_boxes.push_back(bl);
      s.objects.push_back(o);
      return true;
    }
    return false;
  };

  for (size_t i = 0; i < work.size(); ++i) {
    SimObject o;
    o.name = "workpiece" + std::to_string(i);
    o.shape = work[i].shape;
    o.size = work[i].size;
    o.texture = work[i].texture;
    o.texel_m = 0.0004;
    o.workpiece = true;
    if (!place(o, true))
      throw std::runtime_error("scene generator: cannot place " + o.name + " (seed " +
                               std::to_string(seed) + ")");
  }
  const int nclutter = rnd.integer(opt.min_clutter, std::max(opt.min_clutter, opt.max_clutter));
  for (int i = 0; i < nclutter; ++i) {
    SimObject o;
    o.name = "clutter" + std::to_string(i);
    o.shape = rnd.uni(0, 1) < 0.5 ? Shape::box : Shape::cylinder;
    const double a = rnd.uni(opt.min_size, opt.max_size), b = rnd.uni(opt.min_size, opt.max_size);
    o.size = o.shape == Shape::box ? cv::Vec3d(a, b, rnd.uni(opt.min_size, opt.max_size))
                                   : cv::Vec3d(a, a, rnd.uni(opt.min_size, opt.max_size));
    o.texture = pick(free_names);
    o.texel_m = rnd.uni(0.0004, 0.001);
    place(o, false);  // clutter that does not fit is left out
  }
  s.light.shadows = opt.cast_shadows;
  if (opt.max_specular > 0) {
    s.light.specular = rnd.uni(opt.min_specular, opt.max_specular);
    s.light.shininess = rnd.uni(opt.min_shininess, opt.max_shininess);
  }
  return s;
}

}  // namespace sg::sim
