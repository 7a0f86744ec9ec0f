// Stage 6a of locate: dense alignment of the model's face image with a rectified image (ECC,
// Evangelidis & Psarakis 2008, through cv::findTransformECC), and the right image's homography
// predicted from the left one and the disparity plane.
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>

#include "locate/face_template.hpp"
#include "locate/locate_stages.hpp"

namespace sg::locate {
namespace {

struct Level {
  bool ok = false;
  cv::Matx33d H;  // face mm -> ROI pixels
  double correlation = 0;
};

// ECC at image scale k (1: the ROI itself, 0.5: half size): the template is the face image
// sampled at the image's pitch, its border margin left out.
Level ecc_at(const WorkpieceModel& model, const cv::Mat& roi, const cv::Matx33d& H_roi, double k,
             int iterations, double epsilon, const AlignOptions& o) {
  Level out;
  // A degenerate homography can claim any pitch: a template larger than twice the ROI it is
  // aligned in cannot be this face.
  FaceTemplate ft;
  if (!sample_face_template(model, H_roi, k, o.margin, 2 * k * std::max(roi.cols, roi.rows), ft))
    return out;
  const cv::Mat& templ = ft.image;
  const cv::Matx33d& S = ft.to_face;
  // ROI pixel -> scaled pixel (pixel centres: x_k = k (x + 0.5) - 0.5).
  const cv::Matx33d K(k, 0, 0.5 * k - 0.5, 0, k, 0.5 * k - 0.5, 0, 0, 1);
  cv::Mat image = roi;
  if (k != 1.0) cv::resize(roi, image, {}, k, k, cv::INTER_AREA);
  if (image.cols < templ.cols / 2 || image.rows < templ.rows / 2) return out;
  cv::Mat W(cv::Matx33f(K * H_roi * S));
  try {
    out.correlation = cv::findTransformECC(
        templ, image, W, cv::MOTION_HOMOGRAPHY,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, iterations, epsilon),
        cv::noArray(), o.blur);
  } catch (const cv::Exception&) {
    return out;  // did not converge
  }
  cv::Matx33d Wd;
  W.convertTo(cv::Mat(3, 3, CV_64F, Wd.val), CV_64F);
  out.H = K.inv() * Wd * S.inv();
  out.H *= 1.0 / out.H(2, 2);
  out.ok = std::isfinite(out.correlation);
  return out;
}

}  // namespace

FaceAlignment align_face(const WorkpieceModel& model, const cv::Mat& grey,
                         const cv::Matx33d& H_init, const AlignOptions& o) {
  FaceAlignment out;
  out.H = H_init;
  if (model.face_image.empty() || grey.empty() || grey.type() != CV_8UC1) return out;
  // The image around the face only (ECC filters and differentiates all of its input).
  const std::vector<cv::Point2f> corners = face_outline(model, H_init);
  const cv::Rect roi =
      (cv::boundingRect(corners) + cv::Size(2 * o.roi_margin_px, 2 * o.roi_margin_px) -
       cv::Point(o.roi_margin_px, o.roi_margin_px)) &
      cv::Rect(0, 0, grey.cols, grey.rows);
  if (roi.width < 16 || roi.height < 16) return out;
  const cv::Matx33d T(1, 0, -roi.x, 0, 1, -roi.y, 0, 0, 1);
  cv::Matx33d H = T * H_init;
  // Coarse to fine: a reduced resolution first (a wider basin, fewer pixels), where a candidate
  // that is not the workpiece is given up early. The reduction is the power of two that leaves
  // the face 48-192 px across (half resolution up to 384 px): a candidate homography claiming a
  // face of hundreds of pixels costs then about what a true face costs. Not coarser: a low-
  // contrast face (wood at noise 16, AlignmentCovariance test) loses its texture at a quarter.
  const double size_px = std::sqrt(cv::contourArea(corners));
  if (size_px >= 4 * 24) {
    double k = 0.5;
    while (size_px * k >= 8 * 24 && k > 1.0 / 16) k *= 0.5;
    const Level coarse = ecc_at(model, grey(roi), H, k, o.coarse_iterations, 1e-4, o);
    out.correlation = coarse.correlation;
    if (!coarse.ok || coarse.correlation < o.min_correlation - o.coarse_slack) return out;
    H = coarse.H;
  }
  const Level fine = ecc_at(model, grey(roi), H, 1.0, o.max_iterations, o.epsilon, o);
  out.correlation = fine.correlation;
  if (!fine.ok) return out;
  out.H = T.inv() * fine.H;
  out.H *= 1.0 / out.H(2, 2);
  // Far from the start: ECC locked onto something else.
  double moved = 0;
  const std::vector<cv::Point2f> done = face_outline(model, out.H);
  for (size_t i = 0; i < done.size(); ++i)
    moved = std::max(moved, double(cv::norm(done[i] - corners[i])));
  out.moved = moved / size_px;
  out.ok = out.correlation >= o.min_correlation && out.moved <= o.max_shift;
  if (out.ok) out.has_covariance = alignment_covariance(model, grey, out.H, o, out.covariance);
  return out;
}

cv::Matx33d right_homography(const cv::Matx33d& H_left,
                             const std::vector<StereoObservation>& stereo) {
  // A plane's disparity is affine in the left pixel, d = a x + b y + c, and x_right = x - d.
  cv::Vec3d abc(0, 0, 0);
  if (!fit_disparity_plane(stereo, abc)) {
    for (const auto& s : stereo) abc[2] += (s.left.x - s.xr) / static_cast<double>(stereo.size());
  }
  return cv::Matx33d(1 - abc[0], -abc[1], -abc[2], 0, 1, 0, 0, 0, 1) * H_left;
}

}  // namespace sg::locate
