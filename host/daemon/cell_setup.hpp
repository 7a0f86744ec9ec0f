// Everything a CellDaemon needs, loaded from a cell config: calibration, hand-eye, workpiece
// model, arm file, and the camera: the built-in backends plus those of the caller (the CLI adds
// `sim`, sim/sim_camera_backend.hpp, made from the cell's calibration and hand-eye).
#pragma once

#include <functional>
#include <string>

#include <opencv2/core/affine.hpp>

#include "calib/stereo_calibration.hpp"
#include "camera/make_source.hpp"
#include "daemon/cell_config.hpp"
#include "daemon/cell_daemon.hpp"

namespace sg::daemon {

// Throws std::runtime_error with one line naming the file at fault. The camera is not opened
// here (CellDeps::open_camera does it on the capture thread).
using BackendFactory = std::function<camera::ExtraBackends(
    const calib::StereoCalibration& calib, const cv::Affine3d& T_base_cam, const CellConfig&)>;
CellDeps load_cell(const CellConfig& config, const std::string& link_port,
                   const BackendFactory& extra_backends = {});

}  // namespace sg::daemon
