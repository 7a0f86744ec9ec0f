// The demo cell for daemon tests: a sim scene of the demo part (seed), its model, and the
// CellDeps of a daemon that watches it through the sim camera and drives the arm on `port`.
#pragma once

#include <memory>
#include <string>

#include "daemon/cell_daemon.hpp"
#include "sim/demo_cell.hpp"
#include "sim/sim_stereo_source.hpp"

namespace sg::test {

struct Cell {
  sg::sim::DemoCell cell = sg::sim::demo_cell();
  std::shared_ptr<const sg::sim::TextureSet> textures =
      std::make_shared<const sg::sim::TextureSet>();
  sg::sim::SimScene scene;
  sg::locate::WorkpieceModel model;
  explicit Cell(uint64_t seed) {
    scene = sg::sim::demo_scene(cell, *textures, seed);
    model = sg::sim::demo_model(cell, textures);
  }
  cv::Affine3d T_base_part() const { return cell.T_base_cam * scene.objects[0].T_cam_obj; }

  sg::daemon::CellDeps deps(const std::string& port, long max_frames = 0) const {
    sg::daemon::CellDeps d;
    d.arm = armfw::default_arm_config();
    d.T_base_cam = cell.T_base_cam;
    d.link_port = port;
    d.status_line = false;
    d.locator = std::make_unique<sg::locate::Locator>(model, cell.rig, cell.T_base_cam);
    d.open_camera = [this, max_frames]() {
      sg::sim::SimSourceOptions o;
      o.max_frames = static_cast<uint64_t>(max_frames);
      return std::make_unique<sg::sim::SimStereoSource>(cell.rig, textures, scene, o);
    };
    return d;
  }
};

}  // namespace sg::test
