// The `sim` camera backend of `stereograsp run`: the demo cell (sim/demo_cell.hpp) rendered
// through the cell's own calibration and hand-eye, scene seed = camera.seed. The programs that
// offer it (the CLI) pass it to camera::make_source; the daemon itself never links the simulator.
//
//   camera::ExtraBackends extra{{"sim", sim::sim_camera_backend(calib, T_base_cam, 0)}};
#pragma once

#include <opencv2/core/affine.hpp>

#include "calib/stereo_calibration.hpp"
#include "camera/make_source.hpp"

namespace sg::sim {

// max_frames > 0: the camera stops delivering (hangs) after that many frames.
camera::SourceMaker sim_camera_backend(const calib::StereoCalibration& calib,
                                       const cv::Affine3d& T_base_cam, long max_frames);

}  // namespace sg::sim
