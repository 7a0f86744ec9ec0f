// One recognised candidate through the rest of locate: left alignment, stereo, pose, the right
// face's agreement and the checks (LocateOptions), as Locator runs it for every candidate of a
// pass. Internal to host/locate: Locator is the interface.
#pragma once

#include <chrono>
#include <functional>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include "calib/stereo_calibration.hpp"
#include "locate/locate_stages.hpp"
#include "locate/locator.hpp"
#include "stereo/rectifier.hpp"
#include "stereo/region_match.hpp"
#include "stereo/triangulate.hpp"

namespace sg::locate {

using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// What every candidate of one locate() call shares (rectified images, the matcher over them).
struct CandidateContext {
  const WorkpieceModel& model;
  const calib::StereoCalibration& calib;
  const stereo::RectifiedRig& cam;
  const stereo::Rectifier& rectifier;
  const cv::Affine3d& T_base_cam;
  const LocateOptions& options;
  const cv::Mat& left_rect;
  const cv::Mat& right_rect;
  const stereo::RegionMatcher& matcher;
  // The support plane of this pair (or the last whole image's), computed when first asked for;
  // nullptr when there is none.
  std::function<const SupportPlane*()> support;
};

struct CandidateCheck {
  bool ok = false;
  Instance instance;             // ok: the instance (its `upsample` left to the caller)
  Reason reason = Reason::none;  // not ok: why, and a line for the user
  std::string why;
};

// `f`: the pass's left features (rectified pixels), `det` one of recognise()'s detections. The
// stages' times are added to `tm`.
CandidateCheck check_candidate(const CandidateContext& c, const features::Features& f,
                               const Detection& det, StageTimings& tm);

}  // namespace sg::locate
