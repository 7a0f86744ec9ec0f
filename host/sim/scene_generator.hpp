// Random but reproducible scenes: the same seed and options always give the same scene.
#pragma once

#include <cstdint>
#include <vector>

#include "calib/stereo_calibration.hpp"
#include "sim/scene.hpp"
#include "sim/textures.hpp"

namespace sg::sim {

struct WorkpieceSpec {
  Shape shape = Shape::box;
  cv::Vec3d size{0.09, 0.06, 0.035};  // see SimObject::size
  std::string texture = "baboon";
};

struct SceneOptions {
  std::vector<WorkpieceSpec> workpieces{WorkpieceSpec{}};  // placed first, fully visible
  int random_workpieces = 0;  // extra workpieces of random shape, size and texture
  int min_clutter = 2, max_clutter = 5;
  double min_size = 0.03, max_size = 0.12;        // object sizes (m), issue range 30-120 mm
  double min_distance = 0.4, max_distance = 0.9;  // camera to object centre (m)
  bool occlude_workpieces = false;  // allow clutter in front of a workpiece in the left image
  // Workpieces propped on one edge, leaning by this about their own x axis (resting on an edge
  // along x; a part on a shim or against another); 0: lying flat on the table. The clash test
  // between objects still uses the flat footprint.
  double workpiece_lean_deg = 0;
  bool vary_lighting = true;  // random light direction, ambient and per-camera gain
  double min_tilt_deg = 40, max_tilt_deg = 65;  // table pitched down from the horizontal
  double min_table_distance = 0.58, max_table_distance = 0.72;  // where the optical axis meets it
  double noise_sigma = 1.5;                                     // grey levels
  double blur_sigma = 0.5;                                      // px
  // Textures the table, the background and the clutter are drawn from (those a workpiece wears
  // left out when others remain). The default, the six photographs the set first had, keeps the
  // scenes of a seed as they were when textures are added; empty: every texture of the set.
  std::vector<std::string> surface_textures{"baboon", "building", "butterfly",
                                            "fruits", "home",     "starry_night"};
  // Shadows cast by the objects and the objects' highlight (Lighting::shadows, ::specular,
  // ::shininess). Off by default; when on, their draws come after everything else, so a seed's
  // layout is the same with them or without.
  bool cast_shadows = false;
  double min_specular = 0, max_specular = 0;      // highlight strength range
  double min_shininess = 40, max_shininess = 40;  // Blinn-Phong exponent range
};

// Places the table and the objects for the rig `calib` (visibility is checked in both cameras).
// Throws std::runtime_error when the workpieces cannot be placed (e.g. far too large).
SimScene generate_scene(const calib::StereoCalibration& calib, const TextureSet& textures,
                        const SceneOptions& options, uint64_t seed);

}  // namespace sg::sim
