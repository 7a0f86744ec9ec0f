#include "locate/face_rectify.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace sg::locate {
namespace {

std::string describe(const std::array<cv::Point2f, 4>& c) {
  std::ostringstream s;
  for (size_t i = 0; i < 4; ++i) s << (i ? " " : "") << c[i].x << "," << c[i].y;
  return s.str();
}

// Convex with the corners in clockwise order as seen in the image (y down).
bool convex_clockwise(const std::array<cv::Point2f, 4>& c) {
  for (size_t i = 0; i < 4; ++i) {
    const cv::Point2f a = c[(i + 1) % 4] - c[i], b = c[(i + 2) % 4] - c[(i + 1) % 4];
    if (a.cross(b) <= 0) return false;
  }
  return true;
}

}  // namespace

ReferenceView rectified_view(const cv::Mat& photo, const std::array<cv::Point2f, 4>& corners,
                             double face_width, double face_height) {
  const std::string where = "face corners " + describe(corners);
  if (photo.empty()) throw std::invalid_argument(where + ": empty photo");
  if (!(face_width > 0) || !(face_height > 0))
    throw std::invalid_argument(where + ": face width and height must be > 0");
  const cv::Rect2f inside(-0.5f, -0.5f, static_cast<float>(photo.cols),
                          static_cast<float>(photo.rows));
  for (const cv::Point2f& p : corners)
    if (!inside.contains(p))
      throw std::invalid_argument(where + ": outside the " + std::to_string(photo.cols) + "x" +
                                  std::to_string(photo.rows) + " photo");
  if (!convex_clockwise(corners))
    throw std::invalid_argument(where +
                                ": not a convex quad in the order top-left, top-right, "
                                "bottom-right, bottom-left");
  auto len = [&](int a, int b) { return cv::norm(corners[a] - corners[b]); };
  const double px_per_m = std::max(std::max(len(0, 1), len(3, 2)) / face_width,
                                   std::max(len(0, 3), len(1, 2)) / face_height);
  const cv::Size size(static_cast<int>(std::lround(face_width * px_per_m)),
                      static_cast<int>(std::lround(face_height * px_per_m)));
  if (size.width < 16 || size.height < 16)
    throw std::invalid_argument(where + ": the face is smaller than 16 px in the photo");
  // Face edges at pixel -0.5 and size - 0.5 (build_model puts pixel j's centre at (j + 0.5)
  // of the face's pixel size from its edge).
  const float w = static_cast<float>(size.width) - 0.5f, h = static_cast<float>(size.height) - 0.5f;
  const std::array<cv::Point2f, 4> face{cv::Point2f(-0.5f, -0.5f), cv::Point2f(w, -0.5f),
                                        cv::Point2f(w, h), cv::Point2f(-0.5f, h)};
  const cv::Mat H = cv::getPerspectiveTransform(corners.data(), face.data());
  ReferenceView v;
  cv::warpPerspective(photo, v.image, H, size, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return v;
}

}  // namespace sg::locate
