#include "track/camera_calibration.hpp"

#include <opencv2/calib3d.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "station/polar.hpp"

namespace sg::track {

LinearFit fit_linear(const RotationSamples& s, const cv::Point2d& centre) {
  const int n = static_cast<int>(s.samples.size());
  if (n < 3)
    throw std::invalid_argument("camera calibration needs >= 3 samples, got " + std::to_string(n));
  // Unknowns x = (i, a_h, a_v) with a = i (c + k):  dhz_j = i u_j - a_h,  dv_j = i v_j - a_v.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 3);
  Eigen::VectorXd b(2 * n);
  for (int j = 0; j < n; ++j) {
    const RotationSample& r = s.samples[j];
    A(2 * j, 0) = r.pixel.x;
    A(2 * j, 1) = -1;
    b(2 * j) = s.hz0 - r.hz;
    A(2 * j + 1, 0) = r.pixel.y;
    A(2 * j + 1, 2) = -1;
    b(2 * j + 1) = s.v0 - r.v;
  }
  const Eigen::Matrix3d N = A.transpose() * A;
  if (std::abs(N.determinant()) < 1e-30)
    throw std::invalid_argument("camera calibration: the pointings do not move the target");
  const Eigen::Vector3d x = N.ldlt().solve(A.transpose() * b);
  LinearFit f;
  f.model.rad_per_px = x(0);
  f.model.centre = centre;
  f.model.k_h = x(1) / x(0) - centre.x;
  f.model.k_v = x(2) / x(0) - centre.y;
  const Eigen::VectorXd res = A * x - b;  // rad
  const double dof = std::max(1, 2 * n - 3);
  const double sigma0 = std::sqrt(res.squaredNorm() / dof);
  const Eigen::Matrix3d C = sigma0 * sigma0 * N.inverse();
  f.sigma_rad_per_px = std::sqrt(C(0, 0));
  // k = a / i - c: first-order propagation.
  auto sigma_k = [&](int k) {
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    g(0) = -x(k) / (x(0) * x(0));
    g(k) = 1 / x(0);
    return std::sqrt(g.dot(C * g));
  };
  f.sigma_k_h = sigma_k(1);
  f.sigma_k_v = sigma_k(2);
  double sq = 0;
  for (int j = 0; j < n; ++j) {
    const double e = std::hypot(res(2 * j), res(2 * j + 1)) / x(0);
    sq += e * e;
    f.max_px = std::max(f.max_px, e);
  }
  f.rms_px = std::sqrt(sq / n);
  return f;
}

namespace {

// Parameters: fx, fy, rx, ry, rz (the rotation vector of R_tel_cam), k1.
ExactCameraModel with_params(const ExactCameraModel& base, const Eigen::Matrix<double, 6, 1>& p) {
  ExactCameraModel m = base;
  m.K(0, 0) = p(0);
  m.K(1, 1) = p(1);
  cv::Matx33d R;
  cv::Rodrigues(cv::Vec3d(p(2), p(3), p(4)), R);
  m.R_tel_cam = R;
  m.D[0] = p(5);
  return m;
}

Eigen::VectorXd residuals(const RotationSamples& s, const ExactCameraModel& m,
                          const Eigen::Vector3d& P) {
  Eigen::VectorXd r(2 * s.samples.size());
  for (size_t j = 0; j < s.samples.size(); ++j) {
    const auto px = exact_pixel(m, s.samples[j].hz, s.samples[j].v, P);
    const cv::Point2d q = px ? *px : cv::Point2d(1e6, 1e6);
    r(2 * j) = s.samples[j].pixel.x - q.x;
    r(2 * j + 1) = s.samples[j].pixel.y - q.y;
  }
  return r;
}

}  // namespace

ExactFit fit_exact(const RotationSamples& s, const ExactCameraModel& initial) {
  const int n = static_cast<int>(s.samples.size());
  if (n < 4)
    throw std::invalid_argument("exact camera calibration needs >= 4 samples, got " +
                                std::to_string(n));
  const Eigen::Vector3d P = station::polar_to_local(s.hz0, s.v0, s.s0);
  Eigen::Matrix<double, 6, 1> p;
  cv::Vec3d rv;
  cv::Rodrigues(initial.R_tel_cam, rv);
  p << initial.K(0, 0), initial.K(1, 1), rv[0], rv[1], rv[2], initial.D[0];
  const Eigen::Matrix<double, 6, 1> step_size =
      (Eigen::Matrix<double, 6, 1>() << 1e-3, 1e-3, 1e-7, 1e-7, 1e-7, 1e-7).finished();
  ExactFit f;
  Eigen::VectorXd r = residuals(s, with_params(initial, p), P);
  Eigen::MatrixXd J(2 * n, 6);
  double lambda = 1e-3;
  for (f.iterations = 0; f.iterations < 50; ++f.iterations) {
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> q = p;
      q(k) += step_size(k);
      J.col(k) = -(residuals(s, with_params(initial, q), P) - r) / step_size(k);
    }
    const Eigen::Matrix<double, 6, 6> N = J.transpose() * J;
    const Eigen::Matrix<double, 6, 1> g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::Matrix<double, 6, 6> M = N;
      M.diagonal() *= 1 + lambda;
      const Eigen::Matrix<double, 6, 1> dp = M.ldlt().solve(g);  // r(p + dp) ~ r - J dp
      const Eigen::VectorXd r2 = residuals(s, with_params(initial, p + dp), P);
      if (r2.squaredNorm() < r.squaredNorm()) {
        const double gain = r.squaredNorm() - r2.squaredNorm();
        p += dp;
        r = r2;
        lambda = std::max(1e-9, lambda / 10);
        improved = true;
        if (gain < 1e-12 * (1 + r.squaredNorm())) f.iterations = 1000;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  f.iterations = std::min(f.iterations, 50);
  f.model = with_params(initial, p);
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix<double, 6, 1> q = p;
    q(k) += step_size(k);
    J.col(k) = -(residuals(s, with_params(initial, q), P) - r) / step_size(k);
  }
  const double dof = std::max(1, 2 * n - 6);
  const double sigma0 = std::sqrt(r.squaredNorm() / dof);
  const Eigen::Matrix<double, 6, 6> C = sigma0 * sigma0 * (J.transpose() * J).inverse();
  f.sigma_fx = std::sqrt(C(0, 0));
  f.sigma_fy = std::sqrt(C(1, 1));
  f.sigma_rotation = {std::sqrt(C(2, 2)), std::sqrt(C(3, 3)), std::sqrt(C(4, 4))};
  f.sigma_k1 = std::sqrt(C(5, 5));
  double sq = 0;
  for (int j = 0; j < n; ++j) {
    const double e = std::hypot(r(2 * j), r(2 * j + 1));
    sq += e * e;
    f.max_px = std::max(f.max_px, e);
  }
  f.rms_px = std::sqrt(sq / n);
  return f;
}

RotationSamples measure_rotations(station::TotalStation& ts, station::CameraClient& camera,
                                  Tracker& tracker, const RotationGrid& grid,
                                  const std::function<void(const std::string&)>& log) {
  RotationSamples out;
  const station::Angles start = ts.get_angle5().value;
  out.hz0 = start.hz;
  out.v0 = start.v;
  ts.set_edm_mode(station::EdmMode::single_reflectorless);
  ts.do_measure(station::MeasureCommand::def_dist);
  const auto m = ts.get_simple_mea(1000);
  if (!m.value.distance_valid)
    throw std::runtime_error(
        "no reflectorless distance at the start pointing (is the target there?)");
  out.s0 = m.value.slope_distance;
  {
    tracker.reset();
    const station::CameraFrame f = camera.grab();
    out.image_size = f.image.size();
    if (!tracker.step(f.image, f.header.t).found)
      throw std::runtime_error("the target is not in the camera's view at the start pointing");
  }
  const double two_pi = 2 * std::acos(-1.0);
  for (int a = 0; a < grid.n; ++a) {
    for (int b = 0; b < grid.n; ++b) {
      const double fa = grid.n > 1 ? -1 + 2.0 * a / (grid.n - 1) : 0;
      const double fb = grid.n > 1 ? -1 + 2.0 * b / (grid.n - 1) : 0;
      double hz = std::fmod(out.hz0 + fa * grid.half_span_hz + two_pi, two_pi);
      const double v = out.v0 + fb * grid.half_span_v;
      ts.make_positioning(hz, v);
      const station::CameraFrame f = camera.grab();
      tracker.reset();
      const TrackResult r = tracker.step(f.image, f.header.t);
      if (!r.found) {
        ++out.missed;
        if (log) log("target not found at pointing " + std::to_string(a) + "," + std::to_string(b));
        continue;
      }
      // The angle reading at the exposure, unwrapped next to the start.
      double h = f.header.hz;
      if (h - out.hz0 > two_pi / 2) h -= two_pi;
      if (h - out.hz0 < -two_pi / 2) h += two_pi;
      out.samples.push_back({h, f.header.v, cv::Point2d(r.centre.x, r.centre.y)});
    }
  }
  ts.make_positioning(out.hz0, out.v0);
  return out;
}

}  // namespace sg::track
