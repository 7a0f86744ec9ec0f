// The dense alignment's template (sample_face_template): where the face is sampled several times
// smaller than the model's face image, it is halved first. The template must still sit where the
// homography puts the face (a half-pixel slip per halving would move it by 2^L source pixels),
// and a Locator's prepared halvings must give the same pixels as the ones computed on the spot.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "locate/face_template.hpp"

namespace {

using sg::locate::FaceTemplate;
using sg::locate::WorkpieceModel;

// A 120 x 80 mm face of 320 x 213 px, dark, with one bright disk centred at (x, y) mm.
WorkpieceModel disk_face(double x_mm, double y_mm) {
  WorkpieceModel m;
  m.face_width = 0.12;
  m.face_height = 0.08;
  m.face_image = cv::Mat(213, 320, CV_8UC1, cv::Scalar(20));
  const double cols_per_mm = 320 / 120.0, rows_per_mm = 213 / 80.0;
  // Pixel centres: column c is at x = -60 + (c + 0.5) / cols_per_mm; drawn with 4 fractional bits.
  const double c = (x_mm + 60) * cols_per_mm - 0.5, r = (40 - y_mm) * rows_per_mm - 0.5;
  cv::circle(
      m.face_image,
      cv::Point(static_cast<int>(std::lround(c * 16)), static_cast<int>(std::lround(r * 16))),
      6 * 16, cv::Scalar(230), cv::FILLED, cv::LINE_AA, 4);
  return m;
}

// Fronto-parallel: face mm (x right, y up) -> image px at s px per mm around (300, 200).
cv::Matx33d seen_at(double s) {
  return {s, 0, 300, 0, -s, 200, 0, 0, 1};
}

// The template's intensity-weighted centroid above its background, in face mm.
cv::Point2d centroid_mm(const FaceTemplate& t) {
  double sw = 0, su = 0, sv = 0;
  for (int v = 0; v < t.image.rows; ++v)
    for (int u = 0; u < t.image.cols; ++u) {
      const double w = std::max(0.0, t.image.at<uchar>(v, u) - 20.0);
      sw += w;
      su += w * u;
      sv += w * v;
    }
  const cv::Vec3d p = t.to_face * cv::Vec3d(su / sw, sv / sw, 1);
  return {p[0], p[1]};
}

TEST(FaceTemplate, SitsWhereTheHomographySeesTheFace) {
  const cv::Point2d truth(20.3, -9.7);
  const WorkpieceModel m = disk_face(truth.x, truth.y);
  // 2 px/mm: no halving; down to 0.2 px/mm: the face 13x smaller than its image, halved 3 times.
  for (const double s : {2.0, 1.0, 0.5, 0.3, 0.2}) {
    FaceTemplate t;
    ASSERT_TRUE(sg::locate::sample_face_template(m, seen_at(s), 1.0, 0.05, 2000, t)) << s;
    const cv::Point2d c = centroid_mm(t);
    const double pitch_mm = 1.0 / s;
    EXPECT_LT(std::hypot(c.x - truth.x, c.y - truth.y), 0.08 * pitch_mm)
        << s << " px/mm: centroid at (" << c.x << ", " << c.y << ") mm";
    // The template spans the face less its margins, whatever the halving dropped.
    const cv::Vec3d tl = t.to_face * cv::Vec3d(-0.5, -0.5, 1);
    EXPECT_NEAR(tl[0], -60 * 0.9, 1.2 * pitch_mm) << s;
    EXPECT_NEAR(tl[1], 40 * 0.9, 1.2 * pitch_mm) << s;
  }
}

TEST(FaceTemplate, PreparedHalvingsGiveTheSamePixels) {
  WorkpieceModel m = disk_face(-15, 12);
  WorkpieceModel prepared = m;
  sg::locate::prepare_face_halvings(prepared);
  ASSERT_GE(prepared.face_halvings.size(), 3u);
  EXPECT_EQ(prepared.face_halvings[0].cols, 160);
  EXPECT_EQ(prepared.face_halvings[0].rows, 106);  // the odd last row dropped
  // A slanted view as well as a fronto-parallel one.
  const cv::Matx33d slant(0.45, 0.08, 310, -0.03, -0.38, 190, 0.0004, -0.0002, 1);
  for (const cv::Matx33d& H : {seen_at(0.9), seen_at(0.35), seen_at(0.17), slant}) {
    FaceTemplate a, b;
    ASSERT_TRUE(sg::locate::sample_face_template(m, H, 1.0, 0.05, 2000, a));
    ASSERT_TRUE(sg::locate::sample_face_template(prepared, H, 1.0, 0.05, 2000, b));
    ASSERT_EQ(a.image.size(), b.image.size());
    EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
    for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(a.to_face.val[i], b.to_face.val[i]);
  }
}

}  // namespace
