// What the live view shows of one processed frame: the left raw image (shared pixels, never
// drawn on) and a copy of what was found in it, taken on the processing thread; drawn and
// JPEG-encoded later on the web view's own thread.
//
//   LiveFrame f = LiveFrame::from(event);                 // cheap: a header and a few numbers
//   std::vector<uchar> jpg = encode_live_frame(f, K1, D1, 75);
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "daemon/cell_observer.hpp"

namespace sg::web {

struct LiveFrame {
  double t = 0;
  uint64_t frame = 0;
  cv::Mat left;  // shares the daemon's pixels
  bool found = false;
  std::string reason;  // why nothing was found
  int features = 0, matches = 0;
  cv::Affine3d T_cam_obj;
  std::vector<cv::Point2f> outline_px;  // face corners (raw left pixels)
  cv::Point2f centre_px;
  int inliers = 0;
  double locate_ms = 0;

  static LiveFrame from(const daemon::FrameEvent& e);
};

// The left image with the detection drawn: the face outline (yellow), the edge centre (magenta
// cross), the object axes (x red, y green, z blue; when K1 is given) and a caption line.
cv::Mat draw_live_frame(const LiveFrame& f, const cv::Mat& K1, const cv::Mat& D1);

// draw_live_frame as JPEG bytes (quality 1-100); empty when the frame has no image.
std::vector<uchar> encode_live_frame(const LiveFrame& f, const cv::Mat& K1, const cv::Mat& D1,
                                     int quality);

}  // namespace sg::web
