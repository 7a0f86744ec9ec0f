// The emulated reflectorless EDM and the angle encoders: noise as the instrument's data sheet
// gives it (the IATS paper's TS16), taken as one standard deviation, Gaussian, independent
// per reading.
//   distance, static (EDM_SINGLE_SRANGE, TMC_DEF_DIST):   1 mm + 1.5 ppm
//   distance, tracking (EDM_CONT_REFLESS, TMC_RED_TRK_DIST, TMC_QuickDist): 3 mm + 1.5 ppm
//   angles: 0.3 mgon (4.7 urad) on Hz and on V
// A reflectorless measurement needs a surface between min_range and max_range on the line of
// sight; otherwise there is no distance.
#pragma once

#include <optional>
#include <random>

namespace sg::station_emu {

struct EdmSpec {
  double static_const_m = 1e-3, static_ppm = 1.5;
  double tracking_const_m = 3e-3, tracking_ppm = 1.5;
  double min_range_m = 1.0, max_range_m = 500.0;
  double angle_sigma_rad = 0.3e-3 * 3.14159265358979323846 / 200.0;  // 0.3 mgon
};

// Standard deviation of a distance d (m) in static or tracking mode.
double edm_sigma(const EdmSpec& spec, double d, bool tracking);

// A measured distance of a surface at true distance d (nullopt: nothing hit or out of range).
std::optional<double> edm_measure(const EdmSpec& spec, std::optional<double> d, bool tracking,
                                  std::mt19937_64& rng);

// An angle reading of a true angle (noise added, not wrapped).
double angle_reading(const EdmSpec& spec, double rad, std::mt19937_64& rng);

}  // namespace sg::station_emu
