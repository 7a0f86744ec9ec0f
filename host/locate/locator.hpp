// Locate a known workpiece in a calibrated stereo pair and give its grasp pose in the robot base.
//
//   sg::locate::Locator loc(model, calib, hand_eye.T_base_cam);
//   sg::locate::LocateResult r = loc.locate(left_bgr, right_bgr);
//   if (r.found) send(r.instances[0].T_base_grasp);   // else r.reason says why
//
// The stages are the functions of locate_stages.hpp; Locator holds what they reuse (remap
// tables, extractor buffers) and times each one. One Locator per thread.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <memory>
#include <string>
#include <vector>

#include "calib/stereo_calibration.hpp"
#include "locate/locate_stages.hpp"
#include "locate/workpiece_model.hpp"
#include "stereo/region_match.hpp"

namespace sg::locate {

struct LocateOptions {
  double z_min = 0.4, z_max = 1.2;  // working depth range (m): disparity search + final check
  RecogniseOptions recognise;
  // Its disparity range is set from z_min/z_max. The depth-edge check is off here: it removes
  // the face's points next to its outline, which a small face cannot spare (tuning seeds
  // 7200-7223: 13/28 found with it, 15/28 without, position RMS 1.08 vs 1.04 mm).
  stereo::RegionMatchOptions region = [] {
    stereo::RegionMatchOptions r;
    r.edge_shift = 0;
    return r;
  }();
  AlignOptions align;  // dense alignment (models with a face image)
  // When neither pass found an instance: candidates from closed outlines (models with a face
  // image), verified as the keypoints' are.
  OutlineOptions outline;
  // When the outlines gave none either: the face searched for on the support plane (a part lying
  // on the table, its face parallel to it; locate_stages.hpp).
  PlaneViewOptions plane_view;
  features::ExtractorOptions extractor = locate_extractor_options();
  int min_stereo_points = 6;              // fewer: too_few_inliers
  double max_plane_rms = 0.004;           // m; a less planar face is rejected: not_planar
  double max_reprojection_px = 8.0;       // RMS; more: high_reprojection
  double max_centre_disagreement = 0.35;  // edge centre vs feature centroid, / sqrt(outline area)
  double max_lr_disagreement_px = 0.5;    // RMS misfit of the two aligned faces to a rigid pose
  // The dense pose's covariance: the left-right misfit's (the two alignments' independent error)
  // plus, with alignment_sigma, the error both alignments share, from their own residuals
  // (alignment_covariance) with their sigma x alignment_sigma_scale. The residual's covariance
  // holds the template's mismatch only as far as it is correlated within a quarter of the face,
  // hence the factor. Tuning seeds 7200-7247 (varied pool, 0.4-1.2 m, SURF_FREAK), median
  // |error| / sigma of rotation (position): misfit alone 1.33 (0.81) with a generated
  // calibration and the photo model, 1.62 (0.80) with the true rig and the texture model; factor
  // 1: about 1.2 and 1.3; factor 1.5: 0.88 (0.79) and 1.04 (0.73), the same detections.
  bool alignment_sigma = true;
  double alignment_sigma_scale = 1.5;
  // A pose whose reported 1-sigma (norm over the axes) exceeds these is not given: uncertain_pose.
  // On tuning seeds 7200-7247 (true rig) the poses the finer pass found 12-13 mm off reported 4.6
  // and 10.4 mm; the good far ones at most 1.4 mm.
  double max_sigma_position = 0.003;  // m
  double max_sigma_rotation_deg = 2.0;
  // When the right alignment fails or disagrees: the right alignment again, seeded from the
  // keypoint pose, then (stereo_fallback) the pose from the left face and the stereo matches,
  // accepted up to this RMS residual (px).
  // Off by default: on tuning seeds 7200-7247 it gave one pose in 57 scenes, 7.9 deg off (a wrong
  // pose is worse than none).
  bool stereo_fallback = false;
  // Fewer than min_stereo_points matched along the rows: the right face aligned from the pose the
  // left face alone implies (its known size gives the depth), the pose from both aligned faces
  // (pose_source "both_faces_left_seed"); otherwise few_stereo_matches.
  bool left_face_seed = true;
  // The pose refined on both images at once (refine_pose_joint: one rigid pose, the face image
  // warped into both, the model's scale and the rectification's vertical offset free):
  //   1 (default): every accepted pose's position is refined so, its rotation kept from the two
  //     free alignments (pose_source gains "+joint"); joint_free_rotation refines the rotation too.
  //   2: also when the two free alignments fit no rigid pose within max_lr_disagreement_px or the
  //     right one did not align (pose_source "both_images_joint").
  //   0: off.
  // A joint pose is taken when each image's correlation under it is at least its free alignment's
  // less joint_max_correlation_loss, and at least align.min_correlation. Tuning seeds 7200-7247
  // (A) and 7400-7495 (B), SURF_FREAK, generated calibration, photo models, against 0: found 29 ->
  // 31 of 56 and 55 -> 70 of 115; near position RMS 0.79 -> 0.38 mm and 0.99 -> 0.45 mm, far
  // 1.18 -> 0.68 mm and 1.45 -> 0.71 mm; no false pose. The rotation refined too made it worse
  // (B near 0.32 -> 0.73 deg), and mode 2 gave 5 wrong poses on B (wood faces proposed turned).
  int joint_refine = 1;
  double joint_max_correlation_loss = 0.02;
  // With joint_refine 1, mode 2's rescue for two free alignments that fit a rigid pose this
  // nearly (RMS misfit below this, px; a face proposed turned misfits by several pixels); 0: off.
  double joint_rescue_below_px = 0;
  bool joint_free_rotation = false;
  JointOptions joint;
  double max_fallback_rms_px = 1.0;
  // A face lying on the table: the support plane's tilt as a measurement of its own
  // (apply_table_prior; the plane from a whole-image locate, kept for the tracking pairs after
  // it). Tuning seeds 7200-7247 (A) and 7400-7495 (B), against off: found 31 -> 37 of 56 and
  // 70 -> 83 of 115, far rotation RMS 1.17 -> 0.26 and 0.95 -> 0.58 deg, near 0.39 -> 0.25 and
  // 0.44 -> 0.18 deg; no false pose. Parts leaning 4 deg (7600-7647): 2 of 21 far ones took the
  // table's tilt wrongly; none of the near ones (BENCHMARKS.md, "The table's tilt").
  TablePriorOptions table_prior;
  // 2: the right image is rectified and prepared on a second thread while the left one is
  // rectified and the face aligned in it (the same pixels); 1: one thread. The Pi 4's tracking
  // estimate: 30.1 Hz with 2, 27.4 Hz with 1 (BENCHMARKS.md, "The table's tilt").
  int threads = 2;
  double upsample = 1.5;  // left image resampled by this before feature extraction (1: off)
  // When nothing is found at `upsample`, the whole search area again at this resampling (0 or
  // <= upsample: no second pass): a small or far face shows SURF more of its fine texture (tuning
  // seeds 7200-7247: far/small parts found 12 -> 15 of 40). Costs about (retry / upsample)^2 the
  // features stage again, on the images where the first pass found nothing.
  double retry_upsample = 3.0;
  // Binary descriptors: the model's k nearest neighbours from an LSH index built once in the
  // constructor (cv::FlannBasedMatcher, 12 tables, 20-bit keys, multi-probe 2) instead of brute
  // force. Approximate: off by default.
  bool lsh_index = false;
  // Binary descriptors: a model of at least this many rows is searched through a multi-index
  // hash built once in the constructor (features/binary_index.hpp: 16-bit substrings, buckets
  // within multi_index_radius bits probed; exact within 32 * (radius + 1) - 1 bits of FREAK's 512)
  // instead of brute force; 0: never. lsh_index, when set, takes precedence. The matches an
  // index passes are searched again exhaustively (match_to_model), so they are brute force's,
  // less the few whose nearest neighbour the index missed: on by default for models of
  // thousands of rows such as one taught from a photo (tuning seeds 7200-7247, photo models:
  // 14/56 found against brute force's 13/56, the same RMS; BENCHMARKS.md). Smaller models cost
  // brute force little, and on the tuning scenes of tests/locate/coarse_to_fine_test.cpp
  // (simulated models) the hash lost one of the two parts the finer pass finds.
  int multi_index_min_rows = 1000;
  int multi_index_radius = 1;
  // Locator::track: the face aligned from the last pose before any features (a part that stayed
  // or moved little costs no feature extraction or matching); false: features in the region.
  bool track_last_pose = true;
  // When that alignment fails: the face's predicted appearance searched for over the tracking
  // region (normalised correlation, search_face) and aligned from there, before the
  // features; the best score must reach track_search_min_score.
  bool track_search = true;
  double track_search_min_score = 0.5;
  // When that fails too: the search again with the face turned about its normal by +-1, 2, ...
  // track_search_turn_step_deg up to track_search_max_turn_deg (a part turned as it moved); 0:
  // translation only. After the unturned search, not with it: on small moves a turned template
  // can outscore the true one.
  double track_search_max_turn_deg = 30;
  double track_search_turn_step_deg = 10;
};

struct Instance {
  cv::Affine3d T_cam_obj;      // object in the left camera frame
  cv::Affine3d T_base_obj;     // object in the robot base frame
  cv::Affine3d T_base_grasp;   // grasp frame in the robot base frame
  int inliers = 0;             // homography inliers
  int stereo_points = 0;       // of them matched in the right image and used for the pose
  double reprojection_px = 0;  // RMS left reprojection of the inlier keypoints, final pose
  double correlation = 0;      // ECC correlation of the aligned face, left image (0: no face image)
  double plane_rms_m = 0;      // flatness of the triangulated face points
  cv::Vec3d sigma_position;    // 1-sigma of the object origin (m, left camera axes)
  cv::Vec3d sigma_rotation;    // 1-sigma of the rotation (rad, about the left camera axes)
  cv::Point2f centre_px;       // edge centre (the grasping paper, sec. 3.3), raw left image pixels
  double centre_check_px = 0;  // distance edge centre - projected feature centroid (rectified px)
  std::vector<cv::Point2f> outline_px;  // face corners, raw left image pixels
  // Left-right agreement: RMS misfit (px) of the left and right aligned faces to one rigid pose,
  // the smallest over the right alignments tried; -1 when no right alignment converged.
  double lr_disagreement_px = -1;
  // Where the pose came from: "both_faces" (the right face aligned from the disparity plane),
  // "both_faces_reseeded" (aligned from the keypoint pose), "both_faces_left_seed" (too few
  // stereo points; aligned from the left face's own pose), "left_face_and_stereo_points" (the
  // right alignment failed or disagreed), "both_images_joint" (the two free alignments fit no
  // rigid pose; the pose refined on both images at once, joint_refine 2) or "stereo_points"
  // (model without a face image).
  std::string pose_source;
  // The pose's position (with joint_free_rotation its rotation too) refined on both images at once
  // (LocateOptions::joint_refine): the position's sigma then is that refinement's.
  bool joint_refined = false;
  // The tilt taken from the support plane as a measurement of the face's own
  // (LocateOptions::table_prior): the rotation's sigma then holds the plane's and the lean's.
  bool tilt_from_table = false;
  double upsample = 0;  // the resampling of the pass that found it (LocateOptions)
  // What proposed it: "keypoints" (a pass's matches), "outline" (LocateOptions::outline),
  // "plane_view" (LocateOptions::plane_view) or "last_pose" (Locator::track); inliers is 0 for
  // all but the first.
  std::string found_by = "keypoints";
};

// Milliseconds per stage of the last locate() call.
struct StageTimings {
  double rectify = 0, features = 0, match = 0, homography = 0, stereo = 0, centre = 0, pose = 0,
         align = 0;
  double total = 0;
};

struct LocateResult {
  bool found = false;
  Reason reason = Reason::none;     // why nothing was found (Reason::none when found)
  std::vector<Instance> instances;  // best first (most inliers)
  StageTimings timings_ms;
  int features = 0, matches = 0;         // left keypoints, ratio-test matches to the model
  int candidates = 0;                    // recognised candidates verified (both passes)
  cv::Rect searched;                     // the rectified left image area the features came from
  std::vector<std::string> rejected;     // why each rejected candidate was rejected, in order
  std::vector<Reason> rejected_reasons;  // the same, as reasons
  // The same candidates' face outlines where they were proposed, before any alignment (raw left
  // image pixels, WorkpieceModel::face_corners order): where the pipeline looked.
  std::vector<std::vector<cv::Point2f>> rejected_outlines;
};

// The search region for the pair after one where `instance` was found (raw left pixels): its
// outline's bounding box grown by 60 % of its longer side (at least 48 px), within `image`.
cv::Rect tracking_region(const Instance& instance, cv::Size image);

class Locator {
 public:
  // Throws std::invalid_argument for a model without keypoints or an unusable calibration.
  Locator(WorkpieceModel model, const calib::StereoCalibration& calib,
          const cv::Affine3d& T_base_cam = cv::Affine3d::Identity(), LocateOptions options = {});
  ~Locator();
  Locator(Locator&&) noexcept;
  Locator& operator=(Locator&&) noexcept;

