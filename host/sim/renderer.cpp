#include "sim/renderer.hpp"

#include "sim/ray_cast.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace sg::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

cv::Mat ray_map(const cv::Mat& K, const cv::Mat& D, cv::Size size) {
  std::vector<cv::Point2d> px;
  px.reserve(static_cast<size_t>(size.area()));
  for (int v = 0; v < size.height; ++v)
    for (int u = 0; u < size.width; ++u) px.emplace_back(u, v);
  std::vector<cv::Point2d> n;
  cv::undistortPoints(
      px, n, K, D, cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  return cv::Mat(n, true).reshape(2, size.height);
}

// A primitive prepared for one camera: ray origin and rotation into the object frame.
struct Prepared {
  const SimObject* obj = nullptr;
  cv::Vec3d o;        // camera centre in object coordinates
  cv::Matx33d R_oc;   // camera -> object rotation
  cv::Matx33d R_co;   // object -> camera rotation (normals)
  cv::Vec3d centre;   // object origin in camera coordinates
  double radius = 0;  // bounding sphere
  int face_salt = 0;
};

using Hit = PrimitiveHit;

Prepared prepare(const cv::Affine3d& T_left_cam, const cv::Affine3d& T_cam_obj_left,
                 const SimObject* obj, int salt) {
  // Object pose in this camera's frame.
  const cv::Affine3d T_c_o = T_left_cam.inv() * T_cam_obj_left;
  Prepared p;
  p.obj = obj;
  p.R_co = T_c_o.rotation();
  p.R_oc = p.R_co.t();
  p.centre = T_c_o.translation();
  p.o = p.R_oc * (-p.centre);
  p.face_salt = salt;
  if (obj) p.radius = 0.5 * cv::norm(obj->size) + 1e-6;
  return p;
}

double lambert(const Lighting& l, const cv::Vec3d& n_cam, const cv::Vec3d& light_dir_cam) {
  return l.ambient + l.diffuse * std::max(0.0, -n_cam.dot(light_dir_cam));
}

// Ambient plus, when lit, Lambert's diffuse term (the point in shadow: ambient only).
double diffuse_shade(const Lighting& l, const cv::Vec3d& n_cam, const cv::Vec3d& light_dir_cam,
                     bool lit) {
  return lit ? lambert(l, n_cam, light_dir_cam) : l.ambient;
}

// Blinn-Phong highlight at a lit point with outward normal n seen along the unit ray d.
double highlight(const Lighting& l, const cv::Vec3d& n, const cv::Vec3d& light_dir_cam,
                 const cv::Vec3d& d) {
  const cv::Vec3d to_light = -light_dir_cam;
  if (l.specular <= 0 || n.dot(to_light) <= 0) return 0;
  const cv::Vec3d h = cv::normalize(to_light - d);
  return l.specular * std::pow(std::max(0.0, n.dot(h)), l.shininess);
}

// Whether the ray from camera-frame point p towards the light (-light_dir_cam) meets any of
// `prims` but `self` (the objects are convex: their own faces turned away are Lambert's job).
bool in_shadow(const std::vector<Prepared>& prims, const Prepared* self, const cv::Vec3d& p,
               const cv::Vec3d& light_dir_cam) {
  const cv::Vec3d to_light = -light_dir_cam;
  for (const auto& q : prims) {
    if (&q == self) continue;
    const cv::Vec3d c = q.centre - p;
    const double tc = c.dot(to_light);
    if (tc + q.radius <= 0 || c.dot(c) - tc * tc > q.radius * q.radius) continue;
    const cv::Vec3d o = q.R_oc * (-c), od = q.R_oc * to_light;
    PrimitiveHit h;
    const bool hit = q.obj->shape == Shape::box
                         ? hit_box(o, od, q.obj->size * 0.5, h)
                         : hit_cylinder(o, od, 0.5 * q.obj->size[0], 0.5 * q.obj->size[2], h);
    if (hit) return true;
  }
  return false;
}

}  // namespace

StereoRenderer::StereoRenderer(const calib::StereoCalibration& calib,
                               std::shared_ptr<const TextureSet> textures)
    : calib_(calib), tex_(std::move(textures)) {
  cams_[0].rays = ray_map(calib_.K1, calib_.D1, calib_.image_size);
  cams_[0].T_left_cam = cv::Affine3d::Identity();
  cams_[1].rays = ray_map(calib_.K2, calib_.D2, calib_.image_size);
  // X_r = R X_l + T  =>  T_right_left = [R|T], T_left_right = its inverse.
  cams_[1].T_left_cam = cv::Affine3d(cv::Matx33d(calib_.R), cv::Vec3d(calib_.T)).inv();
}

