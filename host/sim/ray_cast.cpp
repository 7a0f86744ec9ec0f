#include "sim/ray_cast.hpp"

#include <algorithm>
#include <cmath>

namespace sg::sim {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

bool hit_box(const cv::Vec3d& o, const cv::Vec3d& d, const cv::Vec3d& h, PrimitiveHit& hit) {
  double tmin = -kInf, tmax = kInf;
  int axis = -1;
  double sign = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (std::abs(o[i]) > h[i]) return false;
      continue;
    }
    double t1 = (-h[i] - o[i]) / d[i], t2 = (h[i] - o[i]) / d[i];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > tmin) {
      tmin = t1;
      axis = i;
      sign = d[i] > 0 ? -1.0 : 1.0;
    }
    tmax = std::min(tmax, t2);
  }
  if (axis < 0 || tmin > tmax || tmin <= 0 || tmin >= hit.t) return false;
  const cv::Vec3d p = o + tmin * d;
  hit.t = tmin;
  hit.n_obj = {0, 0, 0};
  hit.n_obj[axis] = sign;
  hit.face = axis * 2 + (sign > 0 ? 1 : 0);
  if (axis == 0) {
    hit.u = p[1] + h[1];
    hit.v = h[2] - p[2];
  } else if (axis == 1) {
    hit.u = p[0] + h[0];
    hit.v = h[2] - p[2];
  } else {
    hit.u = p[0] + h[0];
    hit.v = p[1] + h[1];
  }
  return true;
}

bool hit_cylinder(const cv::Vec3d& o, const cv::Vec3d& d, double r, double hz, PrimitiveHit& hit) {
  bool any = false;
  const double a = d[0] * d[0] + d[1] * d[1];
  if (a > 1e-15) {
    const double b = 2 * (o[0] * d[0] + o[1] * d[1]);
    const double c = o[0] * o[0] + o[1] * o[1] - r * r;
    const double disc = b * b - 4 * a * c;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      const double z = o[2] + t * d[2];
      if (t > 0 && t < hit.t && std::abs(z) <= hz) {
        const double x = o[0] + t * d[0], y = o[1] + t * d[1];
        hit.t = t;
        hit.n_obj = {x / r, y / r, 0};
        hit.u = (std::atan2(y, x) + CV_PI) * r;
        hit.v = hz - z;
        hit.face = 0;
        any = true;
      }
    }
  }
  if (std::abs(d[2]) > 1e-15) {
    for (double zc : {hz, -hz}) {
      const double t = (zc - o[2]) / d[2];
      if (t <= 0 || t >= hit.t) continue;
      const double x = o[0] + t * d[0], y = o[1] + t * d[1];
      if (x * x + y * y > r * r) continue;
      hit.t = t;
      hit.n_obj = {0, 0, zc > 0 ? 1.0 : -1.0};
      hit.u = x + r;
      hit.v = y + r;
      hit.face = zc > 0 ? 1 : 2;
      any = true;
    }
  }
  return any;
}

RayHit cast_ray(const SimScene& scene, const cv::Vec3d& origin, const cv::Vec3d& dir_in) {
  const cv::Vec3d dir = dir_in / cv::norm(dir_in);
  RayHit out;
  PrimitiveHit best;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const SimObject& o = scene.objects[i];
    const cv::Affine3d inv = o.T_cam_obj.inv();
    const cv::Vec3d oo = inv * origin;
    const cv::Vec3d od = inv.rotation() * dir;
    const bool h = o.shape == Shape::box
                       ? hit_box(oo, od, o.size * 0.5, best)
                       : hit_cylinder(oo, od, 0.5 * o.size[0], 0.5 * o.size[2], best);
    if (h) out.object = static_cast<int>(i);
  }
  const cv::Affine3d tinv = scene.T_cam_table.inv();
  const cv::Vec3d to = tinv * origin, td = tinv.rotation() * dir;
  if (std::abs(td[2]) > 1e-12) {
    const double t = -to[2] / td[2];
    const cv::Vec3d p = to + t * td;
    if (t > 0 && t < best.t && std::abs(p[0]) <= 0.5 * scene.table_size[0] &&
        std::abs(p[1]) <= 0.5 * scene.table_size[1]) {
      best.t = t;
      out.object = RayHit::kTable;
    }
  }
  if (out.object == RayHit::kNothing) return out;
  out.t = best.t;
  const cv::Vec3d p = origin + best.t * dir;
  out.point = {p[0], p[1], p[2]};
  return out;
}

}  // namespace sg::sim
