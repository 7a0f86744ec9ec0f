// Workpiece models the way a user makes them: the part alone on the scene's table, photographed
// at an angle under the scene's light (with its shadows, highlight, noise and blur) by a
// hand-held camera with mild lens distortion; its face's four corners taken where they project
// (as a user clicks them) and the model built through locate::rectified_view and
// locate::build_model, the path of `stereograsp model create --corners`. Never the renderer's
// texture as such: the model sees the face as a camera did.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <array>
#include <cstdint>
#include <memory>

#include "locate/workpiece_model.hpp"
#include "sim/scene.hpp"
#include "sim/scene_generator.hpp"
#include "sim/textures.hpp"

namespace sg::sim {

struct PhotoOptions {
  double min_tilt_deg = 20, max_tilt_deg = 35;  // the camera's angle from the face normal
  double face_fraction = 0.6;                   // the face's long side over the photo's width
};

struct FacePhoto {
  cv::Mat image;                       // 640 x 480 BGR, raw (distorted) photo
  std::array<cv::Point2f, 4> corners;  // the top face's corners, WorkpieceModel::face_corners order
  double tilt_deg = 0;                 // the camera's angle from the face normal
};

// The box `part` photographed under `scene`'s light (direction relative to its table), on its
// table texture, with its noise and blur; tilt, azimuth and roll drawn from `seed`. Throws
// std::invalid_argument for a cylinder (its face has no corners).
FacePhoto photograph_face(std::shared_ptr<const TextureSet> textures, const WorkpieceSpec& part,
                          const SimScene& scene, uint64_t seed, const PhotoOptions& options = {});

// That photo rectified from its corners (locate::rectified_view): the model's reference view.
locate::ReferenceView photo_reference_view(std::shared_ptr<const TextureSet> textures,
                                           const WorkpieceSpec& part, const SimScene& scene,
                                           uint64_t seed, const PhotoOptions& options = {});

// The model from that view: locate::build_model with `spec`.
locate::WorkpieceModel build_photo_model(std::shared_ptr<const TextureSet> textures,
                                         const WorkpieceSpec& part, const SimScene& scene,
                                         const locate::ModelSpec& spec, uint64_t seed,
                                         const PhotoOptions& options = {});

}  // namespace sg::sim
