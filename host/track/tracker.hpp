// Frame-to-frame tracking of the taught target (the IATS paper, sec. 3, at camera rate):
//
//   1. predict the centre at the frame's time (MotionPredictor, constant velocity) and search
//      a region around it, as large as the target's last extent plus the prediction's
//      uncertainty;
//   2. search that region on the level of the image pyramid (2^-level) where the target has
//      about the resolution it was taught at: coarser when it appears larger than taught,
//      enlarged (negative levels) when it was taught enlarged because it is small;
//   3. when it is lost (the first frame, or the region failed), re-detect over the whole
//      frame coarse-to-fine (the paper's sec. 2.1): first at half resolution, then at the
//      right level in the region around the coarse find; at full resolution if the coarse
//      level found nothing.
//
//   Tracker tr(sg::track::load_target("target.yaml"));
//   for (...) { TrackResult r = tr.step(frame, t); if (r.found) aim_at(r.centre); }
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>

#include "track/detect.hpp"
#include "track/motion_predictor.hpp"
#include "track/target.hpp"

namespace sg::track {

struct TrackOptions {
  DetectOptions detect;
  PredictorOptions predictor;
  double region_margin = 1.6;  // region half size / target half extent
  double region_sigmas = 4.0;  // plus this many standard deviations of the prediction
  int region_pad_px = 16;
  int coarse_min_target_px = 80;  // coarse re-detection only if the target keeps this size there
  int max_level = 2;
};

struct TrackResult {
  int64_t frame = 0;
  double t = 0;  // s, the frame's time as given
  bool found = false;
  cv::Point2f centre;
  std::array<cv::Point2f, 4> corners;
  int inliers = 0;
  double confidence = 0;
  double time_ms = 0;       // processing time of this frame
  bool redetected = false;  // the whole frame was searched
  cv::Rect region;          // the region of the reported search
  int level = 0;            // its pyramid level
  Detection detection;      // the reported search in full
};

class Tracker {
 public:
  explicit Tracker(Target target, const TrackOptions& options = {});

  // One frame at time t (s, increasing). Throws std::invalid_argument for an empty frame.
  TrackResult step(const cv::Mat& frame, double t);
  // Forget the motion: the next frame is searched whole.
  void reset();

  bool tracking() const { return tracking_; }
  const Target& target() const { return detector_.target(); }

 private:
  int level_for_scale(double scale) const;
  cv::Rect region_around(const cv::Point2f& centre, const cv::Point2f& half_extent,
                         const cv::Point2f& sigma, const cv::Size& frame) const;
  Detection redetect(const cv::Mat& frame, cv::Rect& region, int& level);

  TrackOptions options_;
  TargetDetector detector_;
  MotionPredictor predictor_;
  bool tracking_ = false;
  double last_scale_ = 1.0;
  cv::Point2f last_half_extent_;
  int64_t frame_ = 0;
};

}  // namespace sg::track
