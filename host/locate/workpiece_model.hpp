// The workpiece model: what `locate` recognises and how it turns a detection into a grasp.
//
// A model is built from one or more fronto-parallel reference views of the workpiece's face, each
// with a crop (or a mask whose bounding box is the face) and the face's metric size. It stores the
// keypoints and descriptors of the face (SURF_FREAK by default, any detector/descriptor pair), the
// metric position of every keypoint on the face, the face outline, and the grasp frame.
//
// Object frame: origin at the centre of the solid, z the face's outward normal (towards the
// viewer of the reference view), x along the reference image's columns, y = z cross x (up in the
// reference view). The face is the plane z = +thickness/2; thickness 0 puts the origin on the
// face. For the simulator's boxes this is exactly the box frame with the top face as the face.
//
// Stored as YAML through cv::FileStorage:
//   format ("stereograsp-workpiece-1"), name, detector, descriptor, face_width, face_height,
//   thickness, T_obj_grasp (4x4), keypoints (Nx7: x y size angle response octave class_id in
//   reference-image pixels of the view they came from), descriptors (N rows), object_points (Nx3,
//   metres, object frame), views (count), and two optional keys: keypoint_frames (Nx3: centre
//   offset x y in units of the keypoint's size and in its rotated frame, size in face mm; derived
//   when absent) and face_image (the first view's face, grey, at most 320 px on its long side;
//   without it locate skips the dense alignment and keeps the feature-based pose).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <string>
#include <vector>

#include "features/extractor.hpp"

namespace sg::locate {

struct ReferenceView {
  cv::Mat image;  // 8-bit grey or BGR, fronto-parallel view of the face
  cv::Rect crop;  // the face inside the image; empty: the bounding box of `mask`, else all
  cv::Mat mask;   // optional 8-bit mask (non-zero = face); keypoints outside it are dropped
};

// Extractor settings of models and locate: a lower SURF threshold than the features module's
// default (15 instead of 40), as a workpiece covers only a small part of the image.
features::ExtractorOptions locate_extractor_options();

struct ModelSpec {
  std::string name = "workpiece";
  double face_width = 0;   // metres, along the crop's columns
  double face_height = 0;  // metres, along the crop's rows
  double thickness = 0;    // metres, extent of the solid behind the face
  cv::Affine3d T_obj_grasp = cv::Affine3d::Identity();  // grasp frame in the object frame
  features::Detector detector = features::Detector::surf;
  features::Descriptor descriptor = features::Descriptor::freak;
  features::ExtractorOptions extractor = locate_extractor_options();  // for the reference views
  // Simulated views (affine view synthesis): each reference view is also warped as seen from
  // every tilt (deg, away from the face normal) in `tilts_deg`, in directions_at_tilt() directions
  // over 180 deg, so the model holds the face's keypoints as an oblique camera sees them.
  // A table tilted 30-70 deg seen across a 60 deg field shows faces up to about 75 deg: the
  // 70 deg views hold what a steep camera sees (before, 35/55 only: faces at 60-67 deg gave 1-5
  // correct nearest neighbours of 90-140 keypoints). `scales` adds each view resampled smaller:
  // a far, blurred face keeps only the coarse keypoints, which a sharp reference view lacks.
  // Tuning seeds 7200-7247 and 7400-7495: 54/171 parts with {35, 55} x {1}, 62 with 70 deg
  // added, 66 with the scales as well (BENCHMARKS.md, "Model views").
  std::vector<double> tilts_deg{35.0, 55.0, 70.0};
  int tilt_directions = 4;
  std::vector<double> scales{1.0, 0.6, 0.36};  // each view and its tilted copies, resampled
};

struct WorkpieceModel {
  std::string name;
  features::Detector detector = features::Detector::surf;
  features::Descriptor descriptor = features::Descriptor::freak;
  double face_width = 0, face_height = 0, thickness = 0;
  cv::Affine3d T_obj_grasp = cv::Affine3d::Identity();
  std::vector<cv::KeyPoint> keypoints;     // in the reference view they came from
  cv::Mat descriptors;                     // one row per keypoint
  std::vector<cv::Point3f> object_points;  // metric position of each keypoint (object frame)
  // Where the face centre lies as seen from each keypoint, in the keypoint's own frame (rotated
  // by its angle, in units of its size), and the keypoint's size in face millimetres: one match
  // then predicts the face's centre, scale and rotation in an image (Hough voting).
  std::vector<cv::Point2f> centre_offsets;
  std::vector<float> size_mm;
  cv::Mat face_image;  // CV_8UC1, the face fronto-parallel (columns along x, rows along -y)
  // Derived, not saved: face_image halved 1, 2, ... times by 2 x 2 averaging (the Locator
  // prepares them once; without them the dense alignment computes them where it needs them).
  std::vector<cv::Mat> face_halvings;
  int views = 0;
  // The simulated views the model was built with (ModelSpec::tilts_deg and scales); an older
  // file does not say (views_known false).
  bool views_known = false;
  std::vector<double> view_tilts_deg, view_scales;

  // The face's four corners in the object frame (x-, y+), (x+, y+), (x+, y-), (x-, y-): the
  // top-left, top-right, bottom-right and bottom-left of the reference view.
  std::vector<cv::Point3f> face_corners() const;
  // Face coordinates (x, y) of every object point, the plane the homography is fitted to.
  std::vector<cv::Point2f> face_points() const;
  int size() const { return static_cast<int>(keypoints.size()); }
};

// The directions a simulated tilt is seen from: `base` up to 60 deg, more beyond, where a view's
// compression (cos tilt) makes the descriptors sensitive to the direction (about base / (2 cos
// tilt), as affine view synthesis samples the longitude; 65 deg: 5, 72 deg: 7 for base 4).
int directions_at_tilt(int base, double tilt_deg);

// Builds a model. Throws std::invalid_argument (one line naming the view and the problem) for a
// non-positive size, an empty image or crop, or a model with fewer than 8 keypoints.
WorkpieceModel build_model(const std::vector<ReferenceView>& views, const ModelSpec& spec);

// YAML round trip. load_model throws std::runtime_error naming the file and the bad key.
void save_model(const std::string& path, const WorkpieceModel& model);
WorkpieceModel load_model(const std::string& path);

}  // namespace sg::locate
