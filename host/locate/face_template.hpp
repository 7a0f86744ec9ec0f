// The model's face image as the dense alignment samples it (align_face's ECC levels and
// alignment_covariance): at the pitch a homography shows the face with at its centre, its border
// margin left out. Internal to host/locate.
#pragma once

#include <opencv2/core.hpp>

#include "locate/workpiece_model.hpp"

namespace sg::locate {

struct FaceTemplate {
  cv::Mat image;                             // 8-bit, the resampled face inside the margin
  cv::Matx33d to_face = cv::Matx33d::eye();  // template pixel (u, v) -> face mm (x right, y up)
};

// Samples model.face_image at k x the image pixels per face millimetre that H (face mm -> image
// pixels) gives at the face centre, leaving out `margin` of its width and height at each side.
// False when that pitch is not finite, the face would be wider or higher than max_side_px at it
// (a degenerate homography can claim any pitch), or less than 12 px remain inside the margin.
// Where the face is sampled 2^L or more times smaller than model.face_image, it is halved L times
// first: from model.face_halvings when prepared, computed here otherwise (the same pixels).
bool sample_face_template(const WorkpieceModel& model, const cv::Matx33d& H, double k,
                          double margin, double max_side_px, FaceTemplate& out);

// Fills model.face_halvings: face_image halved while both sides stay at least 16 px (one-time
// set-up for a Locator).
void prepare_face_halvings(WorkpieceModel& model);

}  // namespace sg::locate
