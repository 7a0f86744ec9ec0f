// Ray queries against a SimScene: what a ray through the scene hits first, and where. The
// renderer draws with the same primitives, so these answers are the ground truth of the images.
#pragma once

#include <opencv2/core.hpp>

#include <limits>

#include "sim/scene.hpp"

namespace sg::sim {

struct PrimitiveHit {
  double t = std::numeric_limits<double>::infinity();  // ray parameter of the hit
  cv::Vec3d n_obj;                                     // surface normal, object frame
  double u = 0, v = 0;                                 // surface coordinates (m) for texturing
  int face = 0;
};

// Object-frame primitives: ray o + t d (t > 0), nearer than hit.t; on a hit, fills `hit`.
bool hit_box(const cv::Vec3d& o, const cv::Vec3d& d, const cv::Vec3d& half_extents,
             PrimitiveHit& hit);
bool hit_cylinder(const cv::Vec3d& o, const cv::Vec3d& d, double radius, double half_height,
                  PrimitiveHit& hit);

struct RayHit {
  static constexpr int kTable = -1, kNothing = -2;
  int object = kNothing;  // index into SimScene::objects, kTable or kNothing
  double t = std::numeric_limits<double>::infinity();
  cv::Point3d point;  // hit point, left camera frame (m)
};

// First hit of the ray origin + t * dir (left camera frame) among the objects and the table.
RayHit cast_ray(const SimScene& scene, const cv::Vec3d& origin, const cv::Vec3d& dir);

}  // namespace sg::sim
