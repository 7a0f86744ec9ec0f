#include "web/live_frame.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>

namespace sg::web {

LiveFrame LiveFrame::from(const daemon::FrameEvent& e) {
  LiveFrame f;
  f.t = e.t;
  f.frame = e.frame;
  f.left = e.left;
  if (const locate::LocateResult* r = e.result) {
    f.found = r->found;
    f.reason = f.found ? "" : locate::to_string(r->reason);
    f.features = r->features;
    f.matches = r->matches;
    f.locate_ms = r->timings_ms.total;
    if (r->found && !r->instances.empty()) {
      const locate::Instance& in = r->instances.front();
      f.T_cam_obj = in.T_cam_obj;
      f.outline_px = in.outline_px;
      f.centre_px = in.centre_px;
      f.inliers = in.inliers;
    }
  }
  return f;
}

cv::Mat draw_live_frame(const LiveFrame& f, const cv::Mat& K1, const cv::Mat& D1) {
  cv::Mat img;
  if (f.left.empty()) return img;
  if (f.left.channels() == 1) {
    cv::cvtColor(f.left, img, cv::COLOR_GRAY2BGR);
  } else {
    img = f.left.clone();
  }
  if (f.found) {
    const auto& o = f.outline_px;
    for (size_t i = 0; i < o.size(); ++i)
      cv::line(img, o[i], o[(i + 1) % o.size()], {0, 255, 255}, 2, cv::LINE_AA);
    cv::drawMarker(img, f.centre_px, {255, 0, 255}, cv::MARKER_CROSS, 14, 2);
    if (!K1.empty()) {
      const std::vector<cv::Point3d> pts{{0, 0, 0}, {0.05, 0, 0}, {0, 0.05, 0}, {0, 0, 0.05}};
      std::vector<cv::Point2d> px;
      cv::projectPoints(pts, f.T_cam_obj.rvec(), f.T_cam_obj.translation(), K1, D1, px);
      const cv::Scalar col[3] = {{0, 0, 255}, {0, 200, 0}, {255, 80, 0}};
      for (size_t i = 0; i < 3; ++i) cv::line(img, px[0], px[i + 1], col[i], 2, cv::LINE_AA);
    }
  }
  char b[160];
  if (f.found) {
    std::snprintf(b, sizeof b, "frame %llu  found  inliers %d  locate %.1f ms",
                  static_cast<unsigned long long>(f.frame), f.inliers, f.locate_ms);
  } else {
    std::snprintf(b, sizeof b, "frame %llu  not found (%s)  features %d  matches %d",
                  static_cast<unsigned long long>(f.frame), f.reason.c_str(), f.features,
                  f.matches);
  }
  cv::putText(img, b, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 3, cv::LINE_AA);
  cv::putText(img, b, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
  return img;
}

std::vector<uchar> encode_live_frame(const LiveFrame& f, const cv::Mat& K1, const cv::Mat& D1,
                                     int quality) {
  std::vector<uchar> out;
  const cv::Mat img = draw_live_frame(f, K1, D1);
  if (img.empty()) return out;
  cv::imencode(".jpg", img, out, {cv::IMWRITE_JPEG_QUALITY, quality});
  return out;
}

}  // namespace sg::web
