// The quality check of the IATS paper's sec. 4: a tracked path against a reference of higher
// accuracy (a laser tracker).
//
//   1. the reference (t, x, y, z) is fitted by a polynomial curve of the given degree (the
//      paper: 4) along its main direction d (the first principal axis): the two coordinates
//      across d as polynomials of the coordinate u along it;
//   2. the lateral deviation of a tracked point is its offset across d from the curve at its u;
//   3. the systematic offset b (the paper's 5 mm in X, removed by hand there) is the translation
//      of the track that minimises the squared lateral deviations (Gauss-Newton, with the
//      curve's slope, so the component along d is estimated only where the curve bends; on a
//      straight path it is unobservable and reported as 0 without an uncertainty);
//   4. the deviations are reported after removing b (or with it, remove_bias = false).
// Only tracked points inside the reference's time span and its extent along d count.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sg::track {

struct TimedPoint {
  double t = 0;
  Eigen::Vector3d p;
};

// CSV with a header naming at least t, x, y, z (the track log's t,hz,v,s,x,y,z,found keeps
// rows with found = 1 and a point). Throws std::runtime_error naming the file and line.
std::vector<TimedPoint> read_points_csv(const std::string& path);

struct EvalOptions {
  int degree = 4;
  bool remove_bias = true;
};

// Bad input of evaluate_track (no overlap in time, too few points): one line.
class EvalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TrackEvaluation {
  int points = 0;  // tracked points compared
  double lateral_mean_m = 0, lateral_rms_m = 0, lateral_max_m = 0;
  Eigen::Vector3d bias_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_sigma_m = Eigen::Vector3d::Zero();
  bool bias_along_observable = false;  // the component along the main direction
  bool bias_removed = true;
  Eigen::Vector3d direction;  // main direction of the reference
  Eigen::Vector3d centroid;
  // Per compared point: u along the direction and the lateral deviation (m, after the bias).
  std::vector<double> u, lateral;
  // The curve: point at u.
  std::vector<double> coeff1, coeff2;  // polynomials across d (in u / scale)
  Eigen::Vector3d e1, e2;
  double u_scale = 1;
  Eigen::Vector3d curve(double u) const;
};

TrackEvaluation evaluate_track(const std::vector<TimedPoint>& track,
                               const std::vector<TimedPoint>& reference,
                               const EvalOptions& options = {});

}  // namespace sg::track
