// The demo's annotated image: the left camera image with the detected face outline, the
// recognised keypoints matched to the model, the edge centre, and the measured object axes
// (x red, y green, z blue) next to the true ones (thin, when given).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <optional>

#include "calib/stereo_calibration.hpp"
#include "daemon/cell_daemon.hpp"

namespace sg::daemon {

cv::Mat annotate(const GraspRecord& grasp, const calib::StereoCalibration& calib,
                 const std::optional<cv::Affine3d>& T_cam_true = std::nullopt);

}  // namespace sg::daemon
