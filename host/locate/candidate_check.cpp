// Stages 4-8 of locate for one recognised candidate (locate_stages.hpp, in pipeline order): the
// face aligned in the left image, its points matched along the rows, the pose, the right face's
// agreement, and the checks; the instance, or the reason it is turned down.
#include "locate/candidate_check.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "stereo/calibration_pose_covariance.hpp"

namespace sg::locate {
namespace {

cv::Vec3d sqrt_diag(const cv::Matx33d& S) {
  return {std::sqrt(std::max(0.0, S(0, 0))), std::sqrt(std::max(0.0, S(1, 1))),
          std::sqrt(std::max(0.0, S(2, 2)))};
}

// A (rotation, translation) perturbation covariance expressed in axes rotated by Rc.
cv::Matx66d rotate_covariance(const cv::Matx66d& C, const cv::Matx33d& Rc) {
  cv::Matx66d B = cv::Matx66d::zeros();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) B(i, j) = B(i + 3, j + 3) = Rc(i, j);
  return B * C * B.t();
}

// A 3 x 3 grid over the face (the plane z = thickness / 2), in the left camera frame.
std::vector<cv::Vec3d> face_points(const WorkpieceModel& m, const cv::Affine3d& T_cam_obj) {
  std::vector<cv::Vec3d> p;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      p.push_back(T_cam_obj *
                  cv::Vec3d(0.5 * i * m.face_width, 0.5 * j * m.face_height, m.thickness / 2));
  return p;
}

// The pose refined on both images at once from `start`, into `dp` when each image's correlation
// under it is within joint_max_correlation_loss of its free alignment's (and at least the
// alignment's least). With jo.free_rotation false, the rotation stays dp's (the free alignments')
// and only the position is refined: the covariance is then dp's rotation block with the
// position's conditional one, the rotation's uncertainty carried into the translation as the
// pose's perturbation (rotation about the rectified frame's origin) carries it. `worse`: the
// lower of the two correlations.
bool joint_pose(const CandidateContext& c, const cv::Affine3d& start, double left_corr,
                double right_corr, const JointOptions& jo, PoseEstimate& dp,
                double* worse = nullptr) {
  const LocateOptions& o = c.options;
  const bool keep_rotation = !jo.free_rotation;
  const JointRefinement j =
      refine_pose_joint(c.model, c.left_rect, c.right_rect, c.cam, start, o.align, jo);
  if (!j.ok) return false;
  const double least = o.align.min_correlation;
  if (j.correlation_left < std::max(least, left_corr - o.joint_max_correlation_loss) ||
      j.correlation_right < std::max(least, right_corr - o.joint_max_correlation_loss))
    return false;
  if (worse) *worse = std::min(j.correlation_left, j.correlation_right);
  cv::Matx66d C = j.covariance;
  if (keep_rotation) {
    const cv::Matx33d Crr = dp.covariance.get_minor<3, 3>(0, 0);
    const cv::Vec3d t = j.T_rect_obj.translation();
    const cv::Matx33d K(0, -t[2], t[1], t[2], 0, -t[0], -t[1], t[0], 0);  // [t]x
    const cv::Matx33d Ctt = K * Crr * K.t() + j.covariance.get_minor<3, 3>(3, 3);
    const cv::Matx33d Ctr = K * Crr;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        C(a, b) = Crr(a, b);
        C(a + 3, b + 3) = Ctt(a, b);
        C(a + 3, b) = Ctr(a, b);
        C(a, b + 3) = Ctr(b, a);
      }
  }
  dp.ok = true;
  dp.T_rect_obj = j.T_rect_obj;
  dp.covariance = C;
  return true;
}

// The joint refinement where the two free alignments fit no rigid pose (or the right one did not
// align): from their best rigid fit, the left face's own pose and the stereo points' pose, the
// accepted result with the highest correlation in its worse image.
bool joint_rescue(const CandidateContext& c, const cv::Matx33d& H_left,
                  const std::optional<cv::Affine3d>& fit, const cv::Affine3d& stereo_pose,
                  double left_corr, double right_corr, PoseEstimate& dp) {
  std::vector<cv::Affine3d> starts;
  if (fit) starts.push_back(*fit);
  if (const auto lf = left_face_pose(c.model, H_left, c.cam)) starts.push_back(*lf);
  starts.push_back(stereo_pose);
  // These starts can be farther off than an accepted pose's pixel or two: coarse to fine.
  JointOptions jo = c.options.joint;
  jo.free_rotation = true;
  jo.coarse_to_fine = true;
  bool found = false;
  double best = -1;
  for (const cv::Affine3d& s : starts) {
    PoseEstimate q;
    double worse = 0;
    if (joint_pose(c, s, left_corr, right_corr, jo, q, &worse) && worse > best) {
      best = worse;
      dp = q;
      found = true;
    }
  }
  return found;
}

}  // namespace