cv::Mat StereoRenderer::render_view(const Camera& cam, const SimScene& scene,
                                    const BoardSpec* board, const cv::Affine3d* T_cam_board,
                                    int ss) const {
  const cv::Size size = calib_.image_size;
  ss = std::max(1, ss);
  std::vector<Prepared> prims;
  if (!board)
    for (size_t i = 0; i < scene.objects.size(); ++i)
      prims.push_back(prepare(cam.T_left_cam, scene.objects[i].T_cam_obj, &scene.objects[i],
                              static_cast<int>(i)));
  const Prepared table = prepare(cam.T_left_cam, scene.T_cam_table, nullptr, 0);
  Prepared boardp;
  if (board) boardp = prepare(cam.T_left_cam, *T_cam_board, nullptr, 0);
  // The light is given in the left camera frame; express it in this camera's frame.
  cv::Vec3d ld = scene.light.direction;
  ld = ld / std::max(1e-12, cv::norm(ld));
  const cv::Vec3d light = cam.T_left_cam.rotation().t() * ld;
  const double pix_angle = 1.0 / calib_.K1.at<double>(0, 0);
  const TextureSet& tex = *tex_;
  cv::Mat out(size, CV_32FC3);

  auto shade_ray = [&](const cv::Vec3d& dir_unnorm) -> cv::Vec3f {
    const double dn = cv::norm(dir_unnorm);
    const cv::Vec3d d = dir_unnorm / dn;
    Hit best;
    const Prepared* who = nullptr;
    for (const auto& p : prims) {
      const double tc = p.centre.dot(d);
      if (tc + p.radius <= 0) continue;
      const double dist2 = p.centre.dot(p.centre) - tc * tc;
      if (dist2 > p.radius * p.radius) continue;
      const cv::Vec3d od = p.R_oc * d;
      const bool h = p.obj->shape == Shape::box
                         ? hit_box(p.o, od, p.obj->size * 0.5, best)
                         : hit_cylinder(p.o, od, 0.5 * p.obj->size[0], 0.5 * p.obj->size[2], best);
      if (h) who = &p;
    }
    if (board) {
      const cv::Vec3d od = boardp.R_oc * d;
      if (std::abs(od[2]) > 1e-12) {
        const double t = -boardp.o[2] / od[2];
        const double x = boardp.o[0] + t * od[0], y = boardp.o[1] + t * od[1];
        const double s = board->square_m;
        if (t > 0 && x >= -s && y >= -s && x <= (board->inner_cols + 2) * s &&
            y <= (board->inner_rows + 2) * s) {
          bool black = false;
          if (x >= 0 && y >= 0 && x < (board->inner_cols + 1) * s &&
              y < (board->inner_rows + 1) * s)
            black = ((static_cast<int>(std::floor(x / s)) + static_cast<int>(std::floor(y / s))) %
                     2) == 0;
          const cv::Vec3d n = boardp.R_co * cv::Vec3d(0, 0, 1);
          const double sh = lambert(scene.light, n[2] < 0 ? n : -n, light);
          const float c = static_cast<float>((black ? 0.08 : 0.92) * sh);
          return {c, c, c};
        }
      }
    }
    if (who) {
      const SimObject& o = *who->obj;
      const cv::Vec3d n = who->R_co * best.n_obj;
      const double cosi = std::max(0.2, std::abs(n.dot(d)));
      const double fp = best.t * pix_angle / cosi / o.texel_m / ss;
      const double off_u = 97.0 * best.face, off_v = 61.0 * best.face;
      const cv::Vec3f c =
          tex.sample(o.texture, best.u / o.texel_m + off_u, best.v / o.texel_m + off_v, fp);
      if (!scene.light.shadows && scene.light.specular <= 0)
        return c * static_cast<float>(lambert(scene.light, n, light));
      const bool lit = !scene.light.shadows || !in_shadow(prims, who, best.t * d, light);
      const float spec = lit ? static_cast<float>(highlight(scene.light, n, light, d)) : 0.0f;
      return c * static_cast<float>(diffuse_shade(scene.light, n, light, lit)) +
             cv::Vec3f(spec, spec, spec);
    }
    // Table plane (z = 0 of the table frame), seen from above.
    const cv::Vec3d td = table.R_oc * d;
    if (std::abs(td[2]) > 1e-12) {
      const double t = -table.o[2] / td[2];
      const double x = table.o[0] + t * td[0], y = table.o[1] + t * td[1];
      if (t > 0 && std::abs(x) <= 0.5 * scene.table_size[0] &&
          std::abs(y) <= 0.5 * scene.table_size[1]) {
        const cv::Vec3d n = table.R_co * cv::Vec3d(0, 0, 1);
        const double cosi = std::max(0.2, std::abs(n.dot(d)));
        const double fp = t * pix_angle / cosi / scene.table_texel_m / ss;
        cv::Vec3f c =
            tex.sample(scene.table_texture, x / scene.table_texel_m, y / scene.table_texel_m, fp);
        if (board) c = c * 0.35f + cv::Vec3f(0.35f, 0.35f, 0.35f);
        if (!scene.light.shadows) return c * static_cast<float>(lambert(scene.light, n, light));
        const bool lit = !in_shadow(prims, nullptr, t * d, light);
        return c * static_cast<float>(diffuse_shade(scene.light, n, light, lit));
      }
    }
    // Background: a distant wall.
    const cv::Vec3f c =
        tex.sample(scene.background_texture, 400 + 300 * d[0] / std::max(0.05, d[2]),
                   400 + 300 * d[1] / std::max(0.05, d[2]), 1.0);
    return c * 0.5f;
  };

  // Rays stay in this camera's frame: the primitives were prepared in it.
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      auto* dst = out.ptr<cv::Vec3f>(v);
      const auto* ray = cam.rays.ptr<cv::Vec2d>(v);
      for (int u = 0; u < size.width; ++u) {
        if (ss == 1) {
          dst[u] = shade_ray(cv::Vec3d(ray[u][0], ray[u][1], 1.0));
          continue;
        }
        cv::Vec3f acc(0, 0, 0);
        for (int j = 0; j < ss; ++j)
          for (int i = 0; i < ss; ++i) {
            // Sub-pixel rays by bilinear interpolation of the (smooth) ray map.
            const double su = u + (i + 0.5) / ss - 0.5, sv = v + (j + 0.5) / ss - 0.5;
            const int u0 = std::clamp(static_cast<int>(std::floor(su)), 0, size.width - 2);
            const int v0 = std::clamp(static_cast<int>(std::floor(sv)), 0, size.height - 2);
            const double a = su - u0, b = sv - v0;
            const auto& r00 = cam.rays.at<cv::Vec2d>(v0, u0);
            const auto& r01 = cam.rays.at<cv::Vec2d>(v0, u0 + 1);
            const auto& r10 = cam.rays.at<cv::Vec2d>(v0 + 1, u0);
            const auto& r11 = cam.rays.at<cv::Vec2d>(v0 + 1, u0 + 1);
            const cv::Vec2d r = (r00 * (1 - a) + r01 * a) * (1 - b) + (r10 * (1 - a) + r11 * a) * b;
            acc += shade_ray(cv::Vec3d(r[0], r[1], 1.0));
          }
        dst[u] = acc * (1.0f / static_cast<float>(ss * ss));
      }
    }
  });
  return out;
}

