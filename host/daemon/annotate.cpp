#include "daemon/annotate.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>

namespace sg::daemon {
namespace {

void draw_axes(cv::Mat& img, const cv::Affine3d& T, const calib::StereoCalibration& c, double len,
               int thickness) {
  std::vector<cv::Point3d> pts{{0, 0, 0}, {len, 0, 0}, {0, len, 0}, {0, 0, len}};
  std::vector<cv::Point2d> px;
  cv::projectPoints(pts, T.rvec(), T.translation(), c.K1, c.D1, px);
  const cv::Scalar col[3] = {{0, 0, 255}, {0, 200, 0}, {255, 80, 0}};
  for (int i = 0; i < 3; ++i)
    cv::line(img, px[0], px[static_cast<size_t>(i) + 1], col[i], thickness, cv::LINE_AA);
}

}  // namespace

cv::Mat annotate(const GraspRecord& g, const calib::StereoCalibration& calib,
                 const std::optional<cv::Affine3d>& T_cam_true) {
  cv::Mat img;
  if (g.left.empty()) return cv::Mat(calib.image_size, CV_8UC3, cv::Scalar::all(0));
  if (g.left.channels() == 1) {
    cv::cvtColor(g.left, img, cv::COLOR_GRAY2BGR);
  } else {
    img = g.left.clone();
  }
  // The model's keypoints projected with the measured pose: where the matched features sit.
  const auto& in = g.instance;
  const auto& outline = in.outline_px;
  for (size_t i = 0; i < outline.size(); ++i)
    cv::line(img, outline[i], outline[(i + 1) % outline.size()], {0, 255, 255}, 2, cv::LINE_AA);
  for (const auto& inst : g.locate.instances)
    if (&inst != &g.locate.instances.front())
      for (size_t i = 0; i < inst.outline_px.size(); ++i)
        cv::line(img, inst.outline_px[i], inst.outline_px[(i + 1) % inst.outline_px.size()],
                 {0, 160, 255}, 1, cv::LINE_AA);
  for (const auto& p : g.match_px) cv::circle(img, p, 2, {0, 255, 0}, 1, cv::LINE_AA);
  cv::drawMarker(img, in.centre_px, {255, 0, 255}, cv::MARKER_CROSS, 14, 2);
  if (T_cam_true) draw_axes(img, *T_cam_true, calib, 0.04, 1);
  draw_axes(img, g.T_cam_obj, calib, 0.05, 2);
  char b[160];
  std::snprintf(b, sizeof b, "inliers %d  stereo %d  reproj %.2f px  %s", in.inliers,
                in.stereo_points, in.reprojection_px, g.ok ? "grasped" : g.reason.c_str());
  cv::putText(img, b, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 3, cv::LINE_AA);
  cv::putText(img, b, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
  return img;
}

}  // namespace sg::daemon
