// The scenes of the locate accuracy benchmark. `classic`: the fixed part (90 x 60 mm, baboon) at
// the given distances, the generator's defaults (the pool of the figures before issue 15).
// `varied`: per scene, drawn from its seed: the face texture (consecutive seeds cycle through
// every texture of the set; table, background and clutter from all of them too), face sides
// 40-150 mm, the part's distance within the given range, table tilt 30-70 deg, noise
// 0.5-3 grey levels, blur 0.3-1.2 px, clutter allowed in front of the part in 1 scene of 4,
// shadows cast by the objects in 4 of 5, a highlight (Blinn-Phong, strength 0.1-0.5, exponent
// 10-80) on the objects in 7 of 10; every
// `two_every`-th scene holds a look-alike (a second box with the same face).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/scene_generator.hpp"

namespace sg::tools {

enum class Pool { classic, varied };

struct PoolScene {
  sim::SceneOptions options;
  sim::WorkpieceSpec part;
  double distance = 0;  // drawn distance of the part (m); 0 for the classic pool
  bool lookalike = false;
  // The target groups: "near" (<= 0.8 m and both face sides >= 60 mm), else "far_small".
  std::string group;
};

PoolScene draw_scene(Pool pool, uint64_t seed, bool lookalike, double min_distance,
                     double max_distance, const std::vector<std::string>& textures);

}  // namespace sg::tools
