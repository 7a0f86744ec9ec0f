// Calibration of the camera models (pixel_angles.hpp) from motorised rotations (the IATS
// paper's transfer factor i and corrections k_h, k_v, and the exact model beside them).
//
// The telescope starts aimed at a textured target (its line of sight on the target's taught
// centre, at slope distance s0 measured reflectorless); it is then turned by known angles and
// the target's pixel is measured by the tracker at each pointing. The target stays where the
// line of sight was at the start, so every sample says where a known direction appears:
//
//   linear (eqs. 7-8):  hz0 - hz_j = i (u_j - (cx + k_h)),  v0 - v_j = i (v_j - (cy + k_v))
//                       linear least squares in i, k_h, k_v
//   exact:              u_j = project(K, D, R_tel_cam, offset; telescope at (hz_j, v_j),
//                       the point s0 along (hz0, v0)); Gauss-Newton in fx, fy, the camera's
//                       three rotation angles and k1, the offset and principal point held
//
//   RotationSamples s = measure_rotations(station, camera, tracker, grid);   // the instrument
//   LinearFit lin = fit_linear(s, centre);   ExactFit ex = fit_exact(s, nominal);
#pragma once

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

#include "station/camera_client.hpp"
#include "station/total_station.hpp"
#include "track/pixel_angles.hpp"
#include "track/tracker.hpp"

namespace sg::track {

struct RotationSample {
  double hz = 0, v = 0;  // the telescope's pointing at the exposure (rad)
  cv::Point2d pixel;     // where the target's centre appeared
};

struct RotationSamples {
  double hz0 = 0, v0 = 0;  // the start: the line of sight on the target
  double s0 = 0;           // slope distance to the target (m)
  cv::Size image_size;
  std::vector<RotationSample> samples;
  int missed = 0;  // pointings where the target was not found
};

struct LinearFit {
  LinearCameraModel model;
  double sigma_rad_per_px = 0, sigma_k_h = 0, sigma_k_v = 0;  // standard deviations
  double rms_px = 0, max_px = 0;                              // residuals
};

struct ExactFit {
  ExactCameraModel model;
  double sigma_fx = 0, sigma_fy = 0, sigma_k1 = 0;
  cv::Vec3d sigma_rotation;  // rad
  double rms_px = 0, max_px = 0;
  int iterations = 0;
};

// Least squares of eqs. 7-8; needs >= 3 samples at different pointings (std::invalid_argument).
LinearFit fit_linear(const RotationSamples& s, const cv::Point2d& centre);
// Gauss-Newton from `initial` (its K's principal point, offset and D beyond k1 held).
ExactFit fit_exact(const RotationSamples& s, const ExactCameraModel& initial);

// The grid of offsets (rad) turned to: n x n from -half_span to +half_span on each axis.
struct RotationGrid {
  int n = 5;
  double half_span_hz = 0.035, half_span_v = 0.025;  // 2 and 1.4 deg: inside the TS16's view
};

// Drives the instrument: reads the start pointing and the reflectorless distance, turns to each
// grid pointing (AUT_MakePositioning), grabs a frame and tracks the target in it (whole-frame
// detection), and returns to the start. Throws station::StationError when the instrument fails,
// std::runtime_error when there is no distance or the target is not in the first frame.
RotationSamples measure_rotations(station::TotalStation& ts, station::CameraClient& camera,
                                  Tracker& tracker, const RotationGrid& grid = {},
                                  const std::function<void(const std::string&)>& log = {});

}  // namespace sg::track
