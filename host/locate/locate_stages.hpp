// The stages of `locate` ("Workpiece Recognition and Grasping System Based on Binocular Stereo
// Vision", sec. 3.3 and 4.3), one function each, one file each, in pipeline order:
//
//   match_to_model   left features -> model (k-NN, Lowe's ratio test)
//   recognise        Hough voting (centre, scale, rotation) then a homography face -> image per
//                    candidate, one per instance, with the region it bounds
//   guided_matches   each candidate's matches redone near where its homography puts the model's
//                    keypoints (refine_by_guided_matching refits it, twice)
//   outline_candidates  nothing found by keypoints: candidates from the face's outline
//   support_plane, plane_view_candidates  nor by outlines: the face searched for on the table's
//                    plane seen from above
//   stereo_in_region inlier keypoints -> right image: epipolar limits + ZNCC region matching
//   edge_centre      Canny, an open and a close, the mean of the edge points inside the region
//   estimate_pose    plane fit (face normal) + homography (in-plane rotation), refined by a
//                    stereo PnP (left and right reprojection of the model's metric points)
//   align_face       ECC alignment of the model's face image, left and right: verification
//   refine_pose_dense  the pose that fits both aligned homographies
//   refine_pose_joint  its position refined on both images at once (one rigid pose, the face
//                    image warped into both)
//   apply_table_prior  a far face lying on the support plane: the plane's tilt as a measurement
//                    of its own
//
// Everything is in the RECTIFIED left camera frame (pinhole, no distortion) until Locator turns
// it into the left camera frame and the robot base frame.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>
#include <opencv2/features2d.hpp>

#include <optional>
#include <string>
#include <vector>

#include "calib/stereo_calibration.hpp"
#include "features/extractor.hpp"
#include "locate/workpiece_model.hpp"
#include "stereo/region_match.hpp"
#include "stereo/triangulate.hpp"

