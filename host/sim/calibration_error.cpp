#include "sim/calibration_error.hpp"

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstdio>
#include <functional>

#include "stereo/triangulate.hpp"

namespace sg::sim {
namespace {

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[128];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

double angle_deg(const cv::Mat& R) {
  cv::Vec3d r;
  cv::Rodrigues(R, r);
  return cv::norm(r) * 180 / CV_PI;
}

}  // namespace

double calibration_position_error(const calib::StereoCalibration& est,
                                  const calib::StereoCalibration& truth, double z) {
  const cv::Matx33d Kinv = cv::Matx33d(truth.K1).inv();
  const cv::Affine3d T_rl(cv::Matx33d(truth.R), cv::Vec3d(truth.T));
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 5; ++j) {
      const cv::Vec3d ray = Kinv * cv::Vec3d((0.1 + 0.8 * i / 6.0) * truth.image_size.width,
                                             (0.1 + 0.8 * j / 4.0) * truth.image_size.height, 1);
      pts.emplace_back(ray * z);
    }
  std::vector<cv::Point3d> right_pts;
  for (const auto& p : pts) right_pts.emplace_back(T_rl * cv::Vec3d(p));
  std::vector<cv::Point2d> l, r;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), truth.K1, truth.D1, l);
  cv::projectPoints(right_pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), truth.K2, truth.D2, r);
  std::vector<cv::Point2f> lf, rf, lin, rin;
  for (size_t k = 0; k < l.size(); ++k) {
    const cv::Size s = truth.image_size;
    if (r[k].x < 0 || r[k].x >= s.width || r[k].y < 0 || r[k].y >= s.height) continue;
    lf.emplace_back(l[k]);
    rf.emplace_back(r[k]);
  }
  const std::vector<stereo::Triangulated> X = stereo::triangulate_points(est, lf, rf);
  // The same pixels through the truth: what float pixels and the triangulation give anyway.
  const std::vector<stereo::Triangulated> X0 = stereo::triangulate_points(truth, lf, rf);
  double sq = 0;
  for (size_t k = 0; k < X.size(); ++k) sq += std::pow(cv::norm(X[k].p - X0[k].p), 2);
  return X.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(X.size()));
}

std::vector<CalibrationErrorPart> calibration_error_parts(const calib::StereoCalibration& est,
                                                          const calib::StereoCalibration& truth,
                                                          const std::vector<double>& depths) {
  using Calib = calib::StereoCalibration;
  auto copy = [](const Calib& c) {
    Calib o = c;
    o.K1 = c.K1.clone(), o.K2 = c.K2.clone(), o.D1 = c.D1.clone(), o.D2 = c.D2.clone();
    o.R = c.R.clone(), o.T = c.T.clone();
    return o;
  };
  auto k = [](const Calib& c, int cam, int r, int col) {
    return (cam ? c.K2 : c.K1).at<double>(r, col);
  };
  struct Group {
    std::string name, diff;
    std::function<void(Calib&)> take;
  };
  std::vector<Group> groups;
  for (int cam = 0; cam < 2; ++cam) {
    const std::string side = cam ? " (right)" : " (left)";
    groups.push_back({"fx fy" + side,
                      fmt("%+.2f %+.2f px", k(est, cam, 0, 0) - k(truth, cam, 0, 0),
                          k(est, cam, 1, 1) - k(truth, cam, 1, 1)),
                      [&, cam](Calib& c) {
                        for (int i = 0; i < 2; ++i)
                          (cam ? c.K2 : c.K1).at<double>(i, i) = k(est, cam, i, i);
                      }});
    groups.push_back({"cx cy" + side,
                      fmt("%+.2f %+.2f px", k(est, cam, 0, 2) - k(truth, cam, 0, 2),
                          k(est, cam, 1, 2) - k(truth, cam, 1, 2)),
                      [&, cam](Calib& c) {
                        for (int i = 0; i < 2; ++i)
                          (cam ? c.K2 : c.K1).at<double>(i, 2) = k(est, cam, i, 2);
                      }});
    const cv::Mat& De = cam ? est.D2 : est.D1;
    const cv::Mat& Dt = cam ? truth.D2 : truth.D1;
    auto d = [](const cv::Mat& D, int i) {
      return i < static_cast<int>(D.total()) ? D.at<double>(i) : 0.0;
    };
    groups.push_back(
        {"distortion" + side,
         fmt("k1 %+.4f k2 %+.4f k3 %+.4f", d(De, 0) - d(Dt, 0), d(De, 1) - d(Dt, 1),
             d(De, 4) - d(Dt, 4)),
         [&, cam](Calib& c) { (cam ? c.D2 : c.D1) = (cam ? est.D2 : est.D1).clone(); }});
  }
  const double be = cv::norm(est.T), bt = cv::norm(truth.T);
  groups.push_back({"baseline length",
                    fmt("%+.3f mm (%+.3f %%)", (be - bt) * 1e3, (be - bt) / bt * 100),
                    [&](Calib& c) { c.T = truth.T * (be / bt); }});
  const cv::Vec3d ue = cv::normalize(cv::Vec3d(est.T)), ut = cv::normalize(cv::Vec3d(truth.T));
  groups.push_back({"baseline direction",
                    fmt("%.4f deg", std::acos(std::min(1.0, ue.dot(ut))) * 180 / CV_PI),
                    [&](Calib& c) { c.T = cv::Mat(ue * bt).clone(); }});
  groups.push_back({"rotation R", fmt("%.4f deg", angle_deg(est.R * truth.R.t())),
                    [&](Calib& c) { c.R = est.R.clone(); }});
  std::vector<CalibrationErrorPart> out;
  for (const Group& g : groups) {
    Calib c = copy(truth);
    g.take(c);
    CalibrationErrorPart p{g.name, g.diff, {}};
    for (double z : depths) p.error_m.push_back(calibration_position_error(c, truth, z));
    out.push_back(p);
  }
  CalibrationErrorPart all{"all", "", {}};
  for (double z : depths) all.error_m.push_back(calibration_position_error(est, truth, z));
  out.push_back(all);
  return out;
}

}  // namespace sg::sim
