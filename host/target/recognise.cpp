// Stages 1-3 of locate: rectification, model matching, MSAC recognition of every instance.
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include <opencv2/features2d.hpp>

#include "features/matching.hpp"
#include "features/robust_model.hpp"
#include "target/locate_stages.hpp"

namespace sg::target {

RectifiedCamera RectifiedCamera::from(const calib::StereoCalibration& calib) {
  calib::StereoCalibration c = calib;
  if (!c.has_rectification()) calib::compute_rectification(c);
  RectifiedCamera r;
  r.f = c.P1.at<double>(0, 0);
  r.cx = c.P1.at<double>(0, 2);
  r.cy = c.P1.at<double>(1, 2);
  r.baseline = c.baseline();
  r.R1 = cv::Matx33d(c.R1);
  return r;
}

RectifyMaps RectifyMaps::from(const calib::StereoCalibration& calib, bool right_camera) {
  calib::StereoCalibration c = calib;
  if (!c.has_rectification()) calib::compute_rectification(c);
  RectifyMaps m;
  cv::initUndistortRectifyMap(right_camera ? c.K2 : c.K1, right_camera ? c.D2 : c.D1,
                              right_camera ? c.R2 : c.R1, right_camera ? c.P2 : c.P1, c.image_size,
                              CV_16SC2, m.map1, m.map2);
  return m;
}

cv::Mat rectify_grey(const RectifyMaps& maps, const cv::Mat& image) {
  return rectify_grey(maps, image, cv::Range(0, maps.map1.rows));
}

cv::Mat rectify_grey(const RectifyMaps& maps, const cv::Mat& image, const cv::Range& rows) {
  cv::Mat g = image;
  if (image.channels() == 3) cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  const cv::Range r(std::clamp(rows.start, 0, maps.map1.rows),
                    std::clamp(rows.end, 0, maps.map1.rows));
  cv::Mat out;
  if (r.start == 0 && r.end == maps.map1.rows) {
    cv::remap(g, out, maps.map1, maps.map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    return out;
  }
  out = cv::Mat::zeros(maps.map1.size(), CV_8UC1);
  if (r.end > r.start) {
    cv::Mat band = out.rowRange(r);  // remap writes into the band (same size and type)
    cv::remap(g, band, maps.map1.rowRange(r), maps.map2.rowRange(r), cv::INTER_LINEAR,
              cv::BORDER_CONSTANT);
  }
  return out;
}

std::vector<cv::Point2f> face_outline(const WorkpieceModel& model, const cv::Matx33d& H) {
  std::vector<cv::Point2f> out;
  for (const auto& q : model.face_corners()) {
    const cv::Vec3d h = H * cv::Vec3d(1000.0 * q.x, 1000.0 * q.y, 1.0);
    out.emplace_back(static_cast<float>(h[0] / h[2]), static_cast<float>(h[1] / h[2]));
  }
  return out;
}

std::vector<cv::Point2d> face_grid(const WorkpieceModel& model, double fraction) {
  const double w = 1000.0 * model.face_width, h = 1000.0 * model.face_height;
  std::vector<cv::Point2d> out;
  for (int j = 0; j < 7; ++j)
    for (int i = 0; i < 9; ++i)
      out.emplace_back((i / 8.0 - 0.5) * fraction * w, (j / 6.0 - 0.5) * fraction * h);
  return out;
}

const char* to_string(Reason r) {
  switch (r) {
    case Reason::none:
      return "none";
    case Reason::no_match:
      return "no_match";
    case Reason::too_few_inliers:
      return "too_few_inliers";
    case Reason::ambiguous:
      return "ambiguous";
    case Reason::out_of_depth_range:
      return "out_of_depth_range";
  }
  return "none";
}

std::vector<cv::DMatch> match_to_model(const WorkpieceModel& model, const features::Features& image,
                                       int norm, const RecogniseOptions& options) {
  std::vector<cv::DMatch> out;
  if (image.descriptors.empty() || model.descriptors.empty()) return out;
  if (image.descriptors.type() != model.descriptors.type() ||
      image.descriptors.cols != model.descriptors.cols)
    throw std::invalid_argument("locate: image descriptors do not fit the model's (" +
                                std::string(features::to_string(model.descriptor)) + ")");
  // k nearest neighbours; the ratio test is against the nearest one on ANOTHER face point (the
  // model holds each face point several times, once per simulated view).
  cv::BFMatcher bf(norm);
  std::vector<std::vector<cv::DMatch>> knn;
  bf.knnMatch(image.descriptors, model.descriptors, knn, options.knn);
  const double r2 = options.same_point_m * options.same_point_m;
  for (const auto& k : knn) {
    if (k.empty()) continue;
    const cv::Point3f& best = model.object_points[static_cast<size_t>(k[0].trainIdx)];
    bool pass = true;
    for (size_t j = 1; j < k.size(); ++j) {
      const cv::Point3f d = model.object_points[static_cast<size_t>(k[j].trainIdx)] - best;
      if (d.dot(d) <= r2) continue;
      pass = k[0].distance < options.ratio * k[j].distance;
      break;
    }
    if (pass) out.push_back(k[0]);
  }
  return out;
}

namespace {

double cross(cv::Point2f a, cv::Point2f b, cv::Point2f c) {
  return static_cast<double>(b.x - a.x) * (c.y - b.y) -
         static_cast<double>(b.y - a.y) * (c.x - b.x);
}

// A plausible projection of the face: convex, same orientation as the model (no mirror image),
// sides not degenerate.
bool plausible(const std::vector<cv::Point2f>& q, const RecogniseOptions& o) {
  double smin = 1e18, smax = 0;
  for (int i = 0; i < 4; ++i) {
    if (!(cross(q[i], q[(i + 1) % 4], q[(i + 2) % 4]) > 0)) return false;
    const double s = cv::norm(q[(i + 1) % 4] - q[i]);
    smin = std::min(smin, s);
    smax = std::max(smax, s);
  }
  return smin >= o.min_side_px && smax <= o.max_anisotropy * smin;
}

// One match's prediction of the face in the image: centre (px), log2 scale (px per face mm) and
// rotation (rad), from the model keypoint's frame (centre offset, size in mm) and the image
// keypoint's position, size and angle.
struct Vote {
  double x, y, log_scale, angle;
};

Vote predict(const WorkpieceModel& model, const cv::KeyPoint& img, int model_index) {
  const cv::KeyPoint& mk = model.keypoints[static_cast<size_t>(model_index)];
  const cv::Point2f v = model.centre_offsets[static_cast<size_t>(model_index)];
  const double a = img.angle * CV_PI / 180.0, ca = std::cos(a), sa = std::sin(a);
  const double s = img.size;
  Vote out;
  out.x = img.pt.x + s * (ca * v.x - sa * v.y);
  out.y = img.pt.y + s * (sa * v.x + ca * v.y);
  out.log_scale =
      std::log2(img.size / std::max(1e-3f, model.size_mm[static_cast<size_t>(model_index)]));
  out.angle = (img.angle - mk.angle) * CV_PI / 180.0;
  return out;
}

// Generalised Hough transform (Lowe 2004, sec. 7.3): every match votes for the two nearest bins
// in each of centre x, centre y, log scale and rotation; bins with enough votes are candidate
// instances, best first. Returns the match indices of each candidate.
std::vector<std::vector<int>> hough_clusters(const WorkpieceModel& model,
                                             const features::Features& image,
                                             const std::vector<cv::DMatch>& matches,
                                             const RecogniseOptions& o) {
  const double diag_mm = 1000.0 * std::hypot(model.face_width, model.face_height);
  const double angle_bin = o.hough_angle_deg * CV_PI / 180.0;
  std::unordered_map<uint64_t, std::vector<int>> bins;
  bins.reserve(matches.size() * 16);
  for (size_t i = 0; i < matches.size(); ++i) {
    const Vote v = predict(model, image.keypoints[static_cast<size_t>(matches[i].queryIdx)],
                           matches[i].trainIdx);
    const double fs = v.log_scale / o.hough_log_scale;
    const int s0 = static_cast<int>(std::floor(fs));
    const int s1 = fs - s0 < 0.5 ? s0 - 1 : s0 + 1;
    for (int sb : {s0, s1}) {
      // Position bins sized for the face at this scale bin's centre.
      const double px = o.hough_position * diag_mm * std::exp2((sb + 0.5) * o.hough_log_scale);
      const double fx = v.x / px, fy = v.y / px;
      const double fa = std::remainder(v.angle, 2 * CV_PI) / angle_bin;
      const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
      const int a0 = static_cast<int>(std::floor(fa));
      const int x1 = fx - x0 < 0.5 ? x0 - 1 : x0 + 1, y1 = fy - y0 < 0.5 ? y0 - 1 : y0 + 1;
      const int a1 = fa - a0 < 0.5 ? a0 - 1 : a0 + 1;
      const int na = static_cast<int>(std::lround(2 * CV_PI / angle_bin));
      for (int xb : {x0, x1})
        for (int yb : {y0, y1})
          for (int ab : {a0, a1}) {
            const int aw = ((ab % na) + na) % na;
            const uint64_t key = (static_cast<uint64_t>(static_cast<uint16_t>(xb)) << 48) |
                                 (static_cast<uint64_t>(static_cast<uint16_t>(yb)) << 32) |
                                 (static_cast<uint64_t>(static_cast<uint16_t>(sb)) << 16) |
                                 static_cast<uint64_t>(static_cast<uint16_t>(aw));
            bins[key].push_back(static_cast<int>(i));
          }
    }
  }
  std::vector<std::vector<int>> out;
  for (auto& [key, members] : bins) {
    (void)key;
    // A model face point seen in several views votes once.
    std::vector<int> uniq;
    for (int i : members) {
      bool dup = false;
      for (int j : uniq)
        dup = dup ||
              matches[static_cast<size_t>(j)].queryIdx == matches[static_cast<size_t>(i)].queryIdx;
      if (!dup) uniq.push_back(i);
    }
    if (static_cast<int>(uniq.size()) >= o.min_votes) out.push_back(std::move(uniq));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.size() != b.size() ? a.size() > b.size() : a < b;
  });
  return out;
}

// A homography from a cluster's matches (RANSAC when there are enough, else all of them), then
// re-scored on every match and refined by least squares on the inliers, twice.
features::ModelFit fit_cluster(const std::vector<cv::Point2f>& p1,
                               const std::vector<cv::Point2f>& p2, const std::vector<int>& cluster,
                               const RecogniseOptions& o) {
  features::ModelFit out;
  std::vector<cv::Point2f> a, b;
  for (int i : cluster) {
    a.push_back(p1[static_cast<size_t>(i)]);
    b.push_back(p2[static_cast<size_t>(i)]);
  }
  if (a.size() < 3) return out;
  cv::Mat h;
  if (a.size() >= 6) {
    h = cv::findHomography(a, b, cv::RANSAC, o.ransac_px, cv::noArray(), 200, 0.995);
  } else {
    // Three to five votes: an affine map is all they can be trusted for (ECC refines it later).
    const cv::Mat s = cv::estimateAffine2D(a, b, cv::noArray(), cv::RANSAC, o.ransac_px);
    if (!s.empty()) {
      h = cv::Mat::eye(3, 3, CV_64F);
      s.copyTo(h.rowRange(0, 2));
    }
  }
  if (h.empty()) return out;
  h.convertTo(cv::Mat(3, 3, CV_64F, out.H.val), CV_64F);
  for (int round = 0; round < 3; ++round) {
    const std::vector<double> e = features::transfer_errors(p1, p2, out.H);
    a.clear();
    b.clear();
    out.inlier.assign(p1.size(), 0);
    for (size_t i = 0; i < p1.size(); ++i)
      if (e[i] < o.ransac_px) {
        out.inlier[i] = 1;
        a.push_back(p1[i]);
        b.push_back(p2[i]);
      }
    out.inliers = static_cast<int>(a.size());
    cv::Matx33d H;
    if (round < 2 && a.size() >= 6 &&
        features::fit_least_squares(a, b, features::Model::homography, H))
      out.H = H;
  }
  out.ok = out.inliers >= 3;
  return out;
}

}  // namespace

std::vector<Detection> recognise(const WorkpieceModel& model, const features::Features& image,
                                 const std::vector<cv::DMatch>& matches, cv::Size image_size,
                                 const RecogniseOptions& options, Reason* why) {
  std::vector<Detection> out;
  Reason reason = Reason::none;
  if (static_cast<int>(matches.size()) < options.min_matches) {
    if (why) *why = Reason::no_match;
    return out;
  }
  if (model.centre_offsets.size() != model.keypoints.size() ||
      model.size_mm.size() != model.keypoints.size())
    throw std::invalid_argument("locate: the workpiece model has no keypoint frames");
  std::vector<cv::Point2f> p1, p2;
  for (const auto& m : matches) {
    const cv::Point3f& q = model.object_points[static_cast<size_t>(m.trainIdx)];
    p1.emplace_back(q.x * 1000.f, q.y * 1000.f);
    p2.push_back(image.keypoints[static_cast<size_t>(m.queryIdx)].pt);
  }
  const cv::Rect frame(0, 0, image_size.width, image_size.height);
  std::vector<char> used(matches.size(), 0);
  const std::vector<std::vector<int>> clusters = hough_clusters(model, image, matches, options);
  if (clusters.empty()) reason = Reason::too_few_inliers;
  int tried = 0;
  std::vector<std::vector<int>> tried_sets;
  for (const auto& cluster_all : clusters) {
    if (static_cast<int>(out.size()) >= options.max_instances || tried >= options.max_clusters)
      break;
    std::vector<int> cluster;
    for (int i : cluster_all)
      if (!used[static_cast<size_t>(i)]) cluster.push_back(i);
    if (static_cast<int>(cluster.size()) < options.min_votes) continue;
    // Neighbouring bins share most of their votes (each match votes for 16): a candidate whose
    // votes all lie in one tried before gives the same homography.
    std::sort(cluster.begin(), cluster.end());
    bool seen = false;
    for (const auto& t : tried_sets)
      seen = seen || std::includes(t.begin(), t.end(), cluster.begin(), cluster.end());
    if (seen) continue;
    tried_sets.push_back(cluster);
    ++tried;
    // Matches already explained by an accepted instance take no part in the next one.
    std::vector<cv::Point2f> q1, q2;
    std::vector<int> idx;
    for (size_t i = 0; i < matches.size(); ++i)
      if (!used[i]) {
        q1.push_back(p1[i]);
        q2.push_back(p2[i]);
        idx.push_back(static_cast<int>(i));
      }
    std::vector<int> local;
    for (int c : cluster)
      local.push_back(static_cast<int>(std::lower_bound(idx.begin(), idx.end(), c) - idx.begin()));
    const features::ModelFit fit = fit_cluster(q1, q2, local, options);
    if (!fit.ok || fit.inliers < options.min_inliers) {
      if (reason == Reason::none) reason = Reason::too_few_inliers;
      continue;
    }
    Detection d;
    d.H = fit.H;
    d.outline = face_outline(model, fit.H);
    if (!plausible(d.outline, options)) {
      if (reason == Reason::none || reason == Reason::too_few_inliers) reason = Reason::ambiguous;
      continue;
    }
    double sq = 0;
    const std::vector<double> err = features::transfer_errors(q1, q2, fit.H);
    for (size_t k = 0; k < q1.size(); ++k)
      if (fit.inlier[k]) {
        d.inliers.push_back(matches[static_cast<size_t>(idx[k])]);
        sq += err[k] * err[k];
      }
    d.transfer_rms_px = std::sqrt(sq / std::max<size_t>(1, d.inliers.size()));
    // Every match inside this instance's outline is used up (its outliers are no other instance).
    for (size_t i = 0; i < matches.size(); ++i)
      if (!used[i] && cv::pointPolygonTest(d.outline, p2[i], true) > -2.0) used[i] = 1;
    d.region = cv::boundingRect(d.outline) & frame;
    if (d.region.empty()) continue;
    out.push_back(std::move(d));
  }
  if (why) *why = out.empty() ? (reason == Reason::none ? Reason::no_match : reason) : Reason::none;
  return out;
}

}  // namespace sg::target
