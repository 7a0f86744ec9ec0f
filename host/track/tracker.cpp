#include "track/tracker.hpp"

#include <algorithm>
#include <cmath>

namespace sg::track {

namespace {

cv::Point2f half_extent(const std::array<cv::Point2f, 4>& c) {
  float x0 = c[0].x, x1 = c[0].x, y0 = c[0].y, y1 = c[0].y;
  for (const cv::Point2f& p : c) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return {0.5f * (x1 - x0), 0.5f * (y1 - y0)};
}

}  // namespace

Tracker::Tracker(Target target, const TrackOptions& options)
    : options_(options),
      detector_(std::move(target), options.detect),
      predictor_(options.predictor) {}

void Tracker::reset() {
  tracking_ = false;
}

int Tracker::level_for_scale(double scale) const {
  // The level where the target has at least the resolution it was taught at.
  const int taught = detector_.target().level;
  const int level = taught + (scale > 1 ? static_cast<int>(std::floor(std::log2(scale))) : 0);
  return std::clamp(level, std::min(taught, 0), options_.max_level);
}

cv::Rect Tracker::region_around(const cv::Point2f& c, const cv::Point2f& h, const cv::Point2f& s,
                                const cv::Size& frame) const {
  const double hx =
      h.x * options_.region_margin + options_.region_sigmas * s.x + options_.region_pad_px;
  const double hy =
      h.y * options_.region_margin + options_.region_sigmas * s.y + options_.region_pad_px;
  const int side = detector_.min_region_side();
  const double mx = std::max(hx, 0.5 * side), my = std::max(hy, 0.5 * side);
  cv::Rect r(static_cast<int>(std::floor(c.x - mx)), static_cast<int>(std::floor(c.y - my)),
             static_cast<int>(std::ceil(2 * mx)), static_cast<int>(std::ceil(2 * my)));
  return r & cv::Rect(0, 0, frame.width, frame.height);
}

Detection Tracker::redetect(const cv::Mat& frame, cv::Rect& region, int& level) {
  const Target& t = detector_.target();
  const double taught_side = std::min(t.crop.width, t.crop.height);
  // Coarse first, when the target (at its last known scale) keeps enough pixels at half size.
  if (taught_side * last_scale_ / 2 >= options_.coarse_min_target_px && options_.max_level >= 1) {
    const Detection coarse = detector_.detect(frame, {}, 1);
    if (coarse.found) {
      level = level_for_scale(coarse.scale);
      region = region_around(coarse.centre, half_extent(coarse.corners), {2.f, 2.f}, frame.size());
      const Detection fine = detector_.detect(frame, region, level);
      if (fine.found) return fine;
    }
  }
  level = level_for_scale(last_scale_);
  region = cv::Rect(0, 0, frame.cols, frame.rows);
  return detector_.detect(frame, region, level);
}

TrackResult Tracker::step(const cv::Mat& frame, double t) {
  const int64_t t0 = cv::getTickCount();
  TrackResult r;
  r.frame = frame_++;
  r.t = t;
  Detection d;
  bool searched = false;
  if (tracking_ && predictor_.initialised()) {
    const Prediction p = predictor_.predict(t);
    r.region = region_around(p.centre, last_half_extent_, p.sigma, frame.size());
    r.level = level_for_scale(last_scale_);
    d = detector_.detect(frame, r.region, r.level);
    searched = true;
  } else if (frame.empty()) {
    d = detector_.detect(frame);  // throws
  }
  if (!searched || !d.found) {
    r.redetected = true;
    d = redetect(frame, r.region, r.level);
  }
  if (d.found) {
    if (tracking_)
      predictor_.update(d.centre, t);
    else
      predictor_.reset(d.centre, t);
    tracking_ = true;
    last_scale_ = d.scale;
    last_half_extent_ = half_extent(d.corners);
  } else {
    tracking_ = false;
  }
  r.found = d.found;
  r.centre = d.centre;
  r.corners = d.corners;
  r.inliers = d.inliers;
  r.confidence = d.confidence;
  r.detection = std::move(d);
  r.time_ms = 1000.0 * static_cast<double>(cv::getTickCount() - t0) / cv::getTickFrequency();
  return r;
}

}  // namespace sg::track
