#include "locate/locate_option_table.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace sg::locate {

// clang-format off
#define SG_OPT(key, unit, integer, lo, hi, member, help)                                   \
  LocateOptionInfo {                                                                      \
    key, unit, integer, lo, hi, help,                                                    \
    [](const LocateOptions& o) { return static_cast<double>(member); },                  \
    [](LocateOptions& o, double v) { member = static_cast<decltype(member)>(v); }        \
  }

const std::vector<LocateOptionInfo>& locate_option_table() {
  static const std::vector<LocateOptionInfo> table{
    SG_OPT("z_min_m", "m", false, 0.05, 10, o.z_min, "nearest working depth (disparity search, final check)"),
    SG_OPT("z_max_m", "m", false, 0.05, 20, o.z_max, "farthest working depth"),
    SG_OPT("upsample", "", false, 1, 4, o.upsample, "left image resampled by this before features (1: off)"),
    SG_OPT("retry_upsample", "", false, 0, 4, o.retry_upsample, "nothing found: the image again at this resampling (0: no second pass)"),
    SG_OPT("threads", "", true, 1, 2, o.threads, "2: the right image is prepared on a second thread"),
    SG_OPT("min_stereo_points", "", true, 3, 1000, o.min_stereo_points, "fewer stereo matches: few_stereo_matches"),
    SG_OPT("max_plane_rms_m", "m", false, 1e-05, 0.05, o.max_plane_rms, "RMS off the face plane; more: not_planar"),
    SG_OPT("max_reprojection_px", "px", false, 0.1, 100, o.max_reprojection_px, "RMS left reprojection; more: high_reprojection"),
    SG_OPT("max_centre_disagreement", "", false, 0, 2, o.max_centre_disagreement, "edge centre vs feature centroid / face size; more: centre_mismatch"),
    SG_OPT("max_lr_disagreement_px", "px", false, 0, 20, o.max_lr_disagreement_px, "left and right aligned faces' RMS misfit to one pose"),
    SG_OPT("alignment_sigma", "", true, 0, 1, o.alignment_sigma, "1: the pose's sigma adds the error both alignments share (their own residuals); 0: their misfit alone"),
    SG_OPT("alignment_sigma_scale", "", false, 0, 10, o.alignment_sigma_scale, "factor on the alignments' own sigma in that shared error"),
    SG_OPT("max_sigma_position_m", "m", false, 1e-05, 1, o.max_sigma_position, "reported position 1-sigma; more: uncertain_pose"),
    SG_OPT("max_sigma_rotation_deg", "deg", false, 0.001, 90, o.max_sigma_rotation_deg, "reported rotation 1-sigma; more: uncertain_pose"),
    SG_OPT("stereo_fallback", "", true, 0, 1, o.stereo_fallback, "1: pose from the left face and the stereo matches when the right face fails"),
    SG_OPT("left_face_seed", "", true, 0, 1, o.left_face_seed, "1: too few stereo points: the right face seeded from the left face's own pose"),
    SG_OPT("joint_refine", "", true, 0, 2, o.joint_refine, "1: every accepted pose's position refined on both images at once; 2: also where the two faces fit no rigid pose; 0: off"),
    SG_OPT("joint_max_correlation_loss", "", false, 0, 1, o.joint_max_correlation_loss, "the joint pose's correlation in each image may fall this far below its free alignment's"),
    SG_OPT("joint_rescue_below_px", "px", false, 0, 20, o.joint_rescue_below_px, "joint_refine 1: the two faces misfitting a rigid pose by less than this are refined on both images at once (0: off)"),
    SG_OPT("joint_free_rotation", "", true, 0, 1, o.joint_free_rotation, "1: the joint refinement of an accepted pose also refines its rotation; 0: its position only"),
    SG_OPT("joint_light_gradient", "", true, 0, 1, o.joint.light_gradient, "1: the joint refinement models a linear light gradient across the face"),
    SG_OPT("joint_sigma_scale", "", false, 0, 10, o.joint.sigma_scale, "factor on the joint refinement's sigma"),
    SG_OPT("joint_max_samples", "", false, 200, 1e6, o.joint.max_samples, "template samples per image in the joint refinement"),
    SG_OPT("table_prior", "", true, 0, 1, o.table_prior.enabled, "1: a face whose own tilt is uncertain takes the table's when it lies on it"),
    SG_OPT("table_prior_above_deg", "deg", false, 0, 90, o.table_prior.above_deg, "the table's tilt only where the pose's own rotation 1-sigma exceeds this"),
    SG_OPT("table_lean_sigma_deg", "deg", false, 0.01, 30, o.table_prior.lean_sigma_deg, "how far from flat a part lying on the table may be (1-sigma)"),
    SG_OPT("table_max_chi2", "", false, 0, 1000, o.table_prior.max_chi2, "the face's tilt from the table's: largest chi-square (2 degrees of freedom)"),
    SG_OPT("table_max_height_sigmas", "", false, 0, 100, o.table_prior.max_height_sigmas, "the face's height above the table may differ from the part's thickness by this many sigma ..."),
    SG_OPT("table_height_tolerance_m", "m", false, 0, 0.1, o.table_prior.height_tolerance_m, "... plus this"),
    SG_OPT("table_max_tilt_deg", "deg", false, 0, 90, o.table_prior.max_tilt_deg, "a face tilted more than this from the table does not lie on it"),
    SG_OPT("table_before_joint", "", true, 0, 1, o.table_prior.before_joint, "1: the table's tilt before the joint refinement of the position; 0: after it"),
    SG_OPT("max_fallback_rms_px", "px", false, 0, 20, o.max_fallback_rms_px, "that fallback's RMS residual accepted"),
    SG_OPT("ratio", "", false, 0.1, 1, o.recognise.ratio, "Lowe's ratio test"),
    SG_OPT("knn", "", true, 2, 32, o.recognise.knn, "neighbours searched for the ratio test"),
    SG_OPT("same_point_m", "m", false, 0, 0.05, o.recognise.same_point_m, "neighbours this close on the face count as the same point"),
    SG_OPT("ransac_px", "px", false, 0.5, 20, o.recognise.ransac_px, "RANSAC inlier threshold of a candidate's homography"),
    SG_OPT("min_matches", "", true, 4, 10000, o.recognise.min_matches, "fewer ratio-test matches: no_match"),
    SG_OPT("min_inliers", "", true, 4, 10000, o.recognise.min_inliers, "fewer homography inliers: too_few_inliers"),
    SG_OPT("max_instances", "", true, 1, 32, o.recognise.max_instances, "instances searched for in one image"),
    SG_OPT("min_side_px", "px", false, 4, 1000, o.recognise.min_side_px, "smallest projected face side"),
    SG_OPT("max_anisotropy", "", false, 1, 20, o.recognise.max_anisotropy, "longest / shortest projected side"),
    SG_OPT("max_face_px", "px", false, 0, 100000, o.recognise.max_face_px, "largest projected face (sqrt of its area); 0: from z_min and the face's size"),
    SG_OPT("min_votes", "", true, 2, 1000, o.recognise.min_votes, "Hough votes of a candidate"),
    SG_OPT("max_clusters", "", true, 1, 200, o.recognise.max_clusters, "Hough candidates tried"),
    SG_OPT("hough_position", "", false, 0.05, 2, o.recognise.hough_position, "centre bin / face diagonal"),
    SG_OPT("hough_log_scale", "", false, 0.1, 4, o.recognise.hough_log_scale, "scale bin (octaves)"),
    SG_OPT("hough_angle_deg", "deg", false, 1, 180, o.recognise.hough_angle_deg, "rotation bin"),
    SG_OPT("affine_fallback", "", true, 0, 1, o.recognise.affine_fallback, "1: an implausible homography outline tries the cluster's affine fit"),
    SG_OPT("guided", "", true, 0, 1, o.recognise.guided.enabled, "1: each candidate's matches redone near where its homography puts the model's keypoints"),
    SG_OPT("guided_radius", "", false, 0.01, 1, o.recognise.guided.radius, "guided matching's search radius / face size, first round"),
    SG_OPT("guided_refine_radius", "", false, 0.005, 1, o.recognise.guided.refine_radius, "the same, second round (after the refit)"),
    SG_OPT("guided_ratio", "", false, 0.1, 1, o.recognise.guided.ratio, "guided matching's ratio test (against other points within the radius)"),
    SG_OPT("guided_max_distance", "", false, 0.01, 1, o.recognise.guided.max_distance, "guided matching's largest binary descriptor distance / bits"),
    SG_OPT("guided_max_scale_ratio", "", false, 1, 8, o.recognise.guided.max_scale_ratio, "keypoint size vs the model's through the homography"),
    SG_OPT("outline", "", true, 0, 1, o.outline.enabled, "1: nothing found by keypoints, candidates from the face's closed or three-sided outlines"),
    SG_OPT("outline_corner_quads", "", true, 0, 1, o.outline.corner_quads, "1: also from two sides meeting at a corner (P3P with the face's size)"),
    SG_OPT("outline_min_score", "", false, -1, 1, o.outline.min_score, "outline candidates: least correlation with the face image at 40 px"),
    SG_OPT("outline_max_candidates", "", true, 0, 100, o.outline.max_candidates, "outline candidates verified, best first"),
    SG_OPT("outline_lsd_scale", "", false, 0.1, 1, o.outline.lsd_scale, "the line segment detector's resampling of the image"),
    SG_OPT("outline_min_segment_px", "px", false, 2, 1000, o.outline.min_segment_px, "shortest line segment used as a side"),
    SG_OPT("plane_view", "", true, 0, 1, o.plane_view.enabled, "1: nothing found by keypoints or outlines, the face searched for on the support plane (a part lying on the table)"),
    SG_OPT("plane_view_face_px", "px", false, 8, 100, o.plane_view.face_px, "the face's shorter side in the plane view"),
    SG_OPT("plane_view_turns", "", true, 4, 360, o.plane_view.turns, "turns of the face searched for in the plane view (a multiple of 4)"),
    SG_OPT("plane_view_min_score", "", false, -1, 1, o.plane_view.min_score, "plane view: least correlation of a candidate"),
    SG_OPT("plane_view_coarse_min_score", "", false, -1, 1, o.plane_view.coarse_min_score, "plane view: least correlation at half resolution where the full one is tried"),
    SG_OPT("plane_view_max_coarse_peaks", "", true, 1, 100000, o.plane_view.max_coarse_peaks, "plane view: half-resolution peaks per turn tried at full resolution"),
    SG_OPT("plane_view_max_candidates", "", true, 0, 100, o.plane_view.max_candidates, "plane-view candidates verified, best first"),
    SG_OPT("plane_view_min_share", "", false, 0, 1, o.plane_view.min_plane_share, "share of the valid disparities on the support plane it needs"),
    SG_OPT("plane_view_sigma_scale", "", false, 0.1, 100, o.plane_view.sigma_scale, "factor on the support plane's sigma (its fit's residuals)"),
    SG_OPT("plane_view_guide", "", true, 0, 1, o.plane_view.guide_from_left_face, "1: the candidates' stereo guided by the left face's own pose"),
    SG_OPT("align_margin", "", false, 0, 0.4, o.align.margin, "face fraction left out at each side in ECC"),
    SG_OPT("align_roi_margin_px", "px", true, 0, 200, o.align.roi_margin_px, "image margin around the predicted outline"),
    SG_OPT("align_coarse_iterations", "", true, 0, 200, o.align.coarse_iterations, "ECC iterations at half resolution"),
    SG_OPT("align_coarse_slack", "", false, 0, 1, o.align.coarse_slack, "half-resolution correlation below min - slack: rejected"),
    SG_OPT("align_iterations", "", true, 1, 200, o.align.max_iterations, "ECC iterations at full resolution"),
    SG_OPT("align_epsilon", "", false, 1e-08, 0.1, o.align.epsilon, "ECC stops when the correlation gains less"),
    SG_OPT("align_blur_px", "px", true, 1, 15, o.align.blur, "ECC's Gaussian pre-filter (odd)"),
    SG_OPT("min_correlation", "", false, 0, 1, o.align.min_correlation, "ECC correlation of the face; less: *_alignment_failed"),
    SG_OPT("align_max_shift", "", false, 0.01, 2, o.align.max_shift, "a corner moving farther (x face size): rejected"),
    SG_OPT("region_half_window", "px", true, 1, 15, o.region.half_window, "region matching window half side"),
    SG_OPT("region_search_radius_px", "px", false, 0.5, 20, o.region.search_radius, "disparity search around a guess"),
    SG_OPT("region_min_score", "", false, -1, 1, o.region.min_score, "ZNCC a stereo match needs"),
    SG_OPT("region_lr_tolerance_px", "px", false, 0, 10, o.region.lr_tolerance, "left-right consistency of a stereo match"),
    SG_OPT("region_min_texture", "", false, 0, 100, o.region.min_texture, "grey-level std-dev a window needs"),
    SG_OPT("region_edge_shift_px", "px", false, 0, 30, o.region.edge_shift, "offset of the four shifted windows of the depth-edge check (0: off)"),
    SG_OPT("region_edge_tolerance_px", "px", false, 0.1, 10, o.region.edge_tolerance, "disparity a shifted window may differ by"),
    SG_OPT("lsh_index", "", true, 0, 1, o.lsh_index, "1: k-NN of binary descriptors from an LSH index (approximate)"),
    SG_OPT("multi_index_min_rows", "", true, 0, 10000000, o.multi_index_min_rows, "binary models of at least this many rows: k-NN from a multi-index hash (0: never)"),
    SG_OPT("multi_index_radius", "", true, 0, 2, o.multi_index_radius, "bits a probed bucket of the multi-index hash may differ by"),
    SG_OPT("track_last_pose", "", true, 0, 1, o.track_last_pose, "tracking: 1: the face aligned from the last pose before any features"),
    SG_OPT("track_search", "", true, 0, 1, o.track_search, "tracking: 1: that failing, the face searched for over the region by correlation, then aligned"),
    SG_OPT("track_search_min_score", "", false, -1, 1, o.track_search_min_score, "that search's least normalised correlation"),
    SG_OPT("track_search_max_turn_deg", "deg", false, 0, 180, o.track_search_max_turn_deg, "tracking: that search also with the face turned by up to this (0: translation only)"),
    SG_OPT("track_search_turn_step_deg", "deg", false, 1, 90, o.track_search_turn_step_deg, "tracking: the turns' step"),
    SG_OPT("max_keypoints", "", true, 0, 100000, o.extractor.max_keypoints, "keypoint budget of the scene (0: none)"),
    SG_OPT("hessian_threshold", "", false, 0, 10000, o.extractor.surf.hessian_threshold, "SURF Hessian threshold of the scene"),
  };
  return table;
}
#undef SG_OPT
// clang-format on

