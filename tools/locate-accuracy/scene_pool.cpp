#include "scene_pool.hpp"

#include <algorithm>
#include <random>

namespace sg::tools {

PoolScene draw_scene(Pool pool, uint64_t seed, bool lookalike, double min_distance,
                     double max_distance, const std::vector<std::string>& textures) {
  PoolScene p;
  p.lookalike = lookalike;
  p.options.min_distance = min_distance;
  p.options.max_distance = max_distance;
  if (pool == Pool::classic) {
    p.group = max_distance <= 0.8 ? "near" : "far_small";
  } else {
    // Its own generator: the scene generator's draws stay those of the seed.
    std::mt19937_64 g(seed ^ 0x5eedf00dull);
    auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); };
    // Consecutive seeds cycle through the textures: every texture in any textures.size() scenes.
    p.part.texture = textures[static_cast<size_t>(seed % textures.size())];
    (void)g();  // (the draw the texture once took: the other draws stay those of the seed)
    p.options.surface_textures.clear();  // table, background and clutter: every texture
    const double a = uni(0.040, 0.150), b = uni(0.040, std::min(0.150, a * 1.6));
    p.part.size = cv::Vec3d(std::max(a, b), std::min(a, b), uni(0.02, 0.05));
    p.distance = uni(min_distance, max_distance);
    p.options.min_distance = std::max(min_distance, p.distance - 0.05);
    p.options.max_distance = std::min(max_distance, p.distance + 0.05);
    p.options.min_table_distance = p.options.max_table_distance = 0;
    const double tilt = uni(30, 70);
    p.options.min_tilt_deg = p.options.max_tilt_deg = tilt;
    // The table's centre near the part's distance (its far side up the image reaches farther).
    const double d0 = p.distance * uni(0.85, 1.0);
    p.options.min_table_distance = p.options.max_table_distance = d0;
    p.options.noise_sigma = uni(0.5, 3.0);
    p.options.blur_sigma = uni(0.3, 1.2);
    p.options.occlude_workpieces = uni(0, 1) < 0.25;
    // Drawn last, so the draws above stay those they were before shadows and highlights came.
    p.options.cast_shadows = uni(0, 1) < 0.8;
    const double spec = uni(0, 1) < 0.7 ? uni(0.1, 0.5) : 0.0;
    p.options.min_specular = p.options.max_specular = spec;
    p.options.min_shininess = 10;
    p.options.max_shininess = 80;
    p.group = p.distance <= 0.8 && p.part.size[1] >= 0.060 ? "near" : "far_small";
  }
  p.options.workpieces = {p.part};
  if (lookalike) p.options.workpieces.push_back(p.part);
  return p;
}

}  // namespace sg::tools
