// A reference view from a photograph of the face taken at an angle: the face's four corners
// clicked in the photo are mapped by a homography onto a fronto-parallel view of the face's
// metric size (what `stereograsp model create --corners` does before building the model).
#pragma once

#include <opencv2/core.hpp>

#include <array>

#include "locate/workpiece_model.hpp"

namespace sg::locate {

// `corners`: the face's corners in the photo's pixels (pixel centres at integers), in
// WorkpieceModel::face_corners order: top-left, top-right, bottom-right, bottom-left of the
// face as the model sees it (x along the columns, y up). The view's resolution follows the
// photo: its px per metre is the longest corner-to-corner edge over the face side it spans.
// Throws std::invalid_argument (what is wrong, with the corners) for an empty photo, a
// non-positive size, corners outside the photo, a quad that is not convex and clockwise in the
// image, or a view smaller than 16 px.
ReferenceView rectified_view(const cv::Mat& photo, const std::array<cv::Point2f, 4>& corners,
                             double face_width, double face_height);

}  // namespace sg::locate