cv::Mat StereoRenderer::finish(const cv::Mat& linear, const SimScene& scene, double gain,
                               uint64_t noise_seed) const {
  cv::Mat img = linear * (255.0 * gain);
  if (scene.blur_sigma > 0) cv::GaussianBlur(img, img, {0, 0}, scene.blur_sigma);
  if (scene.noise_sigma > 0) {
    cv::Mat noise(img.size(), img.type());
    cv::RNG rng(noise_seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, scene.noise_sigma);
    img += noise;
  }
  cv::Mat out;
  img.convertTo(out, CV_8UC3);
  return out;
}

RenderedPair StereoRenderer::render(const SimScene& scene, uint64_t frame, int ss) const {
  // An unknown texture name is an error before any pixel is drawn (not a silent substitute).
  tex_->require(scene.table_texture);
  for (const auto& o : scene.objects) tex_->require(o.texture);
  RenderedPair p;
  const uint64_t base = scene.seed * 0x9E3779B97F4A7C15ull + frame * 2 + 1;
  p.left = finish(render_view(cams_[0], scene, nullptr, nullptr, ss), scene, scene.light.gain_left,
                  base);
  p.right = finish(render_view(cams_[1], scene, nullptr, nullptr, ss), scene,
                   scene.light.gain_right, base + 1);
  return p;
}

RenderedPair StereoRenderer::render_board(const BoardSpec& board, const cv::Affine3d& T_cam_board,
                                          const SimScene& look, uint64_t frame, int ss) const {
  RenderedPair p;
  const uint64_t base = look.seed * 0x9E3779B97F4A7C15ull + frame * 2 + 7;
  p.left = finish(render_view(cams_[0], look, &board, &T_cam_board, ss), look, look.light.gain_left,
                  base);
  p.right = finish(render_view(cams_[1], look, &board, &T_cam_board, ss), look,
                   look.light.gain_right, base + 1);
  return p;
}

}  // namespace sg::sim
