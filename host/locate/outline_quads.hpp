// The first half of locate's outline candidates (stage 3d, OutlineOptions in locate_stages.hpp):
// quadrilaterals that may be the face's outline, from the image's straight edges, and a
// quadrilateral's corners refitted to edge pixels. Internal to host/locate.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "locate/locate_stages.hpp"

namespace sg::locate {

using Quad = std::vector<cv::Point2f>;

// Quadrilaterals (pixels of `smooth`, an 8-bit image blurred by OutlineOptions::blur_sigma; K its
// pinhole camera) from its line segments (LSD, pieces on one line joined) in four ways:
//   cycles    four segments meeting end to end;
//   U         three: the fourth side follows from K and the face's size (face_w x face_h, m),
//             either way round;
//   L         two meeting at a corner, their far ends the face's neighbouring corners: P3P with
//             the face's size (OutlineOptions::corner_quads);
//   contours  closed contours of the segments drawn, convex and four-sided.
// Unfiltered (any size, order and handedness), and possibly the same outline several times.
std::vector<Quad> outline_quads(const cv::Mat& smooth, const cv::Matx33d& K, double face_w,
                                double face_h, double min_side_px, const OutlineOptions& o);

// The corners as the crossings of the sides refitted to `edge` pixels (Huber line fit of those
// within `band` px of a side, between 12 % and 88 % of its length); a corner stays where one of
// its sides has too few edge pixels or it would move more than 2 x band.
Quad refine_outline(const Quad& quad, const std::vector<cv::Point>& edge, double band);

}  // namespace sg::locate
