#include "calib/calibration_report.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace sg::calib {

std::string format_view_table(const CalibrationReport& r) {
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf, "%-4s %-24s %-24s %8s %8s %8s  %s\n", "view", "left", "right",
                "left px", "right px", "pair px", "status");
  out += buf;
  for (size_t i = 0; i < r.views.size(); ++i) {
    const ViewReport& v = r.views[i];
    const std::string l = std::filesystem::path(v.left).filename().string();
    const std::string rr = std::filesystem::path(v.right).filename().string();
    if (v.used)
      std::snprintf(buf, sizeof buf, "%-4zu %-24s %-24s %8.3f %8.3f %8.3f  %s%s\n", i + 1,
                    l.c_str(), rr.c_str(), v.rms_left, v.rms_right, v.rms_stereo, v.status.c_str(),
                    v.outlier ? " (outlier)" : "");
    else
      std::snprintf(buf, sizeof buf, "%-4zu %-24s %-24s %8s %8s %8s  %s\n", i + 1, l.c_str(),
                    rr.c_str(), "-", "-", "-", v.status.c_str());
    out += buf;
  }
  std::snprintf(buf, sizeof buf,
                "RMS left %.4f px, right %.4f px, stereo %.4f px; %d views used, %d rejected\n",
                r.calib.rms_left, r.calib.rms_right, r.calib.rms_stereo, r.views_used,
                r.views_rejected);
  out += buf;
  return out;
}

cv::Mat plot_view_errors(const CalibrationReport& r) {
  std::vector<const ViewReport*> used;
  for (const auto& v : r.views)
    if (v.used) used.push_back(&v);
  const int W = std::max(480, 60 + 36 * static_cast<int>(used.size())), H = 330, x0 = 50, y0 = 290;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double vmax = 0.6;
  for (const auto* v : used) vmax = std::max({vmax, v->rms_left, v->rms_right, v->rms_stereo});
  const double sy = (y0 - 45) / vmax;
  cv::line(img, {x0, y0}, {W - 10, y0}, {0, 0, 0});
  cv::line(img, {x0, y0}, {x0, 20}, {0, 0, 0});
  for (double t = 0; t <= vmax + 1e-9; t += vmax > 2 ? 0.5 : 0.1) {
    const int y = y0 - static_cast<int>(t * sy);
    cv::line(img, {x0 - 4, y}, {x0, y}, {0, 0, 0});
    char b[16];
    std::snprintf(b, sizeof b, "%.1f", t);
    cv::putText(img, b, {5, y + 4}, cv::FONT_HERSHEY_PLAIN, 0.9, {0, 0, 0});
  }
  const int yt = y0 - static_cast<int>(0.5 * sy);
  cv::line(img, {x0, yt}, {W - 10, yt}, {0, 0, 200}, 1, cv::LINE_AA);
  cv::putText(img, "0.5 px", {W - 60, yt - 4}, cv::FONT_HERSHEY_PLAIN, 0.9, {0, 0, 200});
  const cv::Scalar col[3] = {{200, 120, 30}, {40, 160, 40}, {30, 30, 30}};
  for (size_t i = 0; i < used.size(); ++i) {
    const double e[3] = {used[i]->rms_left, used[i]->rms_right, used[i]->rms_stereo};
    const int xb = x0 + 8 + 36 * static_cast<int>(i);
    for (int k = 0; k < 3; ++k)
      cv::rectangle(img, {xb + 9 * k, y0 - static_cast<int>(e[k] * sy)}, {xb + 9 * k + 7, y0},
                    col[k], cv::FILLED);
    cv::putText(img, std::to_string(i + 1), {xb + 4, y0 + 16}, cv::FONT_HERSHEY_PLAIN, 0.9,
                {0, 0, 0});
    if (used[i]->outlier)
      cv::putText(img, "!", {xb + 8, y0 - static_cast<int>(std::max({e[0], e[1], e[2]}) * sy) - 4},
                  cv::FONT_HERSHEY_PLAIN, 1.2, {0, 0, 255}, 2);
  }
  cv::putText(img, "per-view RMS (px): left, right, stereo", {x0 + 10, 14}, cv::FONT_HERSHEY_PLAIN,
              1.0, {0, 0, 0});
  for (int k = 0; k < 3; ++k) {
    cv::rectangle(img, {x0 + 10 + 70 * k, H - 18}, {x0 + 18 + 70 * k, H - 10}, col[k], cv::FILLED);
    cv::putText(img,
                k == 0   ? "left"
                : k == 1 ? "right"
                         : "stereo",
                {x0 + 22 + 70 * k, H - 10}, cv::FONT_HERSHEY_PLAIN, 0.9, {0, 0, 0});
  }
  return img;
}

}  // namespace sg::calib
