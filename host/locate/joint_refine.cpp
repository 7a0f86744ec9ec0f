// Stage 8b of locate: the pose refined on both rectified images at once. Each image is modelled as
// gain x the model's face image + bias (+ a linear light gradient across the face) under the one
// rigid pose, so the left-right agreement is built in instead of checked after two free
// 8-parameter alignments. Also free: the model's scale (a face taught from a photo is known to
// about a per cent; fixed, the depth follows its error) and the right image's vertical offset
// (what the calibration leaves of the vertical disparity). Levenberg-Marquardt with Huber weights,
// the rotation optionally held; the covariance cluster-robust over blocks of the face that pool
// the left and the right image (their template mismatch is the same).
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

#include "locate/face_template.hpp"
#include "locate/locate_stages.hpp"

namespace sg::locate {
namespace {

// 6 pose, the right image's vertical offset, the face image's scale, 2 x (gain, bias, light
// gradient x, y).
constexpr int kMaxParams = 8 + 2 * 4;
constexpr int kPhoto = 8;
constexpr int kBlocks = 12;  // the face is split into kBlocks x kBlocks for the covariance
// A view's row: 6 pose, vertical offset, scale, then its photometric terms.
constexpr int kLocal = 8 + 4;

// A view's compact row index -> the parameter's index.
inline int global(int x, int view, int per_view) {
  return x < 8 ? x : kPhoto + view * per_view + (x - 8);
}

// One rectified image around where the face is expected, pre-filtered as ECC filters it.
struct View {
  cv::Mat image, gx, gy;  // CV_32F
  cv::Point2d origin;     // of the ROI in the rectified image
  bool right = false;     // x = left x - disparity
};

bool make_view(const cv::Mat& grey, const std::vector<cv::Point2f>& outline, int margin, int blur,
               bool right, View& v) {
  const cv::Rect roi =
      (cv::boundingRect(outline) + cv::Size(2 * margin, 2 * margin) - cv::Point(margin, margin)) &
      cv::Rect(0, 0, grey.cols, grey.rows);
  if (roi.width < 16 || roi.height < 16) return false;
  grey(roi).convertTo(v.image, CV_32F);
  if (blur > 1) cv::GaussianBlur(v.image, v.image, {blur, blur}, 0, 0);
  cv::Sobel(v.image, v.gx, CV_32F, 1, 0, 3, 1.0 / 8);
  cv::Sobel(v.image, v.gy, CV_32F, 0, 1, 3, 1.0 / 8);
  v.origin = cv::Point2d(roi.x, roi.y);
  v.right = right;
  return true;
}

// Bilinear samples of the image and its gradients at ROI pixel (x, y); false outside.
bool sample(const View& v, double x, double y, double& i, double& gx, double& gy) {
  if (!(x >= 0 && y >= 0 && x < v.image.cols - 1 && y < v.image.rows - 1)) return false;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double ax = x - x0, ay = y - y0;
  auto at = [&](const cv::Mat& m) {
    const float* r0 = m.ptr<float>(y0);
    const float* r1 = m.ptr<float>(y0 + 1);
    return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) +
           ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
  };
  i = at(v.image);
  gx = at(v.gx);
  gy = at(v.gy);
  return true;
}

struct Sample {
  cv::Vec3d X;    // face point, object frame (m)
  double t;       // template value, zero mean and unit variance over the samples
  double su, sv;  // position across the face, -0.5 .. 0.5
  int bx, by;     // block of the face (1/12 of each side)
};

struct State {
  cv::Matx33d R;
  cv::Vec3d t;
  double photo[2][4] = {{1, 0, 0, 0}, {1, 0, 0, 0}};  // gain, bias, x and y light gradient
  double right_dy = 0;  // px: the rectification's residual vertical disparity
  double scale = 0;     // the face image's scale error
};

void perturb(State& s, const Eigen::Matrix<double, kMaxParams, 1>& d, int per_view) {
  cv::Matx33d dR;
  cv::Rodrigues(cv::Vec3d(d[0], d[1], d[2]), dR);
  s.R = dR * s.R;
  s.t = dR * s.t + cv::Vec3d(d[3], d[4], d[5]);
  s.right_dy += d[6];
  s.scale += d[7];
  for (int v = 0; v < 2; ++v)
    for (int k = 0; k < per_view; ++k) s.photo[v][k] += d[kPhoto + v * per_view + k];
}

using Row = Eigen::Matrix<double, kMaxParams, 1>;

// One pass over the samples at state s: the Huber-weighted cost, and with `normal` the normal
// equations; with `scores` each sample's weighted score added to its block, per view; with
// `intensities` each (image value, template value) pair it sampled, per view. Returns
// the number of (sample, view) pairs inside their image.
struct Pass {
  double cost = 0;
  int used = 0;
  Eigen::Matrix<double, kMaxParams, kMaxParams> N;
  Row g;
  double sxy[2] = {0, 0}, sxx[2] = {0, 0}, syy[2] = {0, 0}, sx[2] = {0, 0}, sy[2] = {0, 0};
  int n[2] = {0, 0};
};

Pass run_pass(const std::vector<Sample>& samples, const View views[2],
              const stereo::RectifiedRig& cam, const State& s, int per_view, const double huber[2],
              bool normal, std::vector<Row>* scores,
              std::vector<cv::Vec2d>* intensities = nullptr) {
  Pass p;
  p.N.setZero();
  p.g.setZero();
  double local[2][kLocal * kLocal] = {}, gl[2][kLocal] = {};
  const double f = cam.focal(), b = cam.baseline();
  for (size_t k = 0; k < samples.size(); ++k) {
    const Sample& q = samples[k];
    const cv::Vec3d Xo(q.X[0] * (1 + s.scale), q.X[1] * (1 + s.scale), q.X[2]);
    const cv::Vec3d Xc = s.R * Xo + s.t;
    if (!(Xc[2] > 1e-3)) continue;
    const cv::Vec3d ex = s.R * cv::Vec3d(q.X[0], q.X[1], 0);
    for (int v = 0; v < 2; ++v) {
      const cv::Vec3d Xv = views[v].right ? Xc - cv::Vec3d(b, 0, 0) : Xc;
      const double iz = 1.0 / Xv[2];
      const double px = f * Xv[0] * iz + cam.cx() - views[v].origin.x;
      const double py =
          f * Xv[1] * iz + cam.cy() - views[v].origin.y + (views[v].right ? s.right_dy : 0.0);
      double I, gx, gy;
      if (!sample(views[v], px, py, I, gx, gy)) continue;
      const double* a = s.photo[v];
      double model = a[0] * q.t + a[1];
      if (per_view == 4) model += a[2] * q.su + a[3] * q.sv;
      const double r = I - model;
      if (intensities) intensities[v].push_back({I, q.t});
      // Huber weight at k = huber[v] (1.345 x the residual's robust sigma).
      const double w = std::abs(r) <= huber[v] ? 1.0 : huber[v] / std::abs(r);
      p.cost += std::abs(r) <= huber[v] ? 0.5 * r * r : huber[v] * (std::abs(r) - 0.5 * huber[v]);
      ++p.used;
      const double lin = I - (per_view == 4 ? a[2] * q.su + a[3] * q.sv : 0.0);
      p.sxy[v] += lin * q.t;
      p.sxx[v] += q.t * q.t;
      p.syy[v] += lin * lin;
      p.sx[v] += q.t;
      p.sy[v] += lin;
      ++p.n[v];
      if (!normal) continue;
      // d pixel / d Xv, then d Xv / d (rotation, translation) perturbation: (-[Xc]x | I).
      const double du[3] = {f * iz, 0, -f * Xv[0] * iz * iz};
      const double dv[3] = {0, f * iz, -f * Xv[1] * iz * iz};
      const double dI[3] = {gx * du[0] + gy * dv[0], gx * du[1] + gy * dv[1],
                            gx * du[2] + gy * dv[2]};
      // The row's non-zero entries only (pose, vertical offset, scale, this view's photometric
      // terms), accumulated into this view's compact upper triangle: a rank update of the full
      // row cost 5x the rest of the pass.
      double j[kLocal];
      // dI . (omega x Xc) = omega . (Xc x dI)
      j[0] = Xc[1] * dI[2] - Xc[2] * dI[1];
      j[1] = Xc[2] * dI[0] - Xc[0] * dI[2];
      j[2] = Xc[0] * dI[1] - Xc[1] * dI[0];
      j[3] = dI[0];
      j[4] = dI[1];
      j[5] = dI[2];
      j[6] = views[v].right ? gy : 0.0;
      j[7] = dI[0] * ex[0] + dI[1] * ex[1] + dI[2] * ex[2];
      j[8] = -q.t;
      j[9] = -1;
      j[10] = -q.su;
      j[11] = -q.sv;
      const int L = 8 + per_view;
      double* Nl = local[v];
      const double wr = w * r;
      for (int x = 0; x < L; ++x) {
        const double wj = w * j[x];
        double* row = Nl + x * kLocal;
        for (int y = x; y < L; ++y) row[y] += wj * j[y];
        gl[v][x] += wr * j[x];
      }
      if (scores) {
        Row& sc = (*scores)[static_cast<size_t>(q.by * kBlocks + q.bx)];
        for (int x = 0; x < L; ++x) sc[global(x, v, per_view)] += wr * j[x];
      }
    }
  }
  // The two views' compact triangles into the full normal equations.
  for (int v = 0; v < 2; ++v) {
    const int L = 8 + per_view;
    for (int x = 0; x < L; ++x) {
      const int gx_ = global(x, v, per_view);
      p.g[gx_] += gl[v][x];
      for (int y = x; y < L; ++y) {
        const int gy_ = global(y, v, per_view);
        p.N(gx_, gy_) += local[v][x * kLocal + y];
        if (gx_ != gy_) p.N(gy_, gx_) += local[v][x * kLocal + y];
      }
    }
  }
  return p;
}

double correlation(const Pass& p, int v) {
  const double n = p.n[v];
  if (n < 2) return 0;
  const double cxy = p.sxy[v] - p.sx[v] * p.sy[v] / n, cxx = p.sxx[v] - p.sx[v] * p.sx[v] / n,
               cyy = p.syy[v] - p.sy[v] * p.sy[v] / n;
  return cxx > 0 && cyy > 0 ? cxy / std::sqrt(cxx * cyy) : 0;
}

// The face's samples at one level: every stride-th pixel of the template that the left image
// shows it at k x its pitch (the template pre-filtered as ECC filters it), values zero mean and
// unit variance. False when too few.
bool face_samples(const WorkpieceModel& model, const cv::Matx33d& HL, double k, double max_side,
                  const AlignOptions& align, double max_samples, std::vector<Sample>& samples) {
  FaceTemplate ft;
  if (!sample_face_template(model, HL, k, align.margin, max_side, ft)) return false;
  cv::Mat templ;
  ft.image.convertTo(templ, CV_32F);
  if (align.blur > 1) cv::GaussianBlur(templ, templ, {align.blur, align.blur}, 0, 0);
  // Neighbouring pixels, correlated by the pre-filter, add little; the cost is per sample.
  const int stride = std::max(
      1, static_cast<int>(std::ceil(std::sqrt(templ.total() / std::max(1.0, max_samples)))));
  samples.clear();
  double mean = 0;
  for (int v = 0; v < templ.rows; v += stride)
    for (int u = 0; u < templ.cols; u += stride) {
      const cv::Vec3d m = ft.to_face * cv::Vec3d(u, v, 1);
      Sample q;
      q.X = cv::Vec3d(m[0] / 1000.0, m[1] / 1000.0, model.thickness / 2);
      q.t = templ.at<float>(v, u);
      q.su = (u + 0.5) / templ.cols - 0.5;
      q.sv = (v + 0.5) / templ.rows - 0.5;
      q.bx = std::min(kBlocks - 1, u * kBlocks / templ.cols);
      q.by = std::min(kBlocks - 1, v * kBlocks / templ.rows);
      mean += q.t;
      samples.push_back(q);
    }
  if (samples.size() < 100) return false;
  mean /= static_cast<double>(samples.size());
  double var = 0;
  for (const Sample& q : samples) var += (q.t - mean) * (q.t - mean);
  const double sd = std::sqrt(var / static_cast<double>(samples.size()));
  if (!(sd > 1e-6)) return false;
  for (Sample& q : samples) q.t = (q.t - mean) / sd;
  return true;
}

// Gain and bias per view (least squares at s), then the Huber thresholds: 1.345 x the residual's
// robust (MAD) sigma per view.
bool photometric_start(const std::vector<Sample>& samples, const View views[2],
                       const stereo::RectifiedRig& cam, State& s, int per_view, double huber[2]) {
  huber[0] = huber[1] = 1e30;
  // One pass: the gain and bias fitted from its sums, the residuals under them from the image
  // values it sampled (the pose, and so every sample's place, stays).
  std::vector<cv::Vec2d> seen[2];
  for (auto& v : seen) v.reserve(samples.size());
  const Pass p0 = run_pass(samples, views, cam, s, per_view, huber, false, nullptr, seen);
  for (int v = 0; v < 2; ++v) {
    if (p0.n[v] < 50) return false;
    const double n = p0.n[v];
    const double cxx = p0.sxx[v] - p0.sx[v] * p0.sx[v] / n;
    s.photo[v][0] = cxx > 0 ? (p0.sxy[v] - p0.sx[v] * p0.sy[v] / n) / cxx : 1.0;
    s.photo[v][1] = (p0.sy[v] - s.photo[v][0] * p0.sx[v]) / n;
    s.photo[v][2] = s.photo[v][3] = 0;
  }
  std::vector<double> res[2];
  for (int v = 0; v < 2; ++v) {
    res[v].reserve(seen[v].size());
    for (const cv::Vec2d& it : seen[v])
      res[v].push_back(std::abs(it[0] - (s.photo[v][0] * it[1] + s.photo[v][1])));
  }
  for (int v = 0; v < 2; ++v) {
    auto mid = res[v].begin() + static_cast<std::ptrdiff_t>(res[v].size() / 2);
    std::nth_element(res[v].begin(), mid, res[v].end());
    huber[v] = std::max(0.5, 1.345 * 1.4826 * *mid);
  }
  return true;
}

// The parameters solved for: all np, or all but the rotation (0..2).
std::vector<int> free_parameters(int np, bool rotation) {
  std::vector<int> idx;
  for (int i = rotation ? 0 : 3; i < np; ++i) idx.push_back(i);
  return idx;
}

Eigen::MatrixXd select(const Eigen::MatrixXd& N, const std::vector<int>& idx) {
  Eigen::MatrixXd A(idx.size(), idx.size());
  for (size_t i = 0; i < idx.size(); ++i)
    for (size_t j = 0; j < idx.size(); ++j) A(i, j) = N(idx[i], idx[j]);
  return A;
}

Eigen::VectorXd select(const Row& g, const std::vector<int>& idx) {
  Eigen::VectorXd a(idx.size());
  for (size_t i = 0; i < idx.size(); ++i) a[i] = g[idx[i]];
  return a;
}

// Levenberg-Marquardt at one level from s; the last accepted pass in p. Returns the iterations.
int solve_level(const std::vector<Sample>& samples, const View views[2],
                const stereo::RectifiedRig& cam, State& s, int per_view, const double huber[2],
                int iterations, double face_radius_m, const std::vector<int>& idx, Pass& p,
                std::vector<Row>& scores) {
  // Every pass with normal equations also keeps the blocks' scores: the last one is at the
  // solution, and the covariance needs no pass of its own.
  const auto full_pass = [&](const State& at) {
    std::fill(scores.begin(), scores.end(), Row::Zero());
    return run_pass(samples, views, cam, at, per_view, huber, true, &scores);
  };
  p = full_pass(s);
  double lambda = 1e-4;
  int it = 0;
  for (; it < iterations; ++it) {
    const Eigen::MatrixXd N = select(Eigen::MatrixXd(p.N), idx);
    Eigen::MatrixXd A = N;
    A.diagonal() += lambda * N.diagonal();
    const Eigen::VectorXd step = -A.ldlt().solve(select(p.g, idx));
    if (!step.allFinite()) break;
    Row d = Row::Zero();
    for (size_t i = 0; i < idx.size(); ++i) d[idx[i]] = step[static_cast<Eigen::Index>(i)];
    State next = s;
    perturb(next, d, per_view);
    // The trial's cost only; its normal equations when it is taken.
    const Pass q = run_pass(samples, views, cam, next, per_view, huber, false, nullptr);
    if (q.used < p.used * 0.9 || q.cost > p.cost) {
      lambda *= 10;
      if (lambda > 1e2) break;  // no step lowers the cost: converged
      continue;
    }
    const bool small_gain = q.cost > p.cost * (1 - 1e-7);
    s = next;
    p = full_pass(s);
    if (small_gain) break;
    lambda = std::max(1e-6, lambda * 0.3);
    // The step's largest move of a face point in the image (px): converged below 0.01 px.
    const double moved = cam.focal() / s.t[2] *
                         (cv::norm(cv::Vec3d(d[3], d[4], d[5])) +
                          cv::norm(cv::Vec3d(d[0], d[1], d[2])) * face_radius_m);
    if (moved < 1e-2) break;
  }
  return it;
}

}  // namespace

