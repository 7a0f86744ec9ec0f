#include "edm_model.hpp"

namespace sg::station_emu {

double edm_sigma(const EdmSpec& s, double d, bool tracking) {
  return tracking ? s.tracking_const_m + s.tracking_ppm * 1e-6 * d
                  : s.static_const_m + s.static_ppm * 1e-6 * d;
}

std::optional<double> edm_measure(const EdmSpec& s, std::optional<double> d, bool tracking,
                                  std::mt19937_64& rng) {
  if (!d || *d < s.min_range_m || *d > s.max_range_m) return std::nullopt;
  std::normal_distribution<double> n(0.0, edm_sigma(s, *d, tracking));
  return *d + n(rng);
}

double angle_reading(const EdmSpec& s, double rad, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, s.angle_sigma_rad);
  return rad + n(rng);
}

}  // namespace sg::station_emu
