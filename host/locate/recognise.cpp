// Stage 3b of locate: one homography (face mm -> image) per Hough candidate, fitted by RANSAC on
// its votes and refined by least squares on every match, kept when its projection of the face
// is plausible; the matches inside an accepted instance are used up.
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "features/robust_model.hpp"
#include "locate/locate_stages.hpp"

namespace sg::locate {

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
  // A face larger than it can appear is a wrong homography; kept, its huge outline would use up
  // the matches of every part inside it.
  if (o.max_face_px > 0 && std::sqrt(std::abs(cv::contourArea(q))) > o.max_face_px) return false;
  return smin >= o.min_side_px && smax <= o.max_anisotropy * smin;
}

// A homography (or an affine map) from a cluster's matches (RANSAC when there are enough, else
// all of them), then re-scored on every match and refined by least squares on the inliers, twice.
features::ModelFit fit_cluster(const std::vector<cv::Point2f>& p1,
                               const std::vector<cv::Point2f>& p2, const std::vector<int>& cluster,
                               const RecogniseOptions& o,
                               features::Model kind = features::Model::homography) {
  features::ModelFit out;
  std::vector<cv::Point2f> a, b;
  for (int i : cluster) {
    a.push_back(p1[static_cast<size_t>(i)]);
    b.push_back(p2[static_cast<size_t>(i)]);
  }
  if (a.size() < 3) return out;
  cv::Mat h;
  if (a.size() >= 6 && kind == features::Model::homography) {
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
    if (round < 2 && a.size() >= (kind == features::Model::homography ? 6u : 4u) &&
        features::fit_least_squares(a, b, kind, H))
      out.H = H;
  }
  out.ok = out.inliers >= 3;
  return out;
}

}  // namespace

double largest_face_px(const WorkpieceModel& model, double focal_px, double z_min) {
  return 1.5 * focal_px * std::sqrt(model.face_width * model.face_height) / z_min;
}

void refine_by_guided_matching(const WorkpieceModel& model, const features::Features& image,
                               const RecogniseOptions& o, Detection& d) {
  GuidedOptions g = o.guided;
  for (int round = 0; round < 2; ++round) {
    if (round == 1) g.radius = o.guided.refine_radius;
    const std::vector<cv::DMatch> gm = guided_matches(model, image, d.H, g);
    if (static_cast<int>(gm.size()) < std::max(o.min_inliers, 4)) return;
    std::vector<cv::Point2f> p1, p2;
    std::vector<int> all;
    for (const auto& m : gm) {
      const cv::Point3f& q = model.object_points[static_cast<size_t>(m.trainIdx)];
      p1.emplace_back(q.x * 1000.f, q.y * 1000.f);
      p2.push_back(image.keypoints[static_cast<size_t>(m.queryIdx)].pt);
      all.push_back(static_cast<int>(all.size()));
    }
    const features::ModelFit fit = fit_cluster(p1, p2, all, o);
    if (!fit.ok || fit.inliers < static_cast<int>(d.inliers.size())) return;
    const std::vector<cv::Point2f> outline = face_outline(model, fit.H);
    if (!plausible(outline, o)) return;
    const std::vector<double> err = features::transfer_errors(p1, p2, fit.H);
    std::vector<cv::DMatch> inliers;
    double sq = 0;
    for (size_t k = 0; k < gm.size(); ++k)
      if (fit.inlier[k]) {
        inliers.push_back(gm[k]);
        sq += err[k] * err[k];
      }
    d.H = fit.H;
    d.outline = outline;
    d.inliers = std::move(inliers);
    d.transfer_rms_px = std::sqrt(sq / std::max<size_t>(1, d.inliers.size()));
  }
}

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
    features::ModelFit fit = fit_cluster(q1, q2, local, options);
    if (!fit.ok || fit.inliers < options.min_inliers) {
      if (reason == Reason::none) reason = Reason::too_few_inliers;
      continue;
    }
    Detection d;
    d.H = fit.H;
    d.outline = face_outline(model, fit.H);
    if (!plausible(d.outline, options) && options.affine_fallback) {
      // A small or far face is seen in nearly parallel projection: the eight parameters of a
      // homography from its few matches are ill-conditioned (the outline folds), the six of an
      // affine map are not. The alignment stage restores the perspective afterwards.
      const features::ModelFit affine =
          fit_cluster(q1, q2, local, options, features::Model::affine);
      if (affine.ok && affine.inliers >= options.min_inliers) {
        const std::vector<cv::Point2f> outline = face_outline(model, affine.H);
        if (plausible(outline, options)) {
          fit = affine;
          d.H = affine.H;
          d.outline = outline;
        }
      }
    }
    if (!plausible(d.outline, options)) {
      if (reason == Reason::none || reason == Reason::too_few_inliers)
        reason = Reason::implausible_outline;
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
    if (options.guided.enabled) refine_by_guided_matching(model, image, options, d);
    // Guided matching looks at every keypoint, used or not: a candidate it moved onto an instance
    // already accepted is that instance again, not a second one.
    const cv::Vec3d c = d.H * cv::Vec3d(0, 0, 1);
    const cv::Point2f centre(static_cast<float>(c[0] / c[2]), static_cast<float>(c[1] / c[2]));
    bool again = false;
    for (const Detection& prev : out)
      again = again || cv::pointPolygonTest(prev.outline, centre, false) >= 0;
    if (again) continue;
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

}  // namespace sg::locate