CandidateCheck check_candidate(const CandidateContext& c, const features::Features& f,
                               const Detection& det, StageTimings& tm) {
  const LocateOptions& o = c.options;
  auto rejected = [](Reason r, std::string why) {
    CandidateCheck out;
    out.reason = r;
    out.why = std::move(why);
    return out;
  };
  auto t0 = Clock::now();
  // Dense alignment of the face in the left image: verifies the detection (a wrong
  // homography does not correlate) and makes its outline exact for the edge centre.
  const bool dense = !c.model.face_image.empty();
  Detection d = det;
  FaceAlignment left_al;
  if (dense) {
    t0 = Clock::now();
    left_al = align_face(c.model, c.left_rect, det.H, o.align);
    tm.align += ms_since(t0);
    if (!left_al.ok) {
      return rejected(Reason::left_alignment_failed,
                      "face not aligned in the left image (correlation " +
                          std::to_string(left_al.correlation) + ", corners moved " +
                          std::to_string(left_al.moved) + " x its size)");
    }
    d.H = left_al.H;
    d.outline = face_outline(c.model, d.H);
    d.region = cv::boundingRect(d.outline) & cv::Rect(0, 0, c.left_rect.cols, c.left_rect.rows);
  }
  t0 = Clock::now();
  StereoCounts counts;
  std::vector<StereoObservation> st = stereo_in_region(c.matcher, f, d, &counts, c.cam.baseline());
  if (dense) {
    // The aligned face also gives points between the keypoints to match along the rows.
    // Guided by the keypoints' disparity plane; a last-pose candidate (no keypoints) by the left
    // face's own pose, as a search over the whole depth range costs 10x its align stage. When that
    // guide leaves too few, the whole range. (Outline candidates keep the whole range: guided,
    // tuning set B found 43 of 115 parts, not 44.)
    std::vector<StereoObservation> g;
    if (det.guide_from_left_face && st.size() < 3) {
      g = stereo_on_face_grid(c.matcher, c.model, d,
                              left_face_disparity_guide(c.model, d.H, c.cam));
      if (static_cast<int>(g.size()) < o.min_stereo_points) g.clear();
    }
    if (g.empty()) g = stereo_on_face_grid(c.matcher, c.model, d, st);
    st.insert(st.end(), g.begin(), g.end());
  }
  tm.stereo += ms_since(t0);
  const int measured = static_cast<int>(st.size());
  // Too few points matched along the rows (a low-contrast face, wood or cardboard, or one whose
  // texture runs along the rows): with left_face_seed, the pose the left face's homography alone
  // implies (its size gives the depth) only seeds the right alignment, and the pose must then come
  // from both aligned faces; the stereo-points fallback is not open to it, nor are its seed
  // points counted as measured. (The seed lies on a plane, so not_planar cannot turn it down:
  // the two aligned faces' fit to one rigid pose is then the only check that the face is flat.)
  bool seed_only = false;
  if (measured < o.min_stereo_points && dense && o.left_face_seed) {
    std::vector<StereoObservation> seed = left_face_disparity_guide(c.model, d.H, c.cam);
    if (seed.size() >= 4) {
      st = std::move(seed);
      seed_only = true;
    }
  }
  if (!seed_only && measured < o.min_stereo_points) {
    return rejected(counts.out_of_range * 2 > counts.tried ? Reason::out_of_depth_range
                                                           : Reason::few_stereo_matches,
                    std::to_string(st.size()) + " stereo points (need " +
                        std::to_string(o.min_stereo_points) + ")");
  }
  t0 = Clock::now();
  const std::optional<cv::Point2f> centre = edge_centre(c.left_rect, d);
  tm.centre += ms_since(t0);
  t0 = Clock::now();
  std::vector<cv::Point2f> lp;
  std::vector<int> li;
  for (const auto& m : d.inliers) {
    lp.push_back(f.keypoints[static_cast<size_t>(m.queryIdx)].pt);
    li.push_back(m.trainIdx);
  }
  PoseEstimate pe = estimate_pose(c.model, d, st, lp, li, c.cam);
  tm.pose += ms_since(t0);
  if (!pe.ok) {
    return rejected(Reason::no_pose,
                    "no pose from the " + std::to_string(st.size()) + " stereo points");
  }
  std::string source = "stereo_points";  // a model without a face image
  bool joint_refined = false;
  double lr = -1;
  std::optional<TablePriorCheck> table;  // tried: what the table's tilt gave
  if (dense) {
    // Left-right agreement: the right face aligned from the disparity plane; when it does not
    // align or fits no rigid pose with the left one, aligned again from the keypoint pose;
    // then the pose from the left face and the stereo matches alone.
    t0 = Clock::now();
    PoseEstimate dp;
    bool right_aligned = false;
    double right_corr = -1, fallback_rms = -1;
    // The free alignments' best rigid fit, refused or not, and its right correlation: the joint
    // refinement's start and its reference.
    std::optional<cv::Affine3d> fit_pose;
    double fit_right_corr = -1;
    auto try_right = [&](const cv::Matx33d& seed) {
      const FaceAlignment al = align_face(c.model, c.right_rect, seed, o.align);
      right_corr = std::max(right_corr, al.correlation);
      if (!al.ok) return false;
      right_aligned = true;
      // The two alignments' own uncertainty, when both have one.
      AlignmentCovariances ac;
      ac.left = left_al.covariance;
      ac.right = al.covariance;
      ac.scale = o.alignment_sigma_scale;
      const bool own = o.alignment_sigma && left_al.has_covariance && al.has_covariance;
      const PoseEstimate q = refine_pose_dense(c.model, d.H, al.H, c.cam, pe,
                                               o.max_lr_disagreement_px, own ? &ac : nullptr);
      if (q.misfit_px > 0 && (lr < 0 || q.misfit_px < lr)) {
        lr = q.misfit_px;
        fit_pose = q.T_rect_obj;
        fit_right_corr = al.correlation;
      }
      if (q.ok) dp = q;
      return q.ok;
    };
    if (try_right(right_homography(d.H, st)))
      source = seed_only ? "both_faces_left_seed" : "both_faces";
    else if (try_right(right_homography_from_pose(c.model, pe.T_rect_obj, c.cam)))
      source = "both_faces_reseeded";
    else if ((o.joint_refine >= 2 ||
              (o.joint_refine >= 1 && fit_pose && lr < o.joint_rescue_below_px)) &&
             joint_rescue(c, d.H, fit_pose, pe.T_rect_obj, left_al.correlation,
                          fit_pose ? fit_right_corr : o.align.min_correlation, dp))
      source = "both_images_joint";
    else if (o.stereo_fallback && !seed_only) {
      const PoseEstimate q =
          refine_pose_left_stereo(c.model, d.H, st, c.cam, pe, o.max_fallback_rms_px);
      fallback_rms = q.misfit_px;
      if (q.ok) {
        dp = q;
        source = "left_face_and_stereo_points";
      }
    }
    tm.align += ms_since(t0);
    if (!dp.ok) {
      if (seed_only)
        return rejected(
            Reason::few_stereo_matches,
            std::to_string(measured) + " stereo points (need " +
                std::to_string(o.min_stereo_points) +
                "), and the right face seeded from the left face's pose " +
                (right_aligned ? "fits no rigid pose with it (left-right disagreement " +
                                     std::to_string(lr) + " px RMS)"
                               : "did not align"));
      if (right_aligned)
        return rejected(
            Reason::stereo_disagreement,
            "the two aligned faces fit no rigid pose (left-right disagreement " +
                std::to_string(lr) + " px RMS, limit " + std::to_string(o.max_lr_disagreement_px) +
                "; left face + stereo points " + std::to_string(fallback_rms) + " px RMS)");
      else
        return rejected(Reason::right_alignment_failed,
                        "face not aligned in the right image (correlation " +
                            std::to_string(right_corr) + "; left face + stereo points " +
                            std::to_string(fallback_rms) + " px RMS)");
    }
    // A face whose own images fix its tilt poorly (far or small): the table's, where it lies on
    // it. Before the joint refinement of the position, which then refines it under that tilt
    // (after it when that refinement frees the rotation too).
    const TablePriorOptions& tp = o.table_prior;
    auto table_tilt = [&](PoseEstimate& q) {
      if (!tp.enabled || !c.support) return;
      const double own = std::sqrt(std::max(0.0, cv::trace(q.covariance.get_minor<3, 3>(0, 0))));
      const SupportPlane* plane = own > tp.above_deg * CV_PI / 180 ? c.support() : nullptr;
      if (plane) table = apply_table_prior(c.model, *plane, tp, q.T_rect_obj, q.covariance);
    };
    JointOptions jo = o.joint;
    jo.free_rotation = o.joint_free_rotation;
    jo.coarse_to_fine = false;  // from the accepted pose, a pixel or two off at most
    const bool tilt_first = tp.before_joint && !jo.free_rotation;
    if (tilt_first) table_tilt(dp);
    // The accepted pose's position refined on both images at once (not the fallback's: its right
    // face did not align or disagreed).
    t0 = Clock::now();
    if (o.joint_refine >= 1 && source != "both_images_joint" &&
        source != "left_face_and_stereo_points" &&
        joint_pose(c, dp.T_rect_obj, left_al.correlation,
                   fit_right_corr > 0 ? fit_right_corr : o.align.min_correlation, jo, dp))
      joint_refined = true;
    tm.align += ms_since(t0);
    if (!tilt_first) table_tilt(dp);
    pe.T_rect_obj = dp.T_rect_obj;
    pe.covariance = dp.covariance;
    // The inlier keypoints' left reprojection under the final pose.
    double sq = 0;
    for (size_t i = 0; i < lp.size(); ++i) {
      const cv::Point3f& q = c.model.object_points[static_cast<size_t>(li[i])];
      const cv::Point2d p = c.cam.project(pe.T_rect_obj * cv::Vec3d(q.x, q.y, q.z));
      sq += std::pow(p.x - lp[i].x, 2) + std::pow(p.y - lp[i].y, 2);
    }
    pe.reprojection_px = std::sqrt(sq / static_cast<double>(std::max<size_t>(1, lp.size())));
  }
  const double z = pe.T_rect_obj.translation()[2];
  if (z < o.z_min || z > o.z_max) {
    return rejected(Reason::out_of_depth_range,
                    "depth " + std::to_string(z) + " m outside the working range");
  }
  const double size_px = std::sqrt(std::max(1.0, cv::contourArea(d.outline)));
  const cv::Point2d fc = c.cam.project(pe.feature_centroid);
  const double check = centre ? std::hypot(centre->x - fc.x, centre->y - fc.y) : 0.0;
  if (pe.plane_rms_m > o.max_plane_rms) {
    return rejected(Reason::not_planar, "plane rms " + std::to_string(pe.plane_rms_m) +
                                            " m (limit " + std::to_string(o.max_plane_rms) + ")");
  }
  if (pe.reprojection_px > o.max_reprojection_px) {
    return rejected(Reason::high_reprojection,
                    "reprojection " + std::to_string(pe.reprojection_px) + " px RMS (limit " +
                        std::to_string(o.max_reprojection_px) + ")");
  }
  if (check > o.max_centre_disagreement * size_px) {
    return rejected(Reason::centre_mismatch,
                    "centre check " + std::to_string(check) + " px (limit " +
                        std::to_string(o.max_centre_disagreement * size_px) + ")");
  }
  Instance in;
  const cv::Affine3d T_cam_rect(c.cam.R1().t(), cv::Vec3d(0, 0, 0));
  in.T_cam_obj = T_cam_rect * pe.T_rect_obj;
  in.T_base_obj = c.T_base_cam * in.T_cam_obj;
  in.T_base_grasp = in.T_base_obj * c.model.T_obj_grasp;
  in.inliers = static_cast<int>(d.inliers.size());
  in.stereo_points = seed_only ? measured : pe.points;
  in.reprojection_px = pe.reprojection_px;
  in.correlation = left_al.correlation;
  in.plane_rms_m = pe.plane_rms_m;
  // The image measurements' covariance (rectified frame) turned into the left camera frame,
  // plus what the calibration's own uncertainty adds (zero for a calibration without one).
  const cv::Matx33d Rc = c.cam.R1().t();
  const cv::Matx66d C =
      rotate_covariance(pe.covariance, Rc) +
      stereo::calibration_pose_covariance(c.calib, face_points(c.model, in.T_cam_obj));
  in.sigma_position = sqrt_diag(stereo::point_covariance(C, in.T_cam_obj.translation()));
  in.sigma_rotation = sqrt_diag(C.get_minor<3, 3>(0, 0));
  const double sp = cv::norm(in.sigma_position), sr = cv::norm(in.sigma_rotation);
  if (sp > o.max_sigma_position || sr > o.max_sigma_rotation_deg * CV_PI / 180) {
    const std::string no_table =
        table && !table->applied ? "; the table's tilt not taken: " + table->why : "";
    return rejected(Reason::uncertain_pose, "sigma " + std::to_string(sp * 1e3) + " mm, " +
                                                std::to_string(sr * 180 / CV_PI) + " deg (limits " +
                                                std::to_string(o.max_sigma_position * 1e3) +
                                                " mm, " + std::to_string(o.max_sigma_rotation_deg) +
                                                " deg" + no_table + ")");
  }
  const cv::Point2f cp =
      centre ? *centre : cv::Point2f(static_cast<float>(fc.x), static_cast<float>(fc.y));
  in.centre_px = c.rectifier.unrectify_left_points({cp})[0];
  in.centre_check_px = check;
  in.outline_px = c.rectifier.unrectify_left_points(d.outline);
  in.lr_disagreement_px = lr;
  in.pose_source = source;
  in.joint_refined = joint_refined || source == "both_images_joint";
  in.tilt_from_table = table && table->applied;
  CandidateCheck out;
  out.ok = true;
  out.instance = std::move(in);
  return out;
}

}  // namespace sg::locate
