#include "calib/calibrate_stereo.hpp"
#include "calib/calibration_covariance.hpp"
#include "geometry/rotation.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace sg::calib {
namespace {

struct Pair {
  int view = 0;
  Detection l, r;
};

std::vector<cv::Point3f> object_points(const Board& b, const std::vector<int>& ids) {
  std::vector<cv::Point3f> o;
  o.reserve(ids.size());
  for (int id : ids) o.push_back(b.corner(id));
  return o;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double rotation_angle_deg(const cv::Mat& Ra, const cv::Mat& Rb) {
  return geometry::rotation_angle(cv::Matx33d(cv::Mat(Ra * Rb.t()))) * 180.0 / CV_PI;
}

double coverage(const std::vector<std::vector<cv::Point2f>>& views, cv::Size size) {
  const double s = 0.1;  // coarse mask
  cv::Mat mask =
      cv::Mat::zeros(std::max(1, int(size.height * s)), std::max(1, int(size.width * s)), CV_8U);
  for (const auto& v : views) {
    if (v.size() < 3) continue;
    std::vector<cv::Point2f> hull;
    cv::convexHull(v, hull);
    std::vector<cv::Point> h;
    for (const auto& p : hull) h.emplace_back(cvRound(p.x * s), cvRound(p.y * s));
    cv::fillConvexPoly(mask, h, 255);
  }
  return cv::countNonZero(mask) / static_cast<double>(mask.total());
}

struct Solve {
  cv::Mat K1, D1, K2, D2, R, T, E, F;
  double rms_l = 0, rms_r = 0, rms_s = 0;
  std::vector<double> view_l, view_r, view_s;  // per used pair
  std::vector<cv::Mat> rl;                     // left board rotations per used pair
  std::vector<StereoBoardView> views;          // corners seen by both cameras, per used pair
};

// Per-camera calibration, 180-degree flip check and repair, stereo calibration.
Solve solve(std::vector<Pair>& pairs, std::vector<ViewReport>& reports, const CalibrateOptions& o,
            cv::Size size) {
  auto say = [&](const std::string& s) {
    if (o.progress) o.progress(s);
  };
  Solve out;
  std::vector<std::vector<cv::Point3f>> obj_l, obj_r;
  std::vector<std::vector<cv::Point2f>> img_l, img_r;
  for (const auto& p : pairs) {
    obj_l.push_back(object_points(o.board, p.l.ids));
    obj_r.push_back(object_points(o.board, p.r.ids));
    img_l.push_back(p.l.corners);
    img_r.push_back(p.r.corners);
  }
  std::vector<cv::Mat> rvl, tvl, rvr, tvr;
  cv::Mat sd, sd2, pe;
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-9);
  say("calibrating the left camera (" + std::to_string(pairs.size()) + " views)");
  out.rms_l = cv::calibrateCamera(obj_l, img_l, size, out.K1, out.D1, rvl, tvl, sd, sd2, pe,
                                  o.camera_flags, crit);
  say("calibrating the right camera");
  out.rms_r = cv::calibrateCamera(obj_r, img_r, size, out.K2, out.D2, rvr, tvr, sd, sd2, pe,
                                  o.camera_flags, crit);

  // Flip check: the relative rotation right-from-left must agree between views.
  const size_t n = pairs.size();
  std::vector<cv::Mat> rel(n);
  for (size_t i = 0; i < n; ++i) {
    cv::Mat Rl, Rr;
    cv::Rodrigues(rvl[i], Rl);
    cv::Rodrigues(rvr[i], Rr);
    rel[i] = Rr * Rl.t();
  }
  size_t ref = 0;
  int best = -1;
  for (size_t i = 0; i < n; ++i) {
    int c = 0;
    for (size_t j = 0; j < n; ++j) c += rotation_angle_deg(rel[i], rel[j]) < 10.0;
    if (c > best) best = c, ref = i;
  }
  std::vector<size_t> keep;
  for (size_t i = 0; i < n; ++i) {
    ViewReport& rep = reports[static_cast<size_t>(pairs[i].view)];
    if (rotation_angle_deg(rel[i], rel[ref]) < 20.0) {
      keep.push_back(i);
      continue;
    }
    bool repaired = false;
    if (o.board.kind == BoardKind::chessboard) {
      std::vector<cv::Point2f> rev(pairs[i].r.corners.rbegin(), pairs[i].r.corners.rend());
      cv::Mat rv, tv, Rl, Rr;
      if (cv::solvePnP(obj_r[i], rev, out.K2, out.D2, rv, tv)) {
        cv::Rodrigues(rvl[i], Rl);
        cv::Rodrigues(rv, Rr);
        if (rotation_angle_deg(Rr * Rl.t(), rel[ref]) < 20.0) {
          pairs[i].r.corners = rev;
          img_r[i] = rev;
          repaired = true;
        }
      }
    }
    rep.status = repaired ? "flipped, repaired" : "inconsistent pose, rejected";
    say(rep.left + " / " + rep.right + ": " + rep.status);
    if (repaired) keep.push_back(i);
  }
  if (keep.size() < n) {
    std::vector<Pair> kept;
    for (size_t i : keep) kept.push_back(pairs[i]);
    pairs = kept;
  }
  if (pairs.size() < 3) throw std::runtime_error("calibration: fewer than 3 usable views");

  // Stereo: corners seen by both cameras.
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> il, ir;
  for (const auto& p : pairs) {
    std::map<int, cv::Point2f> rmap;
    for (size_t k = 0; k < p.r.ids.size(); ++k) rmap[p.r.ids[k]] = p.r.corners[k];
    std::vector<int> ids;
    std::vector<cv::Point2f> a, b;
    for (size_t k = 0; k < p.l.ids.size(); ++k) {
      auto it = rmap.find(p.l.ids[k]);
      if (it == rmap.end()) continue;
      ids.push_back(p.l.ids[k]);
      a.push_back(p.l.corners[k]);
      b.push_back(it->second);
    }
    obj.push_back(object_points(o.board, ids));
    il.push_back(a);
    ir.push_back(b);
    out.views.push_back({obj.back(), a, b});
  }
  // Per-camera results on the kept views (the flip repair changed nothing for the left camera,
  // and the right camera's intrinsics do not depend on the corner order).
  say("stereo calibration (" + std::to_string(pairs.size()) + " pairs)");
  cv::Mat pve;
  out.rms_s = cv::stereoCalibrate(
      obj, il, ir, out.K1, out.D1, out.K2, out.D2, size, out.R, out.T, out.E, out.F, pve,
      o.refine_intrinsics ? cv::CALIB_USE_INTRINSIC_GUESS | o.camera_flags
                          : cv::CALIB_FIX_INTRINSIC,
      crit);
  // Per-view single-camera errors against the final intrinsics.
  for (size_t i = 0; i < pairs.size(); ++i) {
    cv::Mat rv, tv;
    std::vector<cv::Point2f> proj;
    auto err = [&](const std::vector<cv::Point3f>& ob, const std::vector<cv::Point2f>& im,
                   const cv::Mat& K, const cv::Mat& D, cv::Mat* Rout) {
      cv::solvePnP(ob, im, K, D, rv, tv);
      cv::projectPoints(ob, rv, tv, K, D, proj);
      if (Rout) cv::Rodrigues(rv, *Rout);
      return cv::norm(proj, im, cv::NORM_L2) / std::sqrt(static_cast<double>(im.size()));
    };
    cv::Mat Rl;
    out.view_l.push_back(
        err(object_points(o.board, pairs[i].l.ids), pairs[i].l.corners, out.K1, out.D1, &Rl));
    out.view_r.push_back(
        err(object_points(o.board, pairs[i].r.ids), pairs[i].r.corners, out.K2, out.D2, nullptr));
    out.rl.push_back(Rl);
    const double e1 = pve.at<double>(static_cast<int>(i), 0),
                 e2 = pve.at<double>(static_cast<int>(i), 1);
    out.view_s.push_back(std::sqrt(0.5 * (e1 * e1 + e2 * e2)));
  }
  return out;
}

}  // namespace