JointRefinement refine_pose_joint(const WorkpieceModel& model, const cv::Mat& left,
                                  const cv::Mat& right, const stereo::RectifiedRig& cam,
                                  const cv::Affine3d& initial, const AlignOptions& align,
                                  const JointOptions& o) {
  JointRefinement out;
  out.T_rect_obj = initial;
  if (model.face_image.empty() || left.type() != CV_8UC1 || right.type() != CV_8UC1) return out;
  const double size_px = std::sqrt(std::abs(
      cv::contourArea(face_outline(model, left_homography_from_pose(model, initial, cam)))));
  if (!(size_px >= 12)) return out;
  const int per_view = o.light_gradient ? 4 : 2;
  const int np = kPhoto + 2 * per_view;
  const std::vector<int> idx = free_parameters(np, o.free_rotation);
  const int nf = static_cast<int>(idx.size());
  const double face_radius = 0.5 * std::hypot(model.face_width, model.face_height);
  const double max_side = 2.0 * std::max(left.cols, left.rows);
  State s;
  s.R = initial.rotation();
  s.t = initial.translation();
  // Coarse to fine, as align_face: a level at half resolution first (a wider basin) when the face
  // is at least 48 px across.
  std::vector<double> levels;
  if (o.coarse_to_fine && size_px >= 48) levels.push_back(0.5);
  levels.push_back(1.0);
  std::vector<Sample> samples;
  std::vector<Row> scores(static_cast<size_t>(kBlocks * kBlocks), Row::Zero());
  View views[2];
  double huber[2];
  Pass p;
  for (const double k : levels) {
    cv::Mat l = left, r = right;
    if (k != 1.0) {
      cv::resize(left, l, {}, k, k, cv::INTER_AREA);
      cv::resize(right, r, {}, k, k, cv::INTER_AREA);
    }
    // Pixel centres: x_k = k (x + 0.5) - 0.5.
    const stereo::RectifiedRig ck(cam.focal() * k, k * (cam.cx() + 0.5) - 0.5,
                                  k * (cam.cy() + 0.5) - 0.5, cam.baseline());
    const cv::Affine3d T(s.R, s.t);
    const int margin = align.roi_margin_px;
    const cv::Matx33d Hl = left_homography_from_pose(model, T, ck);
    if (!make_view(l, face_outline(model, Hl), margin, align.blur, false, views[0]) ||
        !make_view(r, face_outline(model, right_homography_from_pose(model, T, ck)), margin,
                   align.blur, true, views[1]) ||
        !face_samples(model, Hl, 1.0, max_side, align, o.max_samples, samples) ||
        !photometric_start(samples, views, ck, s, per_view, huber))
      return out;
    out.iterations += solve_level(samples, views, ck, s, per_view, huber, o.iterations, face_radius,
                                  idx, p, scores);
  }
  out.correlation_left = correlation(p, 0);
  out.correlation_right = correlation(p, 1);
  out.T_rect_obj = cv::Affine3d(s.R, s.t);
  const Eigen::MatrixXd N = select(Eigen::MatrixXd(p.N), idx);
  const Eigen::MatrixXd Ninv = N.inverse();
  if (!Ninv.allFinite()) return out;
  // Cluster-robust covariance over blocks of 1/12, 1/6 and 1/4 of the face (the largest, as
  // alignment_covariance does): a block's left and right scores are summed first, as the
  // template's mismatch with the scene is the same in both images.
  Eigen::MatrixXd best;
  double largest = -1;
  for (const int m : {1, 2, 3}) {
    const int nb = (kBlocks + m - 1) / m;
    std::vector<Row> merged(static_cast<size_t>(nb * nb), Row::Zero());
    for (int by = 0; by < kBlocks; ++by)
      for (int bx = 0; bx < kBlocks; ++bx)
        merged[static_cast<size_t>((by / m) * nb + bx / m)] +=
            scores[static_cast<size_t>(by * kBlocks + bx)];
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(nf, nf);
    int blocks = 0;
    for (const Row& g : merged) {
      const Eigen::VectorXd gs = select(g, idx);
      M += gs * gs.transpose();
      blocks += g.squaredNorm() > 0 ? 1 : 0;
    }
    if (blocks < 12) continue;
    const double n = p.used;
    const double factor = blocks / (blocks - 1.0) * (n - 1.0) / (n - nf);
    const Eigen::MatrixXd C = factor * Ninv * M * Ninv;
    const double size = (C * N).trace();
    if (size > largest) {
      largest = size;
      best = C;
    }
  }
  if (largest <= 0 || !best.allFinite()) return out;
  // The pose's entries of it (with the rotation fixed, the translation's only).
  const int off = o.free_rotation ? 0 : 3;
  for (int i = off; i < 6; ++i)
    for (int j = off; j < 6; ++j)
      out.covariance(i, j) = o.sigma_scale * o.sigma_scale * best(i - off, j - off);
  out.ok = true;
  return out;
}

}  // namespace sg::locate
