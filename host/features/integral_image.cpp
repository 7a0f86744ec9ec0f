#include "features/integral_image.hpp"

#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <string>

namespace sg::features {

void integral_image(const cv::Mat& gray, cv::Mat& sum) {
  if (gray.empty() || gray.type() != CV_8UC1)
    throw std::invalid_argument("integral_image: expected a non-empty 8-bit single-channel image");
  if (static_cast<long>(gray.rows) * gray.cols > kMaxIntegralPixels)
    throw std::invalid_argument("integral_image: image of " + std::to_string(gray.cols) + "x" +
                                std::to_string(gray.rows) + " exceeds " +
                                std::to_string(kMaxIntegralPixels) + " pixels");
  sum.create(gray.rows + 1, gray.cols + 1, CV_32S);
  cv::integral(gray, sum, CV_32S);
}

}  // namespace sg::features
