// A generated video with known truth for the tracker's tests and benchmark: the 384 px baboon
// texture (shrunk to `target_px`) moves over a fruits background in a 640x480 frame along a
// smooth path, turning and changing its size a little, with sensor noise. The truth of every
// frame is the affine map from the taught photo (frame 0) to that frame.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_data.hpp"

namespace sg::test {

struct GeneratedFrame {
  cv::Mat image;        // 8-bit BGR
  double t = 0;         // s
  cv::Matx23d A;        // target-texture pixels -> frame pixels
  bool visible = true;  // false: the target is not in the frame
};

struct GeneratedSequence {
  cv::Mat texture;  // the target's texture (target_px square)
  std::vector<GeneratedFrame> frames;
  cv::Rect crop;  // the target's box in frame 0 (where it is axis-aligned)
  cv::Point2d texture_centre() const {
    return {0.5 * (texture.cols - 1), 0.5 * (texture.rows - 1)};
  }
  cv::Point2d centre(size_t i) const {
    const cv::Point2d c = texture_centre();
    const cv::Matx23d& A = frames[i].A;
    return {A(0, 0) * c.x + A(0, 1) * c.y + A(0, 2), A(1, 0) * c.x + A(1, 1) * c.y + A(1, 2)};
  }
};

inline cv::Mat load_texture(const std::string& name) {
  const cv::Mat m = cv::imread(source_path("tools/assets/textures/" + name + ".jpg").string());
  if (m.empty()) throw std::runtime_error("texture " + name + " not found");
  return m;
}

// n frames at `fps`; frames in [gap_begin, gap_end) show the background only.
inline GeneratedSequence generate_sequence(int n, double fps = 30, int target_px = 160,
                                           int gap_begin = -1, int gap_end = -1,
                                           unsigned seed = 1) {
  GeneratedSequence s;
  cv::resize(load_texture("baboon"), s.texture, cv::Size(target_px, target_px), 0, 0,
             cv::INTER_AREA);
  cv::Mat bg;
  cv::resize(load_texture("fruits"), bg, cv::Size(640, 480), 0, 0, cv::INTER_LINEAR);
  cv::RNG rng(seed);
  const cv::Mat mask(s.texture.size(), CV_8U, cv::Scalar(255));
  for (int i = 0; i < n; ++i) {
    GeneratedFrame f;
    f.t = i / fps;
    // Lissajous path in the frame, +-10 deg rotation, +-10 % scale.
    const double u = f.t;
    const double cx = 320 + 170 * std::sin(0.9 * u), cy = 240 + 110 * std::sin(1.3 * u + 0.3);
    const double ang = i == 0 ? 0.0 : 0.17 * std::sin(0.7 * u);
    const double sc = 1.0 + 0.1 * std::sin(0.5 * u);
    const double c = sc * std::cos(ang), sn = sc * std::sin(ang);
    const cv::Point2d tc = s.texture_centre();
    const double x0 = (i == 0) ? std::round(cx - tc.x) + tc.x : cx;
    const double y0 = (i == 0) ? std::round(cy - tc.y) + tc.y : cy;
    f.A = cv::Matx23d(c, -sn, x0 - (c * tc.x - sn * tc.y), sn, c, y0 - (sn * tc.x + c * tc.y));
    f.image = bg.clone();
    f.visible = !(i >= gap_begin && i < gap_end);
    if (f.visible) {
      cv::Mat warped, wmask;
      cv::warpAffine(s.texture, warped, cv::Mat(f.A), bg.size(), cv::INTER_LINEAR);
      cv::warpAffine(mask, wmask, cv::Mat(f.A), bg.size(), cv::INTER_LINEAR);
      cv::erode(wmask, wmask, cv::Mat());
      warped.copyTo(f.image, wmask);
    }
    cv::Mat noise(f.image.size(), CV_16SC3);
    rng.fill(noise, cv::RNG::NORMAL, 0, 2.0);
    cv::Mat img16;
    f.image.convertTo(img16, CV_16SC3);
    img16 += noise;
    img16.convertTo(f.image, CV_8UC3);
    s.frames.push_back(std::move(f));
  }
  const cv::Matx23d& A0 = s.frames[0].A;
  s.crop = cv::Rect(static_cast<int>(std::lround(A0(0, 2))),
                    static_cast<int>(std::lround(A0(1, 2))), s.texture.cols, s.texture.rows);
  return s;
}

}  // namespace sg::test