const LocateOptionInfo* find_locate_option(const std::string& key) {
  for (const LocateOptionInfo& i : locate_option_table())
    if (key == i.key) return &i;
  return nullptr;
}

namespace {

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

}  // namespace

void set_locate_option(LocateOptions& options, const std::string& key, double value) {
  const LocateOptionInfo* i = find_locate_option(key);
  if (!i) throw std::invalid_argument(key + " is not a locate option");
  if (i->integer && value != std::floor(value))
    throw std::invalid_argument(key + " must be a whole number, got " + number(value));
  if (!(value >= i->lo && value <= i->hi))
    throw std::invalid_argument(key + " must be in [" + number(i->lo) + ", " + number(i->hi) + "]" +
                                (*i->unit ? std::string(" ") + i->unit : "") + ", got " +
                                number(value));
  i->set(options, value);
}

void check_locate_options(const LocateOptions& o) {
  if (!(o.z_min < o.z_max))
    throw std::invalid_argument("z_min_m must be less than z_max_m, got " + number(o.z_min) +
                                " and " + number(o.z_max));
  if (o.align.blur % 2 == 0)
    throw std::invalid_argument("align_blur_px must be odd, got " + std::to_string(o.align.blur));
  // One plane view serves a template's four quarter turns.
  if (o.plane_view.turns % 4 != 0)
    throw std::invalid_argument("plane_view_turns must be a multiple of 4, got " +
                                std::to_string(o.plane_view.turns));
}

}  // namespace sg::locate
