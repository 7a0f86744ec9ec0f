// A synthetic scene: textured boxes and cylinders standing on a textured table, seen by a
// calibrated stereo rig. Everything is a value; poses are in the LEFT camera frame (OpenCV axes,
// metres): T_cam_obj maps object coordinates to camera coordinates.
//
// Object frames: a box is centred at its origin with half extents size/2 along x, y, z; a
// cylinder has its axis along z, centred at its origin, size = (diameter, diameter, height).
// Objects rest on the table, so their z axis is the table normal and their bottom face touches
// z = 0 of the table frame. The table frame has z pointing up, out of the table surface.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <string>
#include <vector>

#include "calib/stereo_calibration.hpp"

namespace sg::sim {

enum class Shape { box, cylinder };
const char* to_string(Shape s);

struct SimObject {
  std::string name;  // "workpiece0", "clutter3", ...
  Shape shape = Shape::box;
  cv::Vec3d size{0.08, 0.06, 0.04};  // box: x, y, z extents; cylinder: diameter, diameter, height
  cv::Affine3d T_cam_obj;            // pose in the left camera frame
  std::string texture;               // name of a texture in the TextureSet ("baboon", ...)
  double texel_m = 0.0004;           // texture texel size on the object (m)
  bool workpiece = false;            // true for the parts to grasp, false for clutter
};

// One directional light plus ambient. Diffuse light is Lambertian; with `shadows` the objects
// block it (a surface point whose ray towards the light meets another object gets ambient
// only); `specular` > 0 adds a white Blinn-Phong highlight on the objects (not the table),
// specular * max(0, n.h)^shininess, seen differently by the two cameras.
struct Lighting {
  cv::Vec3d direction{0.3, 1.0, 0.4};  // direction the light travels, camera frame (normalised)
  double ambient = 0.45;               // 0..1
  double diffuse = 0.65;               // 0..1
  double gain_left = 1.0, gain_right = 1.0;  // exposure of each camera
  bool shadows = false;                      // objects cast shadows
  double specular = 0.0;                     // highlight strength (0..1), 0 = none
  double shininess = 40.0;                   // Blinn-Phong exponent
};

struct SimScene {
  uint64_t seed = 0;
  cv::Affine3d T_cam_table;        // table surface frame (z up) in the left camera frame
  cv::Vec2d table_size{1.2, 0.9};  // extent of the table (m), centred on the table origin
  std::string table_texture = "home";
  double table_texel_m = 0.0015;
  std::string background_texture = "starry_night";
  std::vector<SimObject> objects;
  Lighting light;
  double noise_sigma = 1.5;  // Gaussian pixel noise (grey levels)
  double blur_sigma = 0.5;   // Gaussian blur (px), 0 = none
};

// Ground truth: the scene and the true calibration, in one YAML (cv::FileStorage). The file holds
// the calibration keys of calib::save_stereo_calibration at top level, so
// calib::load_stereo_calibration() also reads it, plus `seed`, `T_cam_table`, `table_size`,
// `light_*`, and `objects` (a list of {name, shape, size, T_cam_obj (4x4), texture, workpiece}).
void save_ground_truth(const std::string& path, const SimScene& scene,
                       const calib::StereoCalibration& truth);
// Reads the scene part back (throws std::runtime_error naming the file and key on bad input).
SimScene load_ground_truth(const std::string& path);

}  // namespace sg::sim
