#include "locate/locator.hpp"

#include "locate/candidate_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <optional>
#include <stdexcept>

#include <opencv2/flann.hpp>
#include <opencv2/imgproc.hpp>

#include "features/binary_index.hpp"
#include "features/reusable_buffer.hpp"
#include "locate/face_template.hpp"
#include "stereo/epipolar_filter.hpp"
#include "stereo/rectifier.hpp"

namespace sg::locate {
namespace {

// How far in the pipeline a candidate got before it was turned down (more: farther).
int stage_of(Reason r) {
  switch (r) {
    case Reason::none:
    case Reason::ambiguous:
    case Reason::no_match:
      return 0;
    case Reason::too_few_inliers:
      return 1;
    case Reason::implausible_outline:
      return 2;
    case Reason::left_alignment_failed:
      return 3;
    case Reason::few_stereo_matches:
    case Reason::out_of_depth_range:
      return 4;
    case Reason::no_pose:
      return 5;
    case Reason::right_alignment_failed:
      return 6;
    case Reason::stereo_disagreement:
      return 7;
    case Reason::not_planar:
    case Reason::high_reprojection:
    case Reason::centre_mismatch:
      return 8;
    case Reason::uncertain_pose:
      return 9;
  }
  return 0;
}

// A keypoint pass's name in the rejected lines: its resampling ("x1.5").
std::string pass_name(double k) {
  char b[16];
  std::snprintf(b, sizeof b, "x%g", k);
  return b;
}

}  // namespace

struct Locator::Impl {
  WorkpieceModel model;
  calib::StereoCalibration calib;
  cv::Affine3d T_base_cam;
  LocateOptions opt;
  stereo::RectifiedRig cam;
  stereo::Rectifier rectifier;
  features::Extractor extractor;
  stereo::RegionMatchOptions region;
  cv::Mat upsampled;                       // the resampled left image: a view of ...
  cv::Mat upsampled_storage;               // ... this (features::reuse), kept between calls
  cv::Ptr<cv::DescriptorMatcher> index;    // LocateOptions::lsh_index, multi_index_min_rows
  std::optional<SupportPlane> last_plane;  // the last whole image's (LocateOptions::table_prior)

  // locate() and track(): the instances of `last` (none: locate) are tried first, each from its
  // pose (LocateOptions::track_last_pose). plane_view false: the plane view's search is skipped.
  LocateResult run(const cv::Mat& left, const cv::Mat& right, const cv::Rect& region,
                   const std::vector<Instance>& last, bool plane_view = true);