namespace sg::locate {

// Guided matching (stage 3c): every image keypoint on the face that H (face mm -> image pixels)
// predicts is matched to the model keypoints H predicts within `radius` x the face's size of it
// (at least min_radius_px) whose size agrees within max_scale_ratio; the nearest is kept when it
// passes the ratio test against the nearest on another face point within that radius, and, for
// binary descriptors, differs in at most max_distance of the bits.
struct GuidedOptions {
  bool enabled = true;
  double radius = 0.12;          // search radius, x the projected face's size (sqrt of its area)
  double min_radius_px = 4;      // and at least this
  double refine_radius = 0.04;   // the second round's radius, after the first round's refit
  double max_scale_ratio = 2.0;  // keypoint size vs. the model's through H, either way
  double ratio = 0.9;            // against the nearest other face point within the radius
  double max_distance = 0.3;     // binary descriptors: fraction of bits
  double same_point_m = 0.003;   // model points this close are the same face point
};
struct RecogniseOptions {
  float ratio = 0.8f;            // Lowe's ratio test ...
  int knn = 6;                   // ... against the nearest of these k neighbours that lies
  double same_point_m = 0.003;   // farther than this from the best one on the face
  double ransac_px = 3.0;        // RANSAC inlier threshold of a candidate's homography (px)
  int min_matches = 10;          // fewer ratio-test matches: no_match
  int min_inliers = 4;           // fewer homography inliers: too_few_inliers (ECC verifies)
  int max_instances = 4;         // instances searched for in one image
  double min_side_px = 12;       // smallest projected face side accepted
  double max_anisotropy = 4;     // longest / shortest projected side ratio accepted
  double max_face_px = 0;        // largest projected face (sqrt of its area); 0: any (locate
                                 // sets it from z_min, largest_face_px)
  int min_votes = 3;             // Hough bin votes (distinct image keypoints) for a candidate
  int max_clusters = 12;         // candidates tried, most votes first
  double hough_position = 0.25;  // centre bin, as a fraction of the face diagonal
  double hough_log_scale = 1.0;  // scale bin (octaves)
  double hough_angle_deg = 30;   // rotation bin
  bool affine_fallback = true;   // an implausible homography outline: try the affine fit
  GuidedOptions guided;          // each plausible candidate's matches redone by guided matching
};

// The largest a face can appear (sqrt of its projected area, px): fronto-parallel at z_min, x 1.5
// for perspective and tilt; Locator sets RecogniseOptions::max_face_px to it. A larger candidate
// is a wrong homography, and aligning a template of its size would be the costliest stage.
double largest_face_px(const WorkpieceModel& model, double focal_px, double z_min);

// The face's corners (WorkpieceModel::face_corners order) through H (face mm -> image pixels).
std::vector<cv::Point2f> face_outline(const WorkpieceModel& model, const cv::Matx33d& H);
// A 9 x 7 grid over the face's central `fraction` of width and height (face mm).
std::vector<cv::Point2d> face_grid(const WorkpieceModel& model, double fraction);

std::vector<cv::DMatch> guided_matches(const WorkpieceModel& model, const features::Features& image,
                                       const cv::Matx33d& H, const GuidedOptions& options);

// Image keypoint (queryIdx) -> model keypoint (trainIdx) matches passing the ratio test. With
// `index` (a matcher trained on the model's descriptors, e.g. LSH for binary ones) the k nearest
// neighbours come from it instead of a brute-force search.
std::vector<cv::DMatch> match_to_model(const WorkpieceModel& model, const features::Features& image,
                                       int norm, const RecogniseOptions& options,
                                       cv::DescriptorMatcher* index = nullptr);

// Why a candidate (or the whole image) gave no instance, most specific first in the pipeline:
//   no_match               too few ratio-test matches, or no Hough bin with enough votes
//   too_few_inliers        no candidate's homography had enough inliers
//   implausible_outline    the homography's projected face is too small or too skewed, or larger
//                          than the face can appear within the depth range
//   left_alignment_failed  the model's face did not correlate in the left image
//   few_stereo_matches     too few of the face's points matched along the rows of the right image
//   no_pose                no pose from the stereo points (degenerate spread)
//   right_alignment_failed the face aligned in the left image but not in the right one, and the
//                          stereo points alone did not give a pose consistent with it
//   stereo_disagreement    both faces aligned but no rigid pose fits both (nor a fallback)
//   not_planar             the triangulated face points are not on a plane
//   high_reprojection      the pose does not reproject the inlier keypoints
//   centre_mismatch        the edge centre is far from the feature centroid
//   uncertain_pose         the pose's reported 1-sigma exceeds the limits (LocateOptions)
//   out_of_depth_range     most points, or the pose, outside [z_min, z_max]
//   ambiguous              kept for callers that name an explicit ambiguity (not used by locate)
enum class Reason {
  none,
  no_match,
  too_few_inliers,
  ambiguous,
  out_of_depth_range,
  implausible_outline,
  left_alignment_failed,
  few_stereo_matches,
  no_pose,
  right_alignment_failed,
  stereo_disagreement,
  not_planar,
  high_reprojection,
  centre_mismatch,
  uncertain_pose,
};
const char* to_string(Reason r);

struct Detection {
  cv::Matx33d H = cv::Matx33d::eye();  // face coordinates (mm) -> rectified left pixels
  std::vector<cv::DMatch> inliers;     // of the matches given to recognise()
  std::vector<cv::Point2f> outline;    // the face corners in the image (WorkpieceModel order)
  cv::Rect region;                     // bounding box of the outline, clipped to the image
  double transfer_rms_px = 0;          // homography transfer error over the inliers
  // Stereo on the face grid guided by the aligned left face's own pose when the keypoints give
  // no guide (left_face_disparity_guide): set for Locator::track's candidate.
  bool guide_from_left_face = false;
};

// Generalised Hough transform (Lowe 2004, sec. 7.3): every match votes for the two nearest bins
// in each of centre x, centre y, log scale and rotation, predicted from its model keypoint's
// frame; bins with at least options.min_votes distinct image keypoints are candidate instances,
// most votes first. Returns the indices into `matches` of each candidate's votes.
std::vector<std::vector<int>> hough_clusters(const WorkpieceModel& model,
                                             const features::Features& image,
                                             const std::vector<cv::DMatch>& matches,
                                             const RecogniseOptions& options);

// A candidate redone by guided matching, twice (GuidedOptions::radius, then refine_radius around
// the refitted homography): its homography, outline, inliers and transfer error replaced while
// the refit has at least as many inliers and a plausible outline. recognise() calls it for every
// plausible candidate when options.guided.enabled.
void refine_by_guided_matching(const WorkpieceModel& model, const features::Features& image,
                               const RecogniseOptions& options, Detection& detection);

// Instances by a generalised Hough transform: each match predicts the face's centre, scale and
// rotation from its keypoint frame; each well-voted bin gives a homography (RANSAC on its votes,
// then re-scored and refined on every match). The matches inside an accepted instance's outline
// are used up. When none is accepted, `why` says why.
std::vector<Detection> recognise(const WorkpieceModel& model, const features::Features& image,
                                 const std::vector<cv::DMatch>& matches, cv::Size image_size,
                                 const RecogniseOptions& options, Reason* why);

// Outline candidates (stage 3d), for an image where the keypoints gave no instance: the line
// segments (LSD on the image blurred by blur_sigma, at least min_segment_px, pieces on one line
// joined) that form the face's outline: four meeting end to end (within max_junction_gap_px),
// three (a "U": the fourth side from the calibration and the face's size), two meeting at a
// corner (an "L", P3P with the face's size; corner_quads), or a closed contour of the segments
// drawn segment_extend_px longer (filling min_fill of its hull). Each corner assignment whose
// rectangle fits a rigid pose (IPPE) within max_shape_misfit x its size, facing the camera at
// 0.8 z_min..1.2 z_max, is scored by the correlation of its inside with the face image at about
// 40 px across; scores below min_score are dropped, a second assignment of one outline goes on
// when it scores within keep_second_within of the first (a near-symmetric face). At most
// max_candidates, best first, one per outline, the sides refitted to Canny edges (canny_low,
// canny_high) within side_band_px. The detections have no inliers: ECC and the stereo checks
// verify them. Tuning seeds 7200-7247 (varied pool, photo model, generated calibration): 14 ->
// 17 of 56 parts found, no false pose in 48 + 16 empty scenes; without corner_quads 16.
struct OutlineOptions {
  bool enabled = true;
  double blur_sigma = 1.0;
  double canny_low = 20, canny_high = 50;
  double lsd_scale = 0.8;  // LSD's own resampling of the image (its default)
  double min_segment_px = 8, segment_extend_px = 3, max_junction_gap_px = 8;
  bool corner_quads = true;
  double min_fill = 0.8;
  double side_band_px = 2.5;
  double max_shape_misfit = 0.03;
  double min_score = 0.3;
  double keep_second_within = 0.15;
  int max_candidates = 6;
};
std::vector<Detection> outline_candidates(const WorkpieceModel& model, const cv::Mat& grey,
                                          const cv::Rect& area, const stereo::RectifiedRig& cam,
                                          double z_min, double z_max, double min_side_px,
                                          double max_face_px, const OutlineOptions& options);

// Plane-view candidates (stage 3e), for an image where neither the keypoints nor the outlines
// gave an instance: the support plane (the table) from a coarse disparity map (StereoBM at half
// resolution, bm_block, over the area; RANSAC in disparity space with ransac_iterations, inliers
// within plane_tolerance_px, least squares on them), kept when it holds at least min_plane_share
// of min_plane_points or more valid disparities. The area is then resampled onto that plane
// raised by the model's thickness (a part lying on it shows its face there), at the pitch that
// gives the face's shorter side face_px pixels (coarser when the view would exceed max_view_px),
// in `turns` turns about its normal (a multiple of 4: one view serves a template's four quarter
// turns); the face image (its border, 10 %, left out, both blurred by blur_sigma) is correlated
// over each, at half resolution first (the local maxima above coarse_min_score, at most
// max_coarse_peaks per turn, go on to full resolution), and the best peaks above min_score, at
// least half the face's shorter side apart and within the depth range, give up to max_candidates
// faces lying on the plane. ECC and the stereo checks verify them (no inliers).
struct PlaneViewOptions {
  bool enabled = true;
  int bm_block = 9;
  int min_plane_points = 200;
  int ransac_iterations = 200;
  double plane_tolerance_px = 1.0;
  double min_plane_share = 0.25;
  double face_px = 20;
  int max_view_px = 800;
  int turns = 24;
  double blur_sigma = 1.0;
  double min_score = 0.45;
  double coarse_min_score = 0.3;  // at half the view's resolution, where the search starts
  int max_coarse_peaks = 50;      // per turn, best first
  int max_candidates = 4;
  bool guide_from_left_face = true;  // Detection::guide_from_left_face of the candidates
  // The support plane's covariance x sigma_scale^2: its normal's error against its sigma from the
  // fit's residuals was 2.2-2.9 on tuning seeds 7318, 7330, 7343 and 7347 (true rig; block
  // matching's sub-pixel bias on a slanted table is not in the residuals' spread).
  double sigma_scale = 2.5;
};
// The support plane in the rectified left frame: normal . X = distance (normal away from the
// camera, distance > 0), and the share of the valid disparities within the tolerance of it.
// covariance: of (normal, distance), from the least-squares fit's residuals, its variance grown
// by the number of sampled disparities one block-matching window covers (they share pixels)
// and by PlaneViewOptions::sigma_scale^2.
struct SupportPlane {
  cv::Vec3d normal;
  double distance = 0;
  double share = 0;
  cv::Matx44d covariance = cv::Matx44d::zeros();
  // Height of a point above the plane (towards the camera) and its variance from the plane's
  // covariance alone.
  double height(const cv::Vec3d& X) const { return distance - normal.dot(X); }
  double height_variance(const cv::Vec3d& X) const {
    const cv::Vec4d J(-X[0], -X[1], -X[2], 1);
    return (J.t() * covariance * J)(0);
  }
};
std::optional<SupportPlane> support_plane(const cv::Mat& left_rect, const cv::Mat& right_rect,
                                          const cv::Rect& area, double min_disparity,
                                          double max_disparity, const stereo::RectifiedRig& cam,
                                          const PlaneViewOptions& options);
std::vector<Detection> plane_view_candidates(const WorkpieceModel& model, const cv::Mat& grey,
                                             const cv::Rect& area, const stereo::RectifiedRig& cam,
                                             const SupportPlane& plane, double z_min, double z_max,
                                             const PlaneViewOptions& options);

// A left point matched into the right image on the same row (rectified pixels).
struct StereoObservation {
  int model_index = -1;  // model keypoint, -1 for a grid point
  cv::Point2f left;
  double xr = 0, disparity_sigma = 0;
};

struct StereoCounts {
  int tried = 0, matched = 0, out_of_range = 0;
};

// Region matching (ZNCC along the row) of every inlier keypoint, the disparity search range set
// by the depth range [z_min, z_max] (epipolar limits). With the baseline given, the range is
// narrowed further to the depth the homography's scale implies (its larger singular value is
// f / z whatever the face's tilt), -25 % / +30 %. A spread sample of up to 16 points is searched
// over that range; the disparity plane fitted to it guides the search of the rest
// (+- RegionMatchOptions::search_radius), and matches more than 1.5 px off that plane are dropped.
std::vector<StereoObservation> stereo_in_region(const stereo::RegionMatcher& matcher,
                                                const features::Features& image,
                                                const Detection& detection,
                                                StereoCounts* counts = nullptr,
                                                double baseline_m = 0);

// Least-squares disparity plane d = a x + b y + c through the observations (d = left.x - xr; a
// plane in space is one in (x, y, d) for a rectified pair), with one round of rejecting those
// more than 1.5 px off it. False with fewer than 3 (left).
bool fit_disparity_plane(const std::vector<StereoObservation>& observations, cv::Vec3d& abc);

// Region matching of a 9 x 7 grid over the face's inside, through the detection's homography
// (after dense alignment): the points between the keypoints (model_index -1). The disparity
// plane of `guide` (the keypoints' observations, >= 3) limits the search to +- search_radius and
// drops matches more than 1.5 px off it; without a guide the whole range is searched. Points on
// untextured patches fail the matcher's texture check and are left out.
std::vector<StereoObservation> stereo_on_face_grid(const stereo::RegionMatcher& matcher,
                                                   const WorkpieceModel& model,
                                                   const Detection& detection,
                                                   const std::vector<StereoObservation>& guide);

// Tracking's second seed: the model's face image as H (face mm -> rectified px) shows it, turned
// about the face's normal by each of `turns_deg` (0: as H shows it; a part turned on the table as
// it moved), the box of its inner 45 %, searched over `area` of `grey` by normalised correlation
// (half resolution for faces of 48 px and more); H turned and moved by the best turn and
// translation, or nullopt when the best score is below min_score. Locator::track uses it when the
// alignment from the last pose fails: unturned first, then turned.
std::optional<cv::Matx33d> search_face(const WorkpieceModel& model, const cv::Mat& grey,
                                       const cv::Matx33d& H, const cv::Rect& area, double min_score,
                                       const std::vector<double>& turns_deg);

// A guide for stereo_on_face_grid when the keypoints give none (Detection::guide_from_left_face):
// the face's corners at the disparities of the pose its left homography alone
// implies (IPPE on the corners; the face's size gives the depth, to about 1 % at a 100 px face,
// i.e. well within the guide's 1.5 px). Empty when that pose is degenerate or behind the camera.
std::vector<StereoObservation> left_face_disparity_guide(const WorkpieceModel& model,
                                                         const cv::Matx33d& H_left,
                                                         const stereo::RectifiedRig& cam);

// "Workpiece Recognition and Grasping System Based on Binocular Stereo Vision", sec. 3.3: Canny on
// the contrast-stretched region, an opening and a closing, then the mean of the edge points inside
// the outline. nullopt when fewer than 20 edge points remain.
std::optional<cv::Point2f> edge_centre(const cv::Mat& grey_left, const Detection& detection);

// Dense alignment of the model's face image (WorkpieceModel::face_image) with a rectified image.
struct AlignOptions {
  double margin = 0.06;          // fraction of the face left out at each side (its edges)
  int roi_margin_px = 10;        // image margin around the predicted outline
  int coarse_iterations = 15;    // ECC iterations at the reduced resolution (faces >= 96 px)
  double coarse_slack = 0.25;    // half resolution correlation below min - slack: rejected
  int max_iterations = 15;       // ECC iterations at full resolution
  double epsilon = 1e-4;         // ECC stops when the correlation gains less
  int blur = 3;                  // ECC's Gaussian pre-filter (px, odd)
  double min_correlation = 0.7;  // less: not the workpiece (or not aligned)
  double max_shift = 0.5;        // a corner moving farther (x the face's size in px): rejected
};
struct FaceAlignment {
  bool ok = false;
  cv::Matx33d H = cv::Matx33d::eye();  // face (mm) -> image pixels, refined
  double correlation = 0;              // ECC correlation coefficient (-1..1)
  double moved = 0;                    // farthest corner's move from H_init, x the face's size
  // The covariance of H's first 8 entries (H normalised to H(2,2) = 1) from the alignment's own
  // residual (alignment_covariance); has_covariance = false when none was found.
  cv::Matx<double, 8, 8> covariance = cv::Matx<double, 8, 8>::zeros();
  bool has_covariance = false;
};
// Refines H_init (face mm -> pixels of `grey`, rectified 8-bit) by ECC over the face's inside.
// ok = false (H = H_init) without a face image, when ECC does not converge, or by the options.
FaceAlignment align_face(const WorkpieceModel& model, const cv::Mat& grey,
                         const cv::Matx33d& H_init, const AlignOptions& options = {});

// The covariance of an aligned H's first 8 entries (H normalised to H(2,2) = 1): Gauss-Newton at
// the final warp on the template and `grey` pre-filtered as ECC filters them, the residual of the
// fit image = gain x template + bias, cluster-robust over blocks of the face (the residual is
// correlated over neighbouring pixels and more): the largest over blocks of 1/12, 1/6 and 1/4 of
// the face's side. False when the face is too small or off the image.
bool alignment_covariance(const WorkpieceModel& model, const cv::Mat& grey, const cv::Matx33d& H,
                          const AlignOptions& options, cv::Matx<double, 8, 8>& covariance);

// The face's homography in the right rectified image predicted from the left one and the
// disparity plane through the stereo observations (a mean disparity when fewer than 3).
cv::Matx33d right_homography(const cv::Matx33d& H_left,
                             const std::vector<StereoObservation>& stereo);

struct PoseEstimate {
  bool ok = false;
  cv::Affine3d T_rect_obj;     // object pose in the rectified left frame
  cv::Matx66d covariance;      // of (rotation vector, translation) perturbations
  double reprojection_px = 0;  // RMS left reprojection error (px) of the points used
  double plane_rms_m = 0;      // RMS distance of the triangulated points from their plane
  cv::Vec3d feature_centroid;  // mean of the triangulated points (rectified frame, m)
  int points = 0;              // stereo points used
  double misfit_px = 0;        // refine_pose_dense / refine_pose_left_stereo: RMS residual (px)
};

// Needs >= 4 stereo observations spread over the face (else ok = false).
PoseEstimate estimate_pose(const WorkpieceModel& model, const Detection& detection,
                           const std::vector<StereoObservation>& stereo,
                           const std::vector<cv::Point2f>& left_points,
                           const std::vector<int>& left_model_index,
                           const stereo::RectifiedRig& cam);

// The pose that maps a grid over the face through both aligned homographies (left pixels and
// disparities), Gauss-Newton from `initial`, with its covariance (each homography's error as
// white noise projected onto its 8 parameters' span, left and right independent, the disparity
// carrying both, the scale from the misfit over the 16 - 6 dimensions no pose absorbs); ok = false
// when the step fails or the two homographies disagree with any rigid pose by more than
// `max_rms_px`. misfit_px is set whenever the fit ran (also when it is refused): the left-right
// disagreement.
//
// With `alignments` (both FaceAlignment::covariance), the error the two fits share is added: the
// mean of their own covariances (x scale^2) as a perturbation of the face's coordinates common
// to both views (the template against the scene's shading and blur is the same in both views and
// moves the pose without a misfit).
struct AlignmentCovariances {
  cv::Matx<double, 8, 8> left, right;  // of H_left's and H_right's first 8 entries
  double scale = 1;                    // their sigma's factor in the shared error
};
PoseEstimate refine_pose_dense(const WorkpieceModel& model, const cv::Matx33d& H_left,
                               const cv::Matx33d& H_right, const stereo::RectifiedRig& cam,
                               const PoseEstimate& initial, double max_rms_px = 0.5,
                               const AlignmentCovariances* alignments = nullptr);

// The face's homography in the right rectified image under a pose in the rectified left frame
// (the face plane z = thickness / 2 of the object frame): the seed of a second right alignment
// when the disparity plane's seed did not align or disagreed.
cv::Matx33d right_homography_from_pose(const WorkpieceModel& model, const cv::Affine3d& T_rect_obj,
                                       const stereo::RectifiedRig& cam);
// The same in the left rectified image: the seed of the face's alignment where the previous
// pair's pose puts it (Locator::track).
cv::Matx33d left_homography_from_pose(const WorkpieceModel& model, const cv::Affine3d& T_rect_obj,
                                      const stereo::RectifiedRig& cam);

// The fallback when the right image's face alignment cannot be used: one joint refinement of the
// pose from the left aligned homography (a grid over the face, left pixels) and the keypoint and
// grid stereo matches (their disparities), Huber-weighted, from `initial`. ok = false when the
// step fails or the RMS residual (left px and disparity px alike) exceeds max_rms_px.
PoseEstimate refine_pose_left_stereo(const WorkpieceModel& model, const cv::Matx33d& H_left,
                                     const std::vector<StereoObservation>& stereo,
                                     const stereo::RectifiedRig& cam, const PoseEstimate& initial,
                                     double max_rms_px = 1.0);

// The pose the left face's homography alone implies (IPPE on its corners; the face's known size
// gives the depth), in the rectified left frame; nullopt when the outline is not finite.
std::optional<cv::Affine3d> left_face_pose(const WorkpieceModel& model, const cv::Matx33d& H_left,
                                           const stereo::RectifiedRig& cam);

// Joint refinement of the pose on both rectified images (stage 8b): the face plane under one
// rigid pose, the model's face image warped into the left and the right image, each image modelled
// as gain x template + bias (+ with light_gradient a linear gradient across the face, the fall-off
// of a lamp over a low-contrast face); also free, the model's scale (one factor) and the right
// image's vertical offset. Levenberg-Marquardt with Huber weights from `initial` on every
// stride-th template pixel (at most about max_samples per image), the rotation held with
// free_rotation false. The left-right agreement is built in rather than checked: the caller
// compares the correlations with those of the two free alignments. covariance: cluster-robust
// over blocks of the face (1/12, 1/6, 1/4 of its side, the largest), a block's left and right
// scores pooled (their template mismatch is shared), x sigma_scale^2. ok = false when a view
// leaves its image or the normal equations are singular.
struct JointOptions {
  int iterations = 15;
  double max_samples = 3000;  // template samples per image
  // On tuning seeds 7200-7247: 31 of 56 found either way, near position RMS 0.38 -> 0.40 mm,
  // far 0.71 -> 0.70 mm; off.
  bool light_gradient = false;
  // The covariance's sigma factor: the residual's correlation over more than a quarter of the face
  // (the template against the scene). 2: median |position error| / sigma 1.0 on tuning seeds
  // 7200-7247 and 7400-7495 (1: 1.47 on the first).
  double sigma_scale = 2.0;
  // false: the rotation stays `initial`'s, and the covariance holds only the translation's
  // (conditional on that rotation).
  bool free_rotation = true;
  // A level at half resolution first (faces >= 48 px): a start farther than a pixel or two off.
  bool coarse_to_fine = true;
};
struct JointRefinement {
  bool ok = false;
  cv::Affine3d T_rect_obj;
  cv::Matx66d covariance = cv::Matx66d::zeros();  // (rotation vector, translation) perturbations
  double correlation_left = 0, correlation_right = 0;  // of the face under the pose (ECC's measure)
  int iterations = 0;
};
JointRefinement refine_pose_joint(const WorkpieceModel& model, const cv::Mat& left_rect,
                                  const cv::Mat& right_rect, const stereo::RectifiedRig& cam,
                                  const cv::Affine3d& initial, const AlignOptions& align,
                                  const JointOptions& options);

// The table's tilt for a face lying on it (stage 8c). A far or small face fixes its own tilt
// poorly (a 30 px face at 1 m spans about a pixel of disparity), while the support plane's tilt
// comes from thousands of disparities; the face's yaw and position it fixes well. Where the
// pose's own rotation 1-sigma exceeds above_deg (0: every face), and the face lies on the plane
// (its centre height_m above it within max_height_sigmas of the two's sigma plus height_tolerance_m
// of the model's thickness, and its normal within the chi-square max_chi2 (2 degrees of freedom) of
// the plane's under the two covariances with lean_sigma_deg added: how far from flat a part lying
// on the table may be), the plane's normal is taken as a measurement of the face's and the pose
// and its covariance updated by it (one Kalman update of the 6-D perturbation: the position
// moves with the rotation as their covariance says). A part leaning on another, or one on a
// stack, shows a normal or a height off the plane's and keeps its own pose.
struct TablePriorOptions {
  bool enabled = true;
  double above_deg = 0;
  double lean_sigma_deg = 0.2;
  double max_chi2 = 9.21;
  double max_height_sigmas = 3.0;
  double height_tolerance_m = 0.002;
  // A face tilted more than this from the plane is not lying on it, whatever its sigma (the
  // chi-square sees the tilt's sine: a face turned over would pass it).
  double max_tilt_deg = 30;
  // Before the joint refinement of the position (which then refines it under the new tilt);
  // false: after it, the update alone.
  bool before_joint = true;
};
struct TablePriorCheck {
  bool applied = false;
  double tilt_deg = 0;  // the face's normal from the plane's, before
  double chi2 = 0;      // that tilt's Mahalanobis distance squared
  double height_m = 0;  // the face centre's height above the plane, less the thickness
  double height_sigma_m = 0;
  std::string why;  // not applied: which test it failed
};
TablePriorCheck apply_table_prior(const WorkpieceModel& model, const SupportPlane& plane,
                                  const TablePriorOptions& options, cv::Affine3d& T_rect_obj,
                                  cv::Matx66d& covariance);

}  // namespace sg::locate
