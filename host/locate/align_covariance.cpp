// The uncertainty of one dense alignment (align_face) from its own residual: the Gauss-Newton
// covariance of the homography's 8 parameters at the final warp, the model image = gain x
// template + bias + noise, as the correlation that ECC maximises fits it.
#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

#include "locate/face_template.hpp"
#include "locate/locate_stages.hpp"

namespace sg::locate {
namespace {

// The first eight entries of a homography normalised to (2, 2) = 1.
Eigen::Matrix<double, 8, 1> entries(const cv::Matx33d& H) {
  Eigen::Matrix<double, 8, 1> h;
  for (int j = 0; j < 8; ++j) h[j] = H.val[j] / H(2, 2);
  return h;
}

}  // namespace

bool alignment_covariance(const WorkpieceModel& model, const cv::Mat& grey, const cv::Matx33d& H,
                          const AlignOptions& o, cv::Matx<double, 8, 8>& covariance) {
  if (model.face_image.empty() || grey.empty() || grey.type() != CV_8UC1) return false;
  // The template as the alignment sampled it.
  FaceTemplate ft;
  if (!sample_face_template(model, H, 1.0, o.margin, 4.0 * std::max(grey.cols, grey.rows), ft))
    return false;
  cv::Mat templ;
  ft.image.convertTo(templ, CV_32F);
  const cv::Matx33d& S = ft.to_face;

  // The image around the face, pre-filtered as ECC filters it.
  const std::vector<cv::Point2f> outline = face_outline(model, H);
  const cv::Rect roi = (cv::boundingRect(outline) + cv::Size(8, 8) - cv::Point(4, 4)) &
                       cv::Rect(0, 0, grey.cols, grey.rows);
  if (roi.width < 8 || roi.height < 8) return false;
  cv::Mat image, tx, ty;
  grey(roi).convertTo(image, CV_32F);
  if (o.blur > 1) {
    cv::GaussianBlur(image, image, {o.blur, o.blur}, 0, 0);
    cv::GaussianBlur(templ, templ, {o.blur, o.blur}, 0, 0);
  }
  // The template's gradients, not the image's: the image's noise in the Jacobian would inflate
  // J^T J as much as the residual and leave the covariance blind to the noise.
  cv::Sobel(templ, tx, CV_32F, 1, 0, 3, 1.0 / 8);
  cv::Sobel(templ, ty, CV_32F, 0, 1, 3, 1.0 / 8);
  // Template pixel -> ROI pixel, normalised: its 8 entries are the parameters.
  cv::Matx33d W = cv::Matx33d(1, 0, -roi.x, 0, 1, -roi.y, 0, 0, 1) * H * S;
  W *= 1.0 / W(2, 2);
  cv::Mat iw, valid;
  const cv::Mat Wm(W);
  cv::warpPerspective(image, iw, Wm, templ.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
  cv::warpPerspective(cv::Mat(image.size(), CV_8UC1, cv::Scalar(255)), valid, Wm, templ.size(),
                      cv::INTER_NEAREST | cv::WARP_INVERSE_MAP);

  // Gain and bias first (the correlation is blind to both), then the Jacobian of the residual
  // image - (gain x template + bias) with respect to the warp's 8 entries, gain and bias.
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d y = Eigen::Vector2d::Zero();
  for (int v = 0; v < templ.rows; ++v)
    for (int u = 0; u < templ.cols; ++u) {
      if (!valid.at<uchar>(v, u)) continue;
      const Eigen::Vector2d a(templ.at<float>(v, u), 1.0);
      A += a * a.transpose();
      y += a * iw.at<float>(v, u);
    }
  if (A(1, 1) < 100 || A.determinant() <= 0) return false;
  const Eigen::Vector2d gain_bias = A.ldlt().solve(y);
  if (!(gain_bias[0] > 0)) return false;
  // The residual is correlated over neighbouring pixels (the pre-filter, the template's
  // resampling) and, where the template differs from the scene (shading, blur, a photographed
  // face), over much of the face: the middle of the sandwich sums each block's score before its
  // outer product (a cluster-robust covariance), blocks of 1/12 of the face here, merged below.
  const int bw = std::max(3, templ.cols / 12), bh = std::max(3, templ.rows / 12);
  const int nbx = (templ.cols + bw - 1) / bw, nby = (templ.rows + bh - 1) / bh;
  using Vec10 = Eigen::Matrix<double, 10, 1>;
  std::vector<Vec10> score(static_cast<size_t>(nbx * nby), Vec10::Zero());
  // The rows of J, for one matrix product (J^T J over every pixel is the cost here).
  Eigen::Matrix<double, Eigen::Dynamic, 10, Eigen::RowMajor> Jm(templ.rows * templ.cols, 10);
  Eigen::Index used = 0;
  for (int v = 0; v < templ.rows; ++v)
    for (int u = 0; u < templ.cols; ++u) {
      if (!valid.at<uchar>(v, u)) continue;
      const double den = W(2, 0) * u + W(2, 1) * v + 1.0;
      const double px = (W(0, 0) * u + W(0, 1) * v + W(0, 2)) / den;
      const double py = (W(1, 0) * u + W(1, 1) * v + W(1, 2)) / den;
      // The image's gradient where the template pixel lands: gain x the template's gradient
      // through the inverse transpose of the warp's local Jacobian (and over den, the
      // parameters' own scale).
      const double a00 = (W(0, 0) - px * W(2, 0)) / den, a01 = (W(0, 1) - px * W(2, 1)) / den;
      const double a10 = (W(1, 0) - py * W(2, 0)) / den, a11 = (W(1, 1) - py * W(2, 1)) / den;
      const double det = a00 * a11 - a01 * a10;
      const double gu = gain_bias[0] * tx.at<float>(v, u), gv = gain_bias[0] * ty.at<float>(v, u);
      const double ix = (a11 * gu - a10 * gv) / det / den, iy = (-a01 * gu + a00 * gv) / det / den;
      const double t = templ.at<float>(v, u);
      Vec10 j;
      j << ix * u, ix * v, ix, iy * u, iy * v, iy, -(ix * px + iy * py) * u,
          -(ix * px + iy * py) * v, -t, -1.0;
      const double r = iw.at<float>(v, u) - gain_bias[0] * t - gain_bias[1];
      Jm.row(used++) = j.transpose();
      score[static_cast<size_t>((v / bh) * nbx + u / bw)] += j * r;
    }
  const Eigen::Matrix<double, 10, 10> N = Jm.topRows(used).transpose() * Jm.topRows(used);
  if (used < 200) return false;
  const Eigen::Matrix<double, 10, 10> Ninv = N.inverse();
  // Blocks of 1/12, 1/6 and 1/4 of the face: the residual's correlation length is not known, and
  // too small a block sees only part of it. The largest covariance (relative to the white-noise
  // one, tr(C N)) of the three, each with the usual small-sample factor.
  Eigen::Matrix<double, 8, 8> Cw = Eigen::Matrix<double, 8, 8>::Zero();
  double largest = -1;
  for (const int f : {1, 2, 3}) {
    const int mbx = (nbx + f - 1) / f, mby = (nby + f - 1) / f;
    std::vector<Vec10> merged(static_cast<size_t>(mbx * mby), Vec10::Zero());
    for (int by = 0; by < nby; ++by)
      for (int bx = 0; bx < nbx; ++bx)
        merged[static_cast<size_t>((by / f) * mbx + bx / f)] +=
            score[static_cast<size_t>(by * nbx + bx)];
    Eigen::Matrix<double, 10, 10> M = Eigen::Matrix<double, 10, 10>::Zero();
    int blocks = 0;
    for (const Vec10& g : merged) {
      M += g * g.transpose();
      blocks += g.squaredNorm() > 0 ? 1 : 0;
    }
    if (blocks < 12) continue;
    const double k = 10, n = static_cast<double>(used);
    const double factor = blocks / (blocks - 1.0) * (n - 1.0) / (n - k);
    const Eigen::Matrix<double, 10, 10> C = factor * Ninv * M * Ninv;
    const double size = (C * N).trace();
    if (size > largest) {
      largest = size;
      Cw = C.topLeftCorner<8, 8>();
    }
  }
  if (largest <= 0) return false;

  // To the entries of H (face mm -> image pixels) = T^-1 W S^-1, normalised: linear in W.
  const cv::Matx33d Ti(1, 0, roi.x, 0, 1, roi.y, 0, 0, 1), Si = S.inv();
  const cv::Matx33d H0 = Ti * W * Si;
  const Eigen::Matrix<double, 8, 1> h0 = entries(H0);
  Eigen::Matrix<double, 8, 8> D;
  for (int j = 0; j < 8; ++j) {
    cv::Matx33d E = cv::Matx33d::zeros();
    E.val[j] = 1;
    const cv::Matx33d dH = Ti * E * Si;
    for (int i = 0; i < 8; ++i) D(i, j) = (dH.val[i] - h0[i] * dH(2, 2)) / H0(2, 2);
  }
  const Eigen::Matrix<double, 8, 8> Ch = D * Cw * D.transpose();
  if (!Ch.allFinite()) return false;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) covariance(i, j) = Ch(i, j);
  return true;
}

}  // namespace sg::locate