  Impl(WorkpieceModel m, const calib::StereoCalibration& c, const cv::Affine3d& T, LocateOptions o)
      : model(std::move(m)),
        calib(c),
        T_base_cam(T),
        opt(std::move(o)),
        cam(c),
        rectifier(c),
        extractor(features::make_extractor(model.detector, model.descriptor, opt.extractor)) {
    prepare_face_halvings(model);
    const stereo::EpipolarLimits lim =
        stereo::limits_for_depth_range(cam.focal(), cam.baseline(), opt.z_min, opt.z_max);
    region = opt.region;
    region.min_disparity = std::max(1.0, lim.min_disparity);
    region.max_disparity = lim.max_disparity;
    // One-time set-up here, not in the first locate(): the resampled image's buffer and the
    // extractor's, at the whole image's size and the finest resampling locate() uses.
    const cv::Size full = c.image_size;
    const double k = std::max(opt.upsample, opt.retry_upsample);
    cv::Size extracted = full;
    if (k > 1.0) {
      upsampled = features::reuse(upsampled_storage, cv::saturate_cast<int>(full.height * k),
                                  cv::saturate_cast<int>(full.width * k), CV_8UC1);
      cv::resize(cv::Mat::zeros(full, CV_8UC1), upsampled, {}, k, k, cv::INTER_LINEAR);
      extracted = upsampled.size();
    }
    extractor.reserve(extracted);
    if (opt.lsh_index && extractor.norm() == cv::NORM_HAMMING) {
      index = cv::makePtr<cv::FlannBasedMatcher>(cv::makePtr<cv::flann::LshIndexParams>(12, 20, 2));
      index->add(std::vector<cv::Mat>{model.descriptors});
      index->train();
    } else if (opt.multi_index_min_rows > 0 && model.size() >= opt.multi_index_min_rows &&
               extractor.norm() == cv::NORM_HAMMING) {
      index = features::make_binary_index_matcher(model.descriptors, {opt.multi_index_radius});
    }
  }
};

cv::Rect tracking_region(const Instance& instance, cv::Size image) {
  const cv::Rect b = cv::boundingRect(instance.outline_px);
  const int grow = std::max(48, static_cast<int>(0.6 * std::max(b.width, b.height)));
  return cv::Rect(b.x - grow, b.y - grow, b.width + 2 * grow, b.height + 2 * grow) &
         cv::Rect(0, 0, image.width, image.height);
}

Locator::Locator(WorkpieceModel model, const calib::StereoCalibration& calib,
                 const cv::Affine3d& T_base_cam, LocateOptions options) {
  if (model.keypoints.empty() || model.descriptors.rows != model.size() ||
      model.object_points.size() != model.keypoints.size())
    throw std::invalid_argument("locate: the workpiece model has no (or inconsistent) keypoints");
  if (calib.K1.empty() || calib.K2.empty() || calib.image_size.area() == 0)
    throw std::invalid_argument("locate: the calibration has no intrinsics or image size");
  if (!(options.upsample >= 1.0) || options.upsample > 4.0)
    throw std::invalid_argument("locate: upsample must be within 1..4");
  if (!(options.retry_upsample >= 0.0) || options.retry_upsample > 4.0)
    throw std::invalid_argument("locate: retry_upsample must be within 0..4");
  if (!(options.z_min > 0) || !(options.z_max > options.z_min))
    throw std::invalid_argument("locate: depth range needs 0 < z_min < z_max");
  impl_ = std::make_unique<Impl>(std::move(model), calib, T_base_cam, std::move(options));
}

Locator::~Locator() = default;
Locator::Locator(Locator&&) noexcept = default;
Locator& Locator::operator=(Locator&&) noexcept = default;
const WorkpieceModel& Locator::model() const {
  return impl_->model;
}
const LocateOptions& Locator::options() const {
  return impl_->opt;
}

LocateResult Locator::locate(const cv::Mat& left, const cv::Mat& right) {
  return locate(left, right, cv::Rect());
}

LocateResult Locator::locate(const cv::Mat& left, const cv::Mat& right, const cv::Rect& region) {
  return impl_->run(left, right, region, {});
}

LocateResult Locator::locate(const cv::Mat& left, const cv::Mat& right,
                             PlaneViewSearch plane_view) {
  return impl_->run(left, right, cv::Rect(), {}, plane_view == PlaneViewSearch::if_enabled);
}

LocateResult Locator::track(const cv::Mat& left, const cv::Mat& right, const Instance& last) {
  return track(left, right, std::vector<Instance>{last});
}

LocateResult Locator::track(const cv::Mat& left, const cv::Mat& right,
                            const std::vector<Instance>& last) {
  // The area around all of them: an instance without an outline makes it the whole image.
  cv::Rect region;
  for (const Instance& in : last) {
    if (in.outline_px.empty()) {
      region = cv::Rect();
      break;
    }
    const cv::Rect r = tracking_region(in, impl_->calib.image_size);
    region = region.empty() ? r : (region | r);
  }
  return impl_->run(left, right, region,
                    impl_->opt.track_last_pose ? last : std::vector<Instance>{});
}

LocateResult Locator::redetect(const cv::Mat& left, const cv::Mat& right,
                               const std::vector<Instance>& last) {
  if (last.empty()) return locate(left, right);
  // The tracked parts first, in their order (the daemon grasps the first: it stays the same
  // part), then the whole image's new ones.
  LocateResult r = track(left, right, last);
  const LocateResult t = locate(left, right);
  const double apart = 0.5 * std::min(impl_->model.face_width, impl_->model.face_height);
  for (const Instance& in : t.instances) {
    bool seen = false;
    for (const Instance& w : r.instances)
      seen = seen || cv::norm(w.T_cam_obj.translation() - in.T_cam_obj.translation()) < apart;
    if (!seen) r.instances.push_back(in);
  }
  StageTimings& a = r.timings_ms;
  const StageTimings& b = t.timings_ms;
  for (auto [x, y] :
       {std::pair{&a.rectify, b.rectify}, std::pair{&a.features, b.features},
        std::pair{&a.match, b.match}, std::pair{&a.homography, b.homography},
        std::pair{&a.stereo, b.stereo}, std::pair{&a.centre, b.centre}, std::pair{&a.pose, b.pose},
        std::pair{&a.align, b.align}, std::pair{&a.total, b.total}})
    *x += y;
  r.features += t.features;
  r.matches += t.matches;
  r.candidates += t.candidates;
  r.rejected.insert(r.rejected.end(), t.rejected.begin(), t.rejected.end());
  r.rejected_reasons.insert(r.rejected_reasons.end(), t.rejected_reasons.begin(),
                            t.rejected_reasons.end());
  r.rejected_outlines.insert(r.rejected_outlines.end(), t.rejected_outlines.begin(),
                             t.rejected_outlines.end());
  r.found = !r.instances.empty();
  if (r.found) r.reason = Reason::none;
  return r;
}

LocateResult Locator::Impl::run(const cv::Mat& left, const cv::Mat& right, const cv::Rect& region,
                                const std::vector<Instance>& last, bool plane_view) {
  Impl& s = *this;
  const LocateOptions& o = s.opt;
  if (left.empty() || right.empty() || left.depth() != CV_8U || right.depth() != CV_8U)
    throw std::invalid_argument("locate: empty or non 8-bit image");
  if (left.size() != s.calib.image_size || right.size() != s.calib.image_size)
    throw std::invalid_argument("locate: image size " + std::to_string(left.cols) + "x" +
                                std::to_string(left.rows) + " differs from the calibration's " +
                                std::to_string(s.calib.image_size.width) + "x" +
                                std::to_string(s.calib.image_size.height));
  LocateResult res;
  StageTimings& tm = res.timings_ms;
  const auto t_start = Clock::now();

  // The search area in rectified pixels: the rectified region's bounding box.
  const cv::Rect full(0, 0, s.calib.image_size.width, s.calib.image_size.height);
  // A raw left region's rectified bounding box (the whole image when it is empty or too small
  // for the detector).
  auto rectified_area = [&](const cv::Rect& raw) {
    if (raw.empty()) return full;
    std::vector<cv::Point2f> edge;
    for (int i = 0; i <= 4; ++i) {
      const float a = static_cast<float>(i) / 4.f;
      const float x0 = static_cast<float>(raw.x), y0 = static_cast<float>(raw.y);
      const float x1 = static_cast<float>(raw.br().x), y1 = static_cast<float>(raw.br().y);
      edge.insert(edge.end(), {{x0 + a * (x1 - x0), y0},
                               {x0 + a * (x1 - x0), y1},
                               {x0, y0 + a * (y1 - y0)},
                               {x1, y0 + a * (y1 - y0)}});
    }
    const cv::Rect r = cv::boundingRect(s.rectifier.rectify_left_points(edge)) & full;
    const int min_side = static_cast<int>(std::ceil(40.0 / o.upsample));
    return r.width < min_side || r.height < min_side ? full : r;
  };
  const cv::Rect area = rectified_area(region);
  // Rectified rows are the same in both images: only the area's rows (+ the ECC and region
  // matching margins) are rectified, in both; in the left image the area's columns, in the
  // right ones the same shifted by the disparity range.
  const int margin = 24;
  const cv::Range rows(std::max(0, area.y - margin), std::min(full.height, area.br().y + margin));
  const cv::Rect left_area(area.x - margin, rows.start, area.width + 2 * margin, rows.size());
  const int d_min = static_cast<int>(std::floor(s.region.min_disparity)),
            d_max = static_cast<int>(std::ceil(s.region.max_disparity));
  const cv::Rect right_area(left_area.x - d_max - s.region.half_window, rows.start,
                            left_area.width + d_max - d_min + 2 * s.region.half_window,
                            rows.size());

  // Right image: rectified and prepared for region matching, on a second thread if allowed.
  double right_ms = 0;
  auto prepare_right = [&]() {
    const auto t0 = Clock::now();
    cv::Mat r = s.rectifier.rectify_grey(stereo::Rectifier::Camera::right, right, right_area);
    right_ms = ms_since(t0);
    return r;
  };
  std::future<cv::Mat> right_future;
  cv::Mat right_rect;
  if (o.threads >= 2) right_future = std::async(std::launch::async, prepare_right);

  auto t0 = Clock::now();
  const cv::Mat left_rect =
      s.rectifier.rectify_grey(stereo::Rectifier::Camera::left, left, left_area);
  tm.rectify = ms_since(t0);
  res.searched = area;
  std::optional<stereo::RegionMatcher> matcher;  // made when the first candidate needs it
  auto need_right = [&]() {
    if (!right_rect.empty()) return;
    if (right_future.valid()) {
      right_rect = right_future.get();
    } else {
      right_rect = prepare_right();
      tm.rectify += right_ms;
    }
  };
  // The support plane (the table), once per pair when first needed: over the whole image it is
  // measured, and kept for the tracking pairs after it (within a tracking region the dominant
  // plane may be the part's own face).
  std::optional<SupportPlane> plane;
  bool plane_tried = false;
  auto support = [&]() -> const SupportPlane* {
    if (!plane_tried) {
      plane_tried = true;
      if (area == full) {
        need_right();
        const auto t1 = Clock::now();
        plane = support_plane(left_rect, right_rect, area, s.region.min_disparity,
                              s.region.max_disparity, s.cam, o.plane_view);
        tm.pose += ms_since(t1);
        s.last_plane = plane;  // none measured: none kept (an old pair's may be stale)
      } else {
        plane = s.last_plane;
      }
    }
    return plane ? &*plane : nullptr;
  };
  Reason why = Reason::none;
  bool first_reject = true;
  // Every candidate of a pass verified (check_candidate); `pass` names the pass in the lines of
  // the ones turned down, k is the pass's resampling.
  auto verify = [&](const std::vector<Detection>& dets, const features::Features& f, double k,
                    const std::string& pass, const char* found_by) {
    if (dets.empty()) return;
    if (!matcher) {
      need_right();
      t0 = Clock::now();
      matcher.emplace(left_rect, right_rect, s.region);
      tm.stereo += ms_since(t0);
    }
    const CandidateContext ctx{s.model, s.calib,   s.cam,      s.rectifier, s.T_base_cam,
                               o,       left_rect, right_rect, *matcher,    support};
    // A candidate turned down: a line for the user; the farthest one's reason is the result's.
    auto reject = [&](const Detection& det, Reason r, const std::string& what) {
      if (first_reject || stage_of(r) > stage_of(why)) why = r;
      first_reject = false;
      res.rejected.push_back("candidate " + std::to_string(++res.candidates) + " (" + pass +
                             "): " + to_string(r) + ": " + what);
      res.rejected_reasons.push_back(r);
      res.rejected_outlines.push_back(s.rectifier.unrectify_left_points(det.outline));
    };
    for (const Detection& det : dets) {
      CandidateCheck v = check_candidate(ctx, f, det, tm);
      if (!v.ok) {
        reject(det, v.reason, v.why);
        continue;
      }
      // One face found twice (outline candidates of one face, or a keypoint pass's): the first.
      const double apart = 0.5 * std::min(s.model.face_width, s.model.face_height);
      bool duplicate = false;
      for (const Instance& in : res.instances)
        duplicate = duplicate || cv::norm(in.T_cam_obj.translation() -
                                          v.instance.T_cam_obj.translation()) < apart;
      if (duplicate) continue;
      v.instance.upsample = k;
      v.instance.found_by = found_by;
      ++res.candidates;
      res.instances.push_back(std::move(v.instance));
    }
  };
  // The largest face a candidate may claim (RecogniseOptions::max_face_px, else from z_min).
  RecogniseOptions ro = o.recognise;
  if (ro.max_face_px <= 0) ro.max_face_px = largest_face_px(s.model, s.cam.focal(), o.z_min);
  // One pass: features of the left image resampled by k, matched, recognised, and every
  // candidate verified; the instances and rejections are added to res.
  auto run_pass = [&](double k) {
    t0 = Clock::now();
    features::Features f;
    // SURF's finest filter (9 px) is coarse for a face of 60-100 px: resampled, the image shows it
    // the finer texture (seen: 73 % -> 98 % of the parts found at 1.5x, BENCHMARKS.md).
    if (k > 1.0) {
      // The destination already has the size resize() gives for factor k, so it writes in place.
      s.upsampled = features::reuse(s.upsampled_storage, cv::saturate_cast<int>(area.height * k),
                                    cv::saturate_cast<int>(area.width * k), CV_8UC1);
      cv::resize(left_rect(area), s.upsampled, {}, k, k, cv::INTER_LINEAR);
      f = s.extractor.extract(s.upsampled);
    } else {
      f = s.extractor.extract(left_rect(area));
    }
    // Back to rectified pixels (pixel centres: x = (x_k + 0.5) / k - 0.5, then the area's offset).
    const float inv = static_cast<float>(1.0 / k);
    const cv::Point2f off(static_cast<float>(area.x), static_cast<float>(area.y));
    for (auto& kp : f.keypoints) {
      kp.pt = (kp.pt + cv::Point2f(0.5f, 0.5f)) * inv - cv::Point2f(0.5f, 0.5f) + off;
      kp.size *= inv;
    }
    tm.features += ms_since(t0);
    res.features += static_cast<int>(f.keypoints.size());
    t0 = Clock::now();
    const std::vector<cv::DMatch> matches =
        match_to_model(s.model, f, s.extractor.norm(), o.recognise, s.index.get());
    tm.match += ms_since(t0);
    res.matches += static_cast<int>(matches.size());
    t0 = Clock::now();
    Reason pass_why = Reason::none;
    const std::vector<Detection> dets =
        recognise(s.model, f, matches, left_rect.size(), ro, &pass_why);
    tm.homography += ms_since(t0);
    if (first_reject && stage_of(pass_why) >= stage_of(why)) why = pass_why;

    verify(dets, f, k, pass_name(k), "keypoints");
  };
  // Tracking: each face aligned where the previous pair's pose puts it, verified as any
  // candidate; no features are extracted when all of them hold.
  for (const Instance& previous : last) {
    // A candidate of the face at H, without keypoints, verified as any other.
    auto verify_at = [&](const cv::Matx33d& H, const char* pass) {
      Detection det;
      det.H = H;
      det.outline = face_outline(s.model, H);
      det.region = cv::boundingRect(det.outline) & cv::Rect(0, 0, left_rect.cols, left_rect.rows);
      det.guide_from_left_face = true;
      if (!det.region.empty()) verify({det}, features::Features{}, 1.0, pass, "last_pose");
    };
    const cv::Affine3d T_rect_obj =
        cv::Affine3d(s.cam.R1(), cv::Vec3d(0, 0, 0)) * previous.T_cam_obj;
    const cv::Matx33d H_last = left_homography_from_pose(s.model, T_rect_obj, s.cam);
    const size_t before = res.instances.size();
    verify_at(H_last, "last pose");
    // Moved beyond the alignment's reach: the face searched for over the area, then aligned.
    if (res.instances.size() == before && o.track_search) {
      t0 = Clock::now();
      const cv::Rect searched = previous.outline_px.empty()
                                    ? area
                                    : rectified_area(tracking_region(previous, full.size())) & area;
      std::optional<cv::Matx33d> H =
          search_face(s.model, left_rect, H_last, searched, o.track_search_min_score, {0.0});
      tm.homography += ms_since(t0);
      if (H) verify_at(*H, "last pose, searched");
      // Not there as it was turned: the face turned by +-step, +-2 step, ... (a turned one may
      // outscore the true unturned face, hence after it).
      std::vector<double> turns;
      for (double t = o.track_search_turn_step_deg;
           o.track_search_turn_step_deg > 0 && t <= o.track_search_max_turn_deg + 1e-9;
           t += o.track_search_turn_step_deg)
        turns.insert(turns.end(), {t, -t});
      if (res.instances.size() == before && !turns.empty()) {
        t0 = Clock::now();
        H = search_face(s.model, left_rect, H_last, searched, o.track_search_min_score, turns);
        tm.homography += ms_since(t0);
        if (H) verify_at(*H, "last pose, searched turned");
      }
    }
  }
  // One of the tracked parts not found from its last pose: the features (the instances found
  // already are not added twice).
  if (res.instances.size() < std::max<size_t>(1, last.size())) run_pass(o.upsample);
  // Coarse to fine: a small or far face shows SURF too few of its fine features at the first
  // pass's resampling; when that pass found nothing, the image is searched again finer.
  if (res.instances.empty() && o.retry_upsample > o.upsample) run_pass(o.retry_upsample);
  // Neither found it: the outlines, for a face too plain, small or steep for its keypoints.
  if (res.instances.empty() && o.outline.enabled && !s.model.face_image.empty()) {
    t0 = Clock::now();
    const std::vector<Detection> dets =
        outline_candidates(s.model, left_rect, area, s.cam, o.z_min, o.z_max, ro.min_side_px,
                           ro.max_face_px, o.outline);
    tm.homography += ms_since(t0);
    verify(dets, features::Features{}, 1.0, "outline", "outline");
  }
  // Nor those: the face searched for on the support plane (a part lying on the table). Over the
  // whole image only: within a tracking region the dominant plane may be the part's own face.
  if (res.instances.empty() && plane_view && o.plane_view.enabled && !s.model.face_image.empty() &&
      area == full) {
    const SupportPlane* table = support();
    t0 = Clock::now();
    std::vector<Detection> dets;
    if (table)
      dets = plane_view_candidates(s.model, left_rect, area, s.cam, *table, o.z_min, o.z_max,
                                   o.plane_view);
    tm.homography += ms_since(t0);
    verify(dets, features::Features{}, 1.0, "plane view", "plane_view");
  }
  if (right_future.valid()) right_future.get();
  // Most inliers first; stable: the parts tracked from their last poses (0 inliers) keep the
  // order they were tracked in, so the first stays the same part from pair to pair.
  std::stable_sort(res.instances.begin(), res.instances.end(),
                   [](const Instance& a, const Instance& b) { return a.inliers > b.inliers; });
  res.found = !res.instances.empty();
  res.reason = res.found ? Reason::none : (why == Reason::none ? Reason::no_match : why);
  tm.total = ms_since(t_start);
  return res;
}

}  // namespace sg::locate
