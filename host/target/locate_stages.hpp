// The stages of `locate` (seed 000, 3.3 and 4.3), one function each, in pipeline order:
//
//   rectify_grey     raw pair -> rectified 8-bit grey pair
//   match_to_model   left features -> model (k-NN, Lowe's ratio test)
//   recognise        MSAC homographies face -> image, one per instance, with the region it bounds
//   stereo_in_region inlier keypoints -> right image: epipolar limits + ZNCC region matching
//   edge_centre      Canny, an open and a close, the mean of the edge points inside the region
//   estimate_pose    plane fit (face normal) + homography (in-plane rotation), refined by a
//                    stereo PnP (left and right reprojection of the model's metric points)
//
// Everything is in the RECTIFIED left camera frame (pinhole, no distortion) until Locator turns
// it into the left camera frame and the robot base frame.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <optional>
#include <vector>

#include "calib/stereo_calibration.hpp"
#include "features/extractor.hpp"
#include "stereo/region_match.hpp"
#include "target/workpiece_model.hpp"

namespace sg::target {

// The rectified rig: both rectified cameras share K = [f 0 cx; 0 f cy; 0 0 1]; the right one sits
// `baseline` metres along +x. R1 rotates left-camera coordinates into the rectified frame.
struct RectifiedCamera {
  double f = 0, cx = 0, cy = 0, baseline = 0;
  cv::Matx33d R1 = cv::Matx33d::eye();
  static RectifiedCamera from(const calib::StereoCalibration& calib);
  cv::Point2d project(const cv::Vec3d& X) const {
    return {f * X[0] / X[2] + cx, f * X[1] / X[2] + cy};
  }
};

// Remap tables of one camera (cv::initUndistortRectifyMap, fixed point).
struct RectifyMaps {
  cv::Mat map1, map2;
  static RectifyMaps from(const calib::StereoCalibration& calib, bool right_camera);
};
// Raw 8-bit BGR or grey image -> rectified CV_8UC1 (grey conversion first: a third of the remap).
cv::Mat rectify_grey(const RectifyMaps& maps, const cv::Mat& image);

struct RecogniseOptions {
  float ratio = 0.8f;           // Lowe's ratio test ...
  int knn = 6;                  // ... against the nearest of these k neighbours that lies
  double same_point_m = 0.003;  // farther than this from the best one on the face
  double ransac_px = 3.0;       // MSAC inlier threshold (px)
  int min_matches = 10;         // fewer ratio-test matches: no_match
  int min_inliers = 8;          // fewer homography inliers: too_few_inliers
  int max_instances = 4;        // instances searched for in one image
  double min_side_px = 12;      // smallest projected face side accepted
  double max_anisotropy = 4;    // longest / shortest projected side ratio accepted
  int window_px = 200;          // MSAC runs in windows of this side, half overlapping
};

// Image keypoint (queryIdx) -> model keypoint (trainIdx) matches passing the ratio test.
std::vector<cv::DMatch> match_to_model(const WorkpieceModel& model, const features::Features& image,
                                       int norm, const RecogniseOptions& options);

enum class Reason { none, no_match, too_few_inliers, ambiguous, out_of_depth_range };
const char* to_string(Reason r);

struct Detection {
  cv::Matx33d H = cv::Matx33d::eye();  // face coordinates (mm) -> rectified left pixels
  std::vector<cv::DMatch> inliers;     // of the matches given to recognise()
  std::vector<cv::Point2f> outline;    // the face corners in the image (WorkpieceModel order)
  cv::Rect region;                     // bounding box of the outline, clipped to the image
  double transfer_rms_px = 0;          // homography transfer error over the inliers
};

// MSAC homographies, one per instance: after each accepted instance, the matches inside its
// outline are removed and the rest searched again. When none is accepted, `why` says why.
std::vector<Detection> recognise(const WorkpieceModel& model, const features::Features& image,
                                 const std::vector<cv::DMatch>& matches, cv::Size image_size,
                                 const RecogniseOptions& options, Reason* why);

// A left point matched into the right image on the same row (rectified pixels).
struct StereoObservation {
  int model_index = -1;
  cv::Point2f left;
  double xr = 0, disparity_sigma = 0;
};

struct StereoCounts {
  int tried = 0, matched = 0, out_of_range = 0;
};

// Region matching (ZNCC along the row) of every inlier keypoint, the disparity search range set
// by the depth range [z_min, z_max] (epipolar limits); the disparity predicted by the homography's
// A spread sample of up to 16 points is searched over the whole range; the disparity plane fitted
// to it guides the search of the rest (+- RegionMatchOptions::search_radius), and matches more
// than 1.5 px off that plane are dropped.
std::vector<StereoObservation> stereo_in_region(const stereo::RegionMatcher& matcher,
                                                const features::Features& image,
                                                const Detection& detection,
                                                StereoCounts* counts = nullptr);

// Seed 000 sec. 3.3: Canny on the contrast-stretched region, an opening and a closing, then the
// mean of the edge points inside the outline. nullopt when fewer than 20 edge points remain.
std::optional<cv::Point2f> edge_centre(const cv::Mat& grey_left, const Detection& detection);

struct PoseEstimate {
  bool ok = false;
  cv::Affine3d T_rect_obj;     // object pose in the rectified left frame
  cv::Matx66d covariance;      // of (rotation vector, translation) perturbations
  double reprojection_px = 0;  // RMS left reprojection error (px) of the points used
  double plane_rms_m = 0;      // RMS distance of the triangulated points from their plane
  cv::Vec3d feature_centroid;  // mean of the triangulated points (rectified frame, m)
  int points = 0;              // stereo points used
};

// Needs >= 4 stereo observations spread over the face (else ok = false).
PoseEstimate estimate_pose(const WorkpieceModel& model, const Detection& detection,
                           const std::vector<StereoObservation>& stereo,
                           const std::vector<cv::Point2f>& left_points,
                           const std::vector<int>& left_model_index, const RectifiedCamera& cam);

}  // namespace sg::target