CalibrationReport calibrate_stereo(const std::vector<cv::Mat>& left,
                                   const std::vector<cv::Mat>& right,
                                   const std::vector<std::string>& left_names,
                                   const std::vector<std::string>& right_names,
                                   const CalibrateOptions& o) {
  if (left.size() != right.size())
    throw std::runtime_error("calibration: " + std::to_string(left.size()) + " left images but " +
                             std::to_string(right.size()) + " right images");
  if (left.empty()) throw std::runtime_error("calibration: no images given");
  auto name = [](const std::vector<std::string>& v, size_t i, const char* side) {
    return i < v.size() ? v[i] : std::string(side) + " #" + std::to_string(i + 1);
  };
  const cv::Size size = left[0].size();
  for (size_t i = 0; i < left.size(); ++i) {
    for (int s = 0; s < 2; ++s) {
      const cv::Mat& m = s ? right[i] : left[i];
      const std::string nm = s ? name(right_names, i, "right") : name(left_names, i, "left");
      if (m.size() != size)
        throw std::runtime_error("calibration: " + nm + " is " + std::to_string(m.cols) + "x" +
                                 std::to_string(m.rows) + " but " + name(left_names, 0, "left") +
                                 " is " + std::to_string(size.width) + "x" +
                                 std::to_string(size.height));
    }
  }
  auto say = [&](const std::string& s) {
    if (o.progress) o.progress(s);
  };
  CalibrationReport rep;
  std::vector<Pair> pairs;
  for (size_t i = 0; i < left.size(); ++i) {
    ViewReport v;
    v.left = name(left_names, i, "left");
    v.right = name(right_names, i, "right");
    Pair p;
    p.view = static_cast<int>(i);
    p.l = detect_board(left[i], o.board, o.detect);
    p.r = detect_board(right[i], o.board, o.detect);
    if (!p.l.found && !p.r.found)
      v.status = "no board in either image";
    else if (!p.l.found)
      v.status = "no board in left";
    else if (!p.r.found)
      v.status = "no board in right";
    else
      v.status = "ok";
    say("[" + std::to_string(i + 1) + "/" + std::to_string(left.size()) + "] " + v.left + " / " +
        v.right + ": " + v.status);
    if (v.status == "ok") pairs.push_back(p);
    rep.views.push_back(v);
  }
  if (pairs.empty())
    throw std::runtime_error("calibration: board (" + o.board.describe() +
                             ") not found in any of " + std::to_string(left.size()) + " views");
  if (pairs.size() < 3)
    throw std::runtime_error("calibration: board found in only " + std::to_string(pairs.size()) +
                             " of " + std::to_string(left.size()) + " views (need 3)");

  Solve s = solve(pairs, rep.views, o, size);
  // Outliers by stereo per-view RMS.
  auto flag = [&](const Solve& sv) {
    std::vector<int> out;
    const double med = median(sv.view_s);
    std::vector<double> dev;
    for (double e : sv.view_s) dev.push_back(std::abs(e - med));
    const double mad = 1.4826 * median(dev);
    for (size_t i = 0; i < sv.view_s.size(); ++i)
      if (sv.view_s[i] > med + o.outlier_factor * mad && sv.view_s[i] > 2.0 * med &&
          sv.view_s[i] > med + o.outlier_min_excess)
        out.push_back(static_cast<int>(i));
    return out;
  };
  std::vector<int> outl = flag(s);
  for (int i : outl) {
    ViewReport& v = rep.views[static_cast<size_t>(pairs[static_cast<size_t>(i)].view)];
    v.outlier = true;
    say(v.left + " / " + v.right + ": outlier (stereo RMS " + std::to_string(s.view_s[size_t(i)]) +
        " px)");
  }
  if (o.drop_outliers && !outl.empty() && pairs.size() - outl.size() >= 3) {
    std::vector<Pair> kept;
    for (size_t i = 0; i < pairs.size(); ++i)
      if (std::find(outl.begin(), outl.end(), static_cast<int>(i)) == outl.end())
        kept.push_back(pairs[i]);
      else
        rep.views[static_cast<size_t>(pairs[i].view)].status = "outlier, dropped";
    pairs = kept;
    say("recalibrating without " + std::to_string(outl.size()) + " outlier view(s)");
    s = solve(pairs, rep.views, o, size);
  }
  for (size_t i = 0; i < pairs.size(); ++i) {
    ViewReport& v = rep.views[static_cast<size_t>(pairs[i].view)];
    v.used = true;
    v.rms_left = s.view_l[i];
    v.rms_right = s.view_r[i];
    v.rms_stereo = s.view_s[i];
  }
  rep.views_used = static_cast<int>(pairs.size());
  rep.views_rejected = static_cast<int>(rep.views.size()) - rep.views_used;

  // Coverage and tilt diversity.
  std::vector<std::vector<cv::Point2f>> cl, cr;
  for (const auto& p : pairs) {
    cl.push_back(p.l.corners);
    cr.push_back(p.r.corners);
  }
  rep.coverage_left = coverage(cl, size);
  rep.coverage_right = coverage(cr, size);
  for (const auto& [cov, side] :
       {std::pair{rep.coverage_left, "left"}, std::pair{rep.coverage_right, "right"}})
    if (cov < o.min_coverage)
      rep.warnings.push_back(std::string(side) + ": the boards cover only " +
                             std::to_string(static_cast<int>(std::round(cov * 100))) +
                             "% of the image; add views near the edges and corners");
  for (size_t i = 0; i < s.rl.size(); ++i)
    for (size_t j = i + 1; j < s.rl.size(); ++j) {
      const cv::Mat ni = s.rl[i].col(2), nj = s.rl[j].col(2);
      const double c = std::clamp(ni.dot(nj), -1.0, 1.0);
      rep.tilt_spread_deg = std::max(rep.tilt_spread_deg, std::acos(c) * 180.0 / CV_PI);
    }
  if (rep.tilt_spread_deg < o.min_tilt_spread_deg)
    rep.warnings.push_back("too little tilt diversity: board normals span only " +
                           std::to_string(static_cast<int>(std::round(rep.tilt_spread_deg))) +
                           " deg; tilt the board 20-45 deg in different directions");

  StereoCalibration& c = rep.calib;
  c.image_size = size;
  c.K1 = s.K1;
  c.D1 = s.D1;
  c.K2 = s.K2;
  c.D2 = s.D2;
  c.R = s.R;
  c.T = s.T;
  c.E = s.E;
  c.F = s.F;
  c.rms_left = s.rms_l;
  c.rms_right = s.rms_r;
  c.rms_stereo = s.rms_s;
  c.board = o.board.describe();
  c.per_view_errors = cv::Mat(static_cast<int>(pairs.size()), 3, CV_64F);
  for (int i = 0; i < c.per_view_errors.rows; ++i) {
    c.per_view_errors.at<double>(i, 0) = s.view_l[size_t(i)];
    c.per_view_errors.at<double>(i, 1) = s.view_r[size_t(i)];
    c.per_view_errors.at<double>(i, 2) = s.view_s[size_t(i)];
  }
  compute_rectification(c, o.rectify_alpha);
  say("parameter covariance from " + std::to_string(s.views.size()) + " views");
  c.parameter_covariance = calibration_covariance(c, s.views, o.camera_flags);
  return rep;
}

