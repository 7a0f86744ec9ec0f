// Workpiece models of the simulator's parts, built without any external file: the simulator
// renders the part's top face fronto-parallel (no distortion, flat light, no noise) and that view
// is the model's reference view. Used by the demo, the tests and the accuracy benchmark.
#pragma once

#include <memory>

#include "locate/workpiece_model.hpp"
#include "sim/scene_generator.hpp"
#include "sim/textures.hpp"

namespace sg::sim {

// The top face (z+ of the part) seen from above at `px_per_m` pixels per metre: column c is
// object x = (c + 0.5) / px_per_m - width / 2, row r is object y = height / 2 - (r + 0.5) /
// px_per_m. A cylinder's view carries a disc mask.
locate::ReferenceView render_reference_view(std::shared_ptr<const sim::TextureSet> textures,
                                            const sim::WorkpieceSpec& part, double px_per_m = 1500);

// Face size and thickness of the part, SURF_FREAK, the grasp frame given.
locate::ModelSpec sim_model_spec(const sim::WorkpieceSpec& part,
                                 const cv::Affine3d& T_obj_grasp = cv::Affine3d::Identity());

// The two together: one reference view at `px_per_m`.
locate::WorkpieceModel build_sim_model(std::shared_ptr<const sim::TextureSet> textures,
                                       const sim::WorkpieceSpec& part,
                                       const locate::ModelSpec& spec, double px_per_m = 1500);

}  // namespace sg::sim