  // Raw (distorted) 8-bit BGR or grey images of the calibration's size; throws
  // std::invalid_argument otherwise. Finding nothing is a result (found = false), not an error.
  // When nothing is found, `reason` is that of the candidate which got farthest in the pipeline.
  LocateResult locate(const cv::Mat& left, const cv::Mat& right);
  // Whether a whole-image locate may run the plane view's search (LocateOptions::plane_view).
  // Over an empty table it runs on every pair and adds a fifth to three quarters to its cost
  // (BENCHMARKS.md); a caller that sees nothing pair after pair may skip it on most of them
  // (daemon.plane_view_every).
  enum class PlaneViewSearch { if_enabled, skip };
  LocateResult locate(const cv::Mat& left, const cv::Mat& right, PlaneViewSearch plane_view);
  // Tracking: features are extracted only inside `region` (raw left image pixels, e.g. the last
  // instance's outline_px bounding box grown by a margin); every other stage as above. An empty
  // region, or one too small for the detector, is the whole image.
  LocateResult locate(const cv::Mat& left, const cv::Mat& right, const cv::Rect& region);
  // Tracking from the previous pair's instance: first the face aligned where `last`'s pose puts
  // it, left and right, and verified as any candidate (found_by "last_pose", no features, so
  // inliers 0); when that fails, the face searched for over tracking_region(last) by correlation,
  // unturned, then turned, and aligned from there (LocateOptions::track_search,
  // track_search_max_turn_deg); when that fails too (the part turned or moved farther, or is
  // gone), the features of tracking_region(last) as locate(left, right,
  // region) does. Without LocateOptions::track_last_pose, only the latter.
  LocateResult track(const cv::Mat& left, const cv::Mat& right, const Instance& last);
  // Several parts tracked at once (the previous pair's instances): each from its last pose, its
  // face searched for over its own tracking region when that fails; the features of the regions
  // around all of them when any of them was not found so (the ones found are not given twice).
  LocateResult track(const cv::Mat& left, const cv::Mat& right, const std::vector<Instance>& last);
  // While tracking, now and then: track(left, right, last) and the whole image (a part that came
  // into view; the whole image alone can miss a far part that tracking holds), each part once:
  // the tracked ones first, in their order, then the whole image's new ones; timings, counts and
  // rejected lines of both.
  LocateResult redetect(const cv::Mat& left, const cv::Mat& right,
                        const std::vector<Instance>& last);

  const WorkpieceModel& model() const;
  const LocateOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sg::locate
