// Stage 3e of locate: candidates from a view straight down onto the support plane, for an image
// where neither the keypoints nor the outlines gave an instance. A part lying on a table shows
// its top face parallel to the table; resampled onto that plane, the face is the model's face
// image turned about the plane's normal and nothing else (no tilt, no perspective, one scale),
// so a correlation over positions and turns finds a face of 20-50 px whose keypoints are too few
// to match. The plane is the dominant one of a coarse disparity map (StereoBM at half
// resolution, RANSAC in disparity space, where a plane is d = a x + b y + c).
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "locate/face_template.hpp"
#include "locate/locate_stages.hpp"

namespace sg::locate {
namespace {

// The disparity plane (a, b, c) through three points, false when they are collinear.
bool plane_through(const cv::Point3f& p, const cv::Point3f& q, const cv::Point3f& r,
                   cv::Vec3d& abc) {
  const cv::Matx33d A(p.x, p.y, 1, q.x, q.y, 1, r.x, r.y, 1);
  if (std::abs(cv::determinant(A)) < 1e-6) return false;
  abc = A.solve(cv::Vec3d(p.z, q.z, r.z), cv::DECOMP_LU);
  return true;
}

// A correlation peak in a plane view: the template's centre (view pixels), which of its quarter
// turns, its score.
struct ViewPeak {
  double score;
  cv::Point2d centre;
  int quarter;
};

// The face's peaks in one view (templ: the face image and its three quarter turns, templ_c the
// same at half resolution; valid: the view's pixels that come from the searched area). Coarse to
// fine: the correlation at half the view's resolution everywhere, then at full resolution within
// +-3 px of its best local maxima only (a quarter of the work, the same detections on tuning).
std::vector<ViewPeak> correlate_in_view(const cv::Mat& view, const cv::Mat& valid,
                                        const cv::Mat (&templ)[4], const cv::Mat (&templ_c)[4],
                                        const PlaneViewOptions& o) {
  std::vector<ViewPeak> out;
  cv::Mat view_c, valid_c;
  cv::pyrDown(view, view_c);
  cv::resize(valid, valid_c, view_c.size(), 0, 0, cv::INTER_NEAREST);
  for (int q = 0; q < 4; ++q) {
    const cv::Mat& t = templ[q];
    const cv::Mat& tc = templ_c[q];
    if (t.cols + 4 >= view.cols || t.rows + 4 >= view.rows || tc.cols >= view_c.cols ||
        tc.rows >= view_c.rows)
      continue;
    cv::Mat score, inside, dil;
    cv::matchTemplate(view_c, tc, score, cv::TM_CCOEFF_NORMED);
    // Only where the whole template lies on image pixels of the area.
    cv::erode(valid_c, inside, cv::getStructuringElement(cv::MORPH_RECT, tc.size(), {0, 0}));
    score.setTo(-1, inside(cv::Rect(0, 0, score.cols, score.rows)) == 0);
    cv::dilate(score, dil, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    std::vector<std::pair<float, cv::Point>> coarse;
    for (int y = 0; y < score.rows; ++y)
      for (int x = 0; x < score.cols; ++x) {
        const float sc = score.at<float>(y, x);
        if (sc >= o.coarse_min_score && sc >= dil.at<float>(y, x)) coarse.push_back({sc, {x, y}});
      }
    std::sort(coarse.begin(), coarse.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    if (static_cast<int>(coarse.size()) > o.max_coarse_peaks) coarse.resize(o.max_coarse_peaks);
    for (const auto& c : coarse) {
      // Its template centre at full resolution, searched within +-3 px.
      const double cx = 2.0 * (c.second.x + 0.5 * (tc.cols - 1)) + 0.5,
                   cy = 2.0 * (c.second.y + 0.5 * (tc.rows - 1)) + 0.5;
      const cv::Rect win = cv::Rect(cvRound(cx - 0.5 * (t.cols - 1)) - 3,
                                    cvRound(cy - 0.5 * (t.rows - 1)) - 3, t.cols + 6, t.rows + 6) &
                           cv::Rect(0, 0, view.cols, view.rows);
      if (win.width < t.cols || win.height < t.rows) continue;
      cv::Mat fine;
      cv::matchTemplate(view(win), t, fine, cv::TM_CCOEFF_NORMED);
      double best = -1;
      cv::Point b;
      cv::minMaxLoc(fine, nullptr, &best, nullptr, &b);
      if (!(best >= o.min_score)) continue;
      if (cv::countNonZero(valid(cv::Rect(win.x + b.x, win.y + b.y, t.cols, t.rows))) !=
          t.cols * t.rows)
        continue;
      // The template's centre is the face's (its margin is the same on every side).
      out.push_back(
          {best, {win.x + b.x + 0.5 * (t.cols - 1), win.y + b.y + 0.5 * (t.rows - 1)}, q});
    }
  }
  return out;
}

}  // namespace

std::optional<SupportPlane> support_plane(const cv::Mat& left_rect, const cv::Mat& right_rect,
                                          const cv::Rect& area, double min_disparity,
                                          double max_disparity, const stereo::RectifiedRig& cam,
                                          const PlaneViewOptions& o) {
  if (left_rect.empty() || right_rect.size() != left_rect.size() || area.area() == 0)
    return std::nullopt;
  // Half resolution: the plane needs many disparities, not fine ones.
  const cv::Range rows(std::max(0, area.y), std::min(left_rect.rows, area.br().y));
  if (rows.size() < 32) return std::nullopt;
  cv::Mat l, r;
  cv::resize(left_rect.rowRange(rows), l, {}, 0.5, 0.5, cv::INTER_AREA);
  cv::resize(right_rect.rowRange(rows), r, {}, 0.5, 0.5, cv::INTER_AREA);
  const int d0 = std::max(0, static_cast<int>(std::floor(0.5 * min_disparity)));
  const int span = static_cast<int>(std::ceil(0.5 * max_disparity)) - d0 + 1;
  const int num = std::max(16, (span + 15) / 16 * 16);
  if (num + d0 + o.bm_block >= l.cols) return std::nullopt;
  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(num, o.bm_block);
  bm->setMinDisparity(d0);
  bm->setTextureThreshold(10);
  bm->setUniquenessRatio(15);
  bm->setSpeckleWindowSize(50);
  bm->setSpeckleRange(2);
  cv::Mat disp;
  bm->compute(l, r, disp);
  // Full-resolution rectified pixels and disparities of every second valid half-resolution pixel
  // inside the area.
  std::vector<cv::Point3f> pts;
  for (int y = 0; y < disp.rows; y += 2)
    for (int x = 0; x < disp.cols; x += 2) {
      const short v = disp.at<short>(y, x);
      if (v <= (d0 - 1) * 16) continue;
      const float xf = 2.f * x + 0.5f, yf = 2.f * y + 0.5f + static_cast<float>(rows.start);
      if (xf < area.x || xf >= area.br().x) continue;
      pts.emplace_back(xf, yf, v / 8.f);  // (v / 16) at half resolution, doubled
    }
  if (static_cast<int>(pts.size()) < o.min_plane_points) return std::nullopt;
  // RANSAC, seeded: the same pair gives the same plane.
  cv::RNG rng(0x5eedu);
  const int n = static_cast<int>(pts.size());
  cv::Vec3d best;
  int best_in = 0;
  for (int it = 0; it < o.ransac_iterations; ++it) {
    cv::Vec3d abc;
    if (!plane_through(pts[rng.uniform(0, n)], pts[rng.uniform(0, n)], pts[rng.uniform(0, n)], abc))
      continue;
    int in = 0;
    for (int i = 0; i < n; i += 4)
      in += std::abs(abc[0] * pts[i].x + abc[1] * pts[i].y + abc[2] - pts[i].z) <
            o.plane_tolerance_px;
    if (in > best_in) best_in = in, best = abc;
  }
  if (best_in == 0) return std::nullopt;
  // Least squares on every inlier, twice.
  int inliers = 0;
  for (int round = 0; round < 2; ++round) {
    cv::Matx33d AtA = cv::Matx33d::zeros();
    cv::Vec3d Atb(0, 0, 0);
    inliers = 0;
    for (const cv::Point3f& p : pts)
      if (std::abs(best[0] * p.x + best[1] * p.y + best[2] - p.z) < o.plane_tolerance_px) {
        const cv::Vec3d a(p.x, p.y, 1);
        AtA += a * a.t();
        Atb += p.z * a;
        ++inliers;
      }
    if (inliers < 3 || std::abs(cv::determinant(AtA)) < 1e-9) return std::nullopt;
    best = AtA.solve(Atb, cv::DECOMP_CHOLESKY);
  }
  SupportPlane s;
  s.share = static_cast<double>(inliers) / n;
  if (s.share < o.min_plane_share) return std::nullopt;
  // d = a x + b y + c with x = f X / Z + cx, d = f B / Z: a f X + b f Y + (a cx + b cy + c) Z = f
  // B.
  const double f = cam.focal();
  auto normal_distance = [&](const cv::Vec3d& abc) {
    const cv::Vec3d N(abc[0] * f, abc[1] * f, abc[0] * cam.cx() + abc[1] * cam.cy() + abc[2]);
    const double len = cv::norm(N);
    const cv::Vec3d nn = N / len;
    return cv::Vec4d(nn[0], nn[1], nn[2], f * cam.baseline() / len);
  };
  const cv::Vec4d nd = normal_distance(best);
  if (!(std::isfinite(nd[3]) && nd[3] > 0)) return std::nullopt;
  s.normal = cv::Vec3d(nd[0], nd[1], nd[2]);
  s.distance = nd[3];
  // The fit's covariance: residual variance x (A^T A)^-1 over the inliers, grown by the sampled
  // disparities per matching window (every second half-resolution pixel is sampled, so a
  // bm_block window holds about (bm_block / 2)^2 of them), then through (normal, distance)'s
  // Jacobian in (a, b, c) by central differences.
  cv::Matx33d AtA = cv::Matx33d::zeros();
  double sq = 0;
  for (const cv::Point3f& p : pts) {
    const double res = best[0] * p.x + best[1] * p.y + best[2] - p.z;
    if (std::abs(res) >= o.plane_tolerance_px) continue;
    const cv::Vec3d a(p.x, p.y, 1);
    AtA += a * a.t();
    sq += res * res;
  }
  const double shared =
      std::max(1.0, 0.25 * o.bm_block * o.bm_block) * o.sigma_scale * o.sigma_scale;
  const cv::Matx33d C_abc = AtA.inv(cv::DECOMP_CHOLESKY) * (sq / std::max(1, inliers - 3) * shared);
  cv::Matx<double, 4, 3> J;
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-6 * std::max(1.0, std::abs(best[k]));
    cv::Vec3d up = best, down = best;
    up[k] += h;
    down[k] -= h;
    const cv::Vec4d dv = (normal_distance(up) - normal_distance(down)) * (0.5 / h);
    for (int i = 0; i < 4; ++i) J(i, k) = dv[i];
  }
  s.covariance = J * C_abc * J.t();
  return s;
}

std::vector<Detection> plane_view_candidates(const WorkpieceModel& model, const cv::Mat& grey,
                                             const cv::Rect& area, const stereo::RectifiedRig& cam,
                                             const SupportPlane& plane, double z_min, double z_max,
                                             const PlaneViewOptions& o) {
  std::vector<Detection> out;
  if (model.face_image.empty() || grey.empty() || area.area() == 0) return out;
  // The face plane: the support plane raised by the part's thickness, towards the camera.
  const cv::Vec3d up = -plane.normal;  // towards the camera: the face's outward normal
  const double rho = plane.distance - model.thickness;
  if (!(rho > 0)) return out;
  // Axes on it: e1 the camera's x axis projected onto the plane, e2 = e1 x up (down the image).
  cv::Vec3d e1 = cv::Vec3d(1, 0, 0) - plane.normal[0] * plane.normal;
  if (cv::norm(e1) < 0.2) e1 = cv::Vec3d(0, 1, 0) - plane.normal[1] * plane.normal;
  e1 /= cv::norm(e1);
  const cv::Vec3d e2 = e1.cross(up);
  const cv::Vec3d foot = rho * plane.normal;
  // The part of the face plane seen within the area and the depth range: where rays of a grid
  // over the area meet it.
  std::vector<cv::Vec3d> seen;
  for (int j = 0; j <= 12; ++j)
    for (int i = 0; i <= 16; ++i) {
      const cv::Vec3d ray =
          cam.ray({area.x + area.width * i / 16.0, area.y + area.height * j / 12.0});
      const double den = plane.normal.dot(ray);
      if (!(den > 1e-6)) continue;
      const cv::Vec3d X = (rho / den) * ray;
      if (X[2] >= 0.8 * z_min && X[2] <= 1.1 * z_max) seen.push_back(X - foot);
    }
  if (seen.size() < 4) return out;
  const double short_side = std::min(model.face_width, model.face_height);
  const double long_side = std::max(model.face_width, model.face_height);
  double pitch = short_side / o.face_px;  // m per view pixel
  {
    double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
    for (const cv::Vec3d& d : seen) {
      u0 = std::min(u0, d.dot(e1)), u1 = std::max(u1, d.dot(e1));
      v0 = std::min(v0, d.dot(e2)), v1 = std::max(v1, d.dot(e2));
    }
    const double side = std::hypot(u1 - u0, v1 - v0) + long_side;
    if (side / pitch > o.max_view_px) pitch = side / o.max_view_px;
  }
  // The template: the face image at the view's pitch, its border (10 %) left out, and its three
  // quarter turns (exact: no resampling), so that one view serves four turns of the face.
  FaceTemplate ft;
  {
    const double k = 1e-3 / pitch;  // view pixels per face mm
    if (!sample_face_template(model, {k, 0, 0, 0, -k, 0, 0, 0, 1}, 1.0, 0.1, 1e9, ft)) return out;
  }
  cv::Mat templ[4];
  cv::GaussianBlur(ft.image, templ[0], {0, 0}, o.blur_sigma);
  cv::rotate(templ[0], templ[1], cv::ROTATE_90_CLOCKWISE);  // x along the view's rows: +90 deg
  cv::rotate(templ[0], templ[2], cv::ROTATE_180);
  cv::rotate(templ[0], templ[3], cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Mat templ_c[4];
  for (int q = 0; q < 4; ++q) cv::pyrDown(templ[q], templ_c[q]);
  const cv::Matx33d K(cam.focal(), 0, cam.cx(), 0, cam.focal(), cam.cy(), 0, 0, 1);
  cv::Mat valid_area = cv::Mat::zeros(grey.size(), CV_8UC1);
  valid_area(area & cv::Rect(0, 0, grey.cols, grey.rows)).setTo(255);
  struct Peak {
    double score;
    cv::Vec3d centre;  // the face centre on the face plane
    double turn;       // of the face's x axis from e1 towards e2 (rad)
  };
  std::vector<Peak> peaks;
  const int views = std::max(1, o.turns / 4);
  const double pad = 0.5 * long_side;  // a face centred near the seen part's edge
  for (int k = 0; k < views; ++k) {
    const double turn = 0.5 * CV_PI * k / views;
    const cv::Vec3d a1 = std::cos(turn) * e1 + std::sin(turn) * e2;
    const cv::Vec3d a2 = -std::sin(turn) * e1 + std::cos(turn) * e2;
    double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
    for (const cv::Vec3d& d : seen) {
      u0 = std::min(u0, d.dot(a1)), u1 = std::max(u1, d.dot(a1));
      v0 = std::min(v0, d.dot(a2)), v1 = std::max(v1, d.dot(a2));
    }
    u0 -= pad, v0 -= pad;
    const int Wu = static_cast<int>(std::ceil((u1 + pad - u0) / pitch));
    const int Wv = static_cast<int>(std::ceil((v1 + pad - v0) / pitch));
    // View pixel (i, j) -> the point foot + (u0 + i pitch) a1 + (v0 + j pitch) a2 -> image pixel.
    const cv::Vec3d o3 = foot + u0 * a1 + v0 * a2;
    const cv::Matx33d G =
        K * cv::Matx33d(pitch * a1[0], pitch * a2[0], o3[0], pitch * a1[1], pitch * a2[1], o3[1],
                        pitch * a1[2], pitch * a2[2], o3[2]);
    cv::Mat view, valid;
    cv::warpPerspective(grey, view, cv::Mat(G), {Wu, Wv}, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                        cv::BORDER_CONSTANT, 0);
    cv::warpPerspective(valid_area, valid, cv::Mat(G), {Wu, Wv},
                        cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, 0);
    cv::GaussianBlur(view, view, {0, 0}, o.blur_sigma);
    for (const ViewPeak& vp : correlate_in_view(view, valid, templ, templ_c, o))
      peaks.push_back({vp.score, o3 + pitch * (vp.centre.x * a1 + vp.centre.y * a2),
                       turn + 0.5 * CV_PI * vp.quarter});
  }
  std::sort(peaks.begin(), peaks.end(),
            [](const Peak& a, const Peak& b) { return a.score > b.score; });
  const double apart = 0.5 * short_side;
  std::vector<Peak> kept;
  for (const Peak& p : peaks) {
    if (static_cast<int>(kept.size()) >= o.max_candidates) break;
    bool near = false;
    for (const Peak& q : kept) near = near || cv::norm(p.centre - q.centre) < apart;
    if (near) continue;
    if (p.centre[2] < z_min || p.centre[2] > z_max) continue;
    kept.push_back(p);
  }
  for (const Peak& p : kept) {
    // The object frame: x along the turned a1, y = -a2 (the face image's rows run along -y), z up.
    const cv::Vec3d x = std::cos(p.turn) * e1 + std::sin(p.turn) * e2;
    const cv::Vec3d y = -(-std::sin(p.turn) * e1 + std::cos(p.turn) * e2);
    const cv::Matx33d R(x[0], y[0], up[0], x[1], y[1], up[1], x[2], y[2], up[2]);
    const cv::Affine3d T(R, p.centre - 0.5 * model.thickness * up);
    Detection d;
    d.H = left_homography_from_pose(model, T, cam);
    d.outline = face_outline(model, d.H);
    d.region = cv::boundingRect(d.outline) & cv::Rect(0, 0, grey.cols, grey.rows);
    if (d.region.empty()) continue;
    d.guide_from_left_face = o.guide_from_left_face;
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace sg::locate
