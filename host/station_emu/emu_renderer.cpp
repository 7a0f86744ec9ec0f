#include "emu_renderer.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "sim/ray_cast.hpp"
#include "sim/textures.hpp"

namespace sg::station_emu {

namespace {

using Mip = EmuRenderer::Mip;

// Texel (x, y) of level `img` with wrapping, and its bilinear filter at (u, v): host/sim's
// textures.cpp, the wrap done with one floor per axis instead of integer division.
inline int wrap_index(double i, int n) {
  const double q = std::floor(i / n);
  int k = static_cast<int>(i - q * n);
  if (k >= n) k -= n;
  if (k < 0) k += n;
  return k;
}

inline cv::Vec3f bilinear(const cv::Mat& img, double u, double v) {
  const int w = img.cols, h = img.rows;
  u -= 0.5;
  v -= 0.5;
  const double fu = std::floor(u), fv = std::floor(v);
  const float a = static_cast<float>(u - fu), b = static_cast<float>(v - fv);
  const int x0 = wrap_index(fu, w), y0 = wrap_index(fv, h);
  const int x1 = x0 + 1 == w ? 0 : x0 + 1, y1 = y0 + 1 == h ? 0 : y0 + 1;
  const auto* r0 = img.ptr<cv::Vec3f>(y0);
  const auto* r1 = img.ptr<cv::Vec3f>(y1);
  return (r0[x0] * (1 - a) + r0[x1] * a) * (1 - b) + (r1[x0] * (1 - a) + r1[x1] * a) * b;
}

// Trilinear sample, as sim::TextureSet::sample.
inline cv::Vec3f sample(const Mip& m, double u, double v, double texels_per_px) {
  const int n = static_cast<int>(m.levels.size());
  const double lod =
      texels_per_px <= 1.0 ? 0.0 : std::min(std::log2(texels_per_px), static_cast<double>(n - 1));
  const int l0 = static_cast<int>(lod);
  const int l1 = std::min(l0 + 1, n - 1);
  const float t = static_cast<float>(lod - l0);
  // 2^-l for the levels a texture can have (exact powers of two, as std::ldexp gives them).
  static constexpr double kScale[] = {
      1.0,          0.5,           0.25,           0.125,          0.0625,
      0.03125,      0.015625,      0.0078125,      0.00390625,     0.001953125,
      0.0009765625, 0.00048828125, 0.000244140625, 0.0001220703125};
  auto scale = [](int l) { return l < 14 ? kScale[l] : std::ldexp(1.0, -l); };
  const double s0 = scale(l0), o0 = 0.5 * (1 - s0);
  cv::Vec3f c = bilinear(m.levels[static_cast<size_t>(l0)], u * s0 + o0, v * s0 + o0);
  if (t > 0 && l1 != l0) {
    const double s1 = scale(l1), o1 = 0.5 * (1 - s1);
    c = c * (1 - t) + bilinear(m.levels[static_cast<size_t>(l1)], u * s1 + o1, v * s1 + o1) * t;
  }
  return c;
}

// A box prepared for this frame (host/sim's renderer.cpp `prepare`, for the left camera).
struct Box {
  const sim::SimObject* obj = nullptr;
  const Mip* tex = nullptr;
  cv::Vec3d o;        // camera centre in object coordinates
  cv::Matx33d R_oc;   // camera -> object
  cv::Matx33d R_co;   // object -> camera
  cv::Vec3d centre;   // object origin in the camera frame
  double radius = 0;  // bounding sphere
  cv::Vec3d half;
  cv::Rect roi;  // pixels whose rays can reach it
};

double lambert(const sim::Lighting& l, const cv::Vec3d& n, const cv::Vec3d& light) {
  return l.ambient + l.diffuse * std::max(0.0, -n.dot(light));
}

}  // namespace

EmuRenderer::EmuRenderer(const cv::Matx33d& K, cv::Size size, const std::string& folder)
    : K_(K), size_(size) {
  // host/sim's textures (its folder rules and its pyramids); the Mats share their pixels.
  const sim::TextureSet set(folder);
  for (const std::string& n : set.names()) tex_.emplace_back(n, Mip{set.levels(n)});

  // The warp map of the camera: one unit ray per pixel centre.
  rays_.create(size, CV_64FC3);
  const cv::Matx33d Ki = K.inv();
  for (int v = 0; v < size.height; ++v) {
    auto* r = rays_.ptr<cv::Vec3d>(v);
    for (int u = 0; u < size.width; ++u) {
      const cv::Vec3d d = Ki * cv::Vec3d(u, v, 1.0);
      r[u] = d / cv::norm(d);
    }
  }
}

const Mip* EmuRenderer::find(const std::string& name) const {
  for (const auto& [k, m] : tex_)
    if (k == name) return &m;
  std::string known;
  for (const auto& t : tex_) known += (known.empty() ? "" : ", ") + t.first;
  throw std::invalid_argument("texture '" + name + "' is not one of " + known);
}

bool EmuRenderer::has(const std::string& name) const {
  return std::any_of(tex_.begin(), tex_.end(), [&](const auto& t) { return t.first == name; });
}

std::vector<std::string> EmuRenderer::textures() const {
  std::vector<std::string> n;
  for (const auto& t : tex_) n.push_back(t.first);
  return n;
}

cv::Mat EmuRenderer::render_linear(const sim::SimScene& scene) const {
  const cv::Rect all(0, 0, size_.width, size_.height);
  std::vector<Box> boxes;
  for (const sim::SimObject& o : scene.objects) {
    if (o.shape != sim::Shape::box) continue;  // station-emu's scenes hold boxes only
    Box b;
    b.obj = &o;
    b.tex = find(o.texture);
    b.R_co = o.T_cam_obj.rotation();
    b.R_oc = b.R_co.t();
    b.centre = o.T_cam_obj.translation();
    b.o = b.R_oc * (-b.centre);
    b.radius = 0.5 * cv::norm(o.size) + 1e-6;
    b.half = o.size * 0.5;
    // The region of interest: the rectangle of the projected corners, a pixel of margin; the
    // whole image when a corner is behind the camera.
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    bool behind = false;
    for (int i = 0; i < 8; ++i) {
      const cv::Vec3d c(i & 1 ? b.half[0] : -b.half[0], i & 2 ? b.half[1] : -b.half[1],
                        i & 4 ? b.half[2] : -b.half[2]);
      const cv::Vec3d p = o.T_cam_obj * c;
      if (p[2] <= 1e-6) {
        behind = true;
        break;
      }
      const cv::Vec3d q = K_ * (p / p[2]);
      x0 = std::min(x0, q[0]);
      x1 = std::max(x1, q[0]);
      y0 = std::min(y0, q[1]);
      y1 = std::max(y1, q[1]);
    }
    if (behind) {
      b.roi = all;
    } else {
      const double lo = -1e6, hi = 1e6;  // keep the casts in range
      x0 = std::clamp(x0, lo, hi), x1 = std::clamp(x1, lo, hi);
      y0 = std::clamp(y0, lo, hi), y1 = std::clamp(y1, lo, hi);
      const int ix0 = static_cast<int>(std::floor(x0)) - 2,
                iy0 = static_cast<int>(std::floor(y0)) - 2;
      const int ix1 = static_cast<int>(std::ceil(x1)) + 2,
                iy1 = static_cast<int>(std::ceil(y1)) + 2;
      b.roi = cv::Rect(ix0, iy0, ix1 - ix0 + 1, iy1 - iy0 + 1) & all;
    }
    boxes.push_back(b);
  }
  const cv::Matx33d T_R_co = scene.T_cam_table.rotation();
  const cv::Matx33d T_R_oc = T_R_co.t();
  const cv::Vec3d T_o = T_R_oc * (-scene.T_cam_table.translation());
  const cv::Vec3d T_n = T_R_co * cv::Vec3d(0, 0, 1);
  const Mip* table_tex = find(scene.table_texture);
  const Mip* bg_tex = find(scene.background_texture);
  cv::Vec3d light = scene.light.direction;
  light = light / std::max(1e-12, cv::norm(light));
  const double table_shade = lambert(scene.light, T_n, light);
  const double pix_angle = 1.0 / K_(0, 0);
  const double half_w = 0.5 * scene.table_size[0], half_h = 0.5 * scene.table_size[1];

  cv::Mat out(size_, CV_32FC3);
  cv::parallel_for_(cv::Range(0, size_.height), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      auto* dst = out.ptr<cv::Vec3f>(v);
      const auto* ray = rays_.ptr<cv::Vec3d>(v);
      for (int u = 0; u < size_.width; ++u) {
        const cv::Vec3d& d = ray[u];
        sim::PrimitiveHit best;
        const Box* who = nullptr;
        for (const Box& b : boxes) {
          if (!b.roi.contains({u, v})) continue;
          const double tc = b.centre.dot(d);
          if (tc + b.radius <= 0) continue;
          const double dist2 = b.centre.dot(b.centre) - tc * tc;
          if (dist2 > b.radius * b.radius) continue;
          if (sim::hit_box(b.o, b.R_oc * d, b.half, best)) who = &b;
        }
        if (who) {
          const sim::SimObject& o = *who->obj;
          const cv::Vec3d n = who->R_co * best.n_obj;
          const double cosi = std::max(0.2, std::abs(n.dot(d)));
          const double fp = best.t * pix_angle / cosi / o.texel_m;
          const double off_u = 97.0 * best.face, off_v = 61.0 * best.face;
          dst[u] = sample(*who->tex, best.u / o.texel_m + off_u, best.v / o.texel_m + off_v, fp) *
                   static_cast<float>(lambert(scene.light, n, light));
          continue;
        }
        const cv::Vec3d td = T_R_oc * d;
        if (std::abs(td[2]) > 1e-12) {
          const double t = -T_o[2] / td[2];
          const double x = T_o[0] + t * td[0], y = T_o[1] + t * td[1];
          if (t > 0 && std::abs(x) <= half_w && std::abs(y) <= half_h) {
            const double cosi = std::max(0.2, std::abs(T_n.dot(d)));
            const double fp = t * pix_angle / cosi / scene.table_texel_m;
            dst[u] = sample(*table_tex, x / scene.table_texel_m, y / scene.table_texel_m, fp) *
                     static_cast<float>(table_shade);
            continue;
          }
        }
        dst[u] = sample(*bg_tex, 400 + 300 * d[0] / std::max(0.05, d[2]),
                        400 + 300 * d[1] / std::max(0.05, d[2]), 1.0) *
                 0.5f;
      }
    }
  });
  return out;
}

cv::Mat EmuRenderer::render(const sim::SimScene& scene, uint64_t frame) const {
  // host/sim's finish() for the left view: gain, blur, noise from the same seed, 8 bits.
  cv::Mat img = render_linear(scene) * (255.0 * scene.light.gain_left);
  if (scene.blur_sigma > 0) cv::GaussianBlur(img, img, {0, 0}, scene.blur_sigma);
  if (scene.noise_sigma > 0) {
    cv::Mat noise(img.size(), img.type());
    cv::RNG rng(scene.seed * 0x9E3779B97F4A7C15ull + frame * 2 + 1);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, scene.noise_sigma);
    img += noise;
  }
  cv::Mat out;
  img.convertTo(out, CV_8UC3);
  return out;
}

}  // namespace sg::station_emu
