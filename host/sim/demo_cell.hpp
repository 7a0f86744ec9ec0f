// The simulated cell of `stereograsp demo` and of the `sim` camera backend of `stereograsp run`:
// the desktop arm at the origin of a table (base frame z up, table surface z = 0), the stereo rig
// 0.45 m to its right and 0.42 m up, looking at the point 0.20 m in front of the arm (about
// 0.62 m away), and one workpiece (the simulator's default box, 90 x 60 x 35 mm, "baboon" face)
// lying at a seeded random position and yaw inside the arm's reach, plus clutter.
//
//   sg::sim::DemoCell cell = sg::sim::demo_cell();
//   sg::sim::SimScene scene = sg::sim::demo_scene(cell, textures, seed);
//   cv::Affine3d T_base_part = cell.T_base_cam * scene.objects[0].T_cam_obj;   // ground truth
#pragma once

#include <opencv2/core/affine.hpp>

#include <memory>

#include "calib/stereo_calibration.hpp"
#include "locate/workpiece_model.hpp"
#include "sim/scene_generator.hpp"

namespace sg::sim {

struct DemoCell {
  calib::StereoCalibration rig;  // the simulator's default rig
  cv::Affine3d T_base_cam;       // hand-eye
  WorkpieceSpec part;            // the workpiece
  cv::Affine3d T_obj_grasp;      // tool pointing down (z into the part) at its centre
};

DemoCell demo_cell();

// The scene for `seed`: objects[0] is the workpiece (x 0.16..0.24 m, y -0.06..0.06 m, any yaw).
SimScene demo_scene(const DemoCell& cell, const TextureSet& textures, uint64_t seed);

// The workpiece model of the part, built from the simulator's fronto-parallel render of its face.
locate::WorkpieceModel demo_model(const DemoCell& cell, std::shared_ptr<const TextureSet> textures);

}  // namespace sg::sim