CalibrationReport calibrate_stereo_files(const std::vector<std::string>& lf,
                                         const std::vector<std::string>& rf,
                                         const CalibrateOptions& o) {
  if (lf.size() != rf.size())
    throw std::runtime_error("calibration: " + std::to_string(lf.size()) + " left images but " +
                             std::to_string(rf.size()) + " right images");
  std::vector<cv::Mat> l, r;
  for (const auto* files : {&lf, &rf})
    for (const auto& f : *files) {
      cv::Mat m = cv::imread(f, cv::IMREAD_GRAYSCALE);
      if (m.empty()) throw std::runtime_error("calibration: cannot read image " + f);
      (files == &lf ? l : r).push_back(m);
    }
  return calibrate_stereo(l, r, lf, rf, o);
}

double calibrate_camera(const std::vector<cv::Mat>& images, const CalibrateOptions& o, cv::Mat* K,
                        cv::Mat* D, std::vector<double>* per_view) {
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  for (const auto& m : images) {
    const Detection d = detect_board(m, o.board, o.detect);
    if (!d.found) continue;
    obj.push_back(object_points(o.board, d.ids));
    img.push_back(d.corners);
  }
  if (obj.size() < 3) throw std::runtime_error("calibration: board found in fewer than 3 images");
  cv::Mat k, dist, sd, sd2, pe;
  std::vector<cv::Mat> rv, tv;
  const double rms =
      cv::calibrateCamera(obj, img, images[0].size(), k, dist, rv, tv, sd, sd2, pe, o.camera_flags);
  if (K) *K = k;
  if (D) *D = dist;
  if (per_view) per_view->assign(pe.begin<double>(), pe.end<double>());
  return rms;
}

}  // namespace sg::calib
