// Reflectorless distances of a tracked target, averaged and reduced to the frame's exposure
// (the tracking loop's distance step).
//
// The emulated TS16's reflectorless EDM has 1 mm + 1.5 ppm of noise along the line of sight,
// which is across the track when the target is seen side-on: one reading per point puts all of
// it into the lateral deviation. So a point takes several readings (TMC_DoMeasure +
// TMC_GetSimpleMea each) while the target is centred, and averages them. The readings come
// one after another while the telescope turns with the target, so each one belongs to a
// slightly different place along the track than the frame's exposure:
//
//   - the target's face is turned to the instrument, so a reading is the range of the face at
//     that moment, wherever on the face the laser falls (to second order);
//   - along the track that range is a function of where the target is, s(q), q the angular
//     position along the track (q = the principal direction of the recent angular motion,
//     Hz scaled by sin V);
//   - so a reading taken with the telescope at q_k is reduced to the exposure at q_e by the
//     track's own slope: s_k + (ds/dq) (q_e - q_k). Both q come from the angle encoders (the
//     reading's and the frame's), no clock is needed, and the slope is a property of the
//     track's shape, not of the speed: stops and reversals do not disturb it;
//   - the laser falls where the telescope points, the tracked point lies the frame's offset
//     (dHz, dV) beside it on the face. On a plumb face turned to the instrument (a target on a
//     trolley, seen from above or below) the range changes with that offset to first order in
//     dV: r = s sin(V) cos(dHz) / sin(V + dV), V the telescope's (Face::plumb). Face::sight
//     takes the face square to the line of sight (r = s cos |offset|), Face::any leaves the
//     range as read (then only a small offset keeps the error small).
//
// The slope is that of a least-squares parabola of s against q over the points of the last
// `window_s`, taken at the exposure, and shrunk towards 0 when the points span little angle
// (at a standstill, where q_e - q_k is ~0 too).
// Readings taken more than `max_turn_rad` away from the exposure along q (the loop stalled
// between them: the reduction would rest on the slope alone) and readings that disagree with
// the others' median by more than `outlier_m` (the laser off the face: the ground or the
// background) are dropped.
//
//   RangeReducer red;
//   red.add_point(t, hz_target, v_target, s);          // every point logged
//   auto r = red.reduce(readings, hz_exposure, v_exposure, t);   // the next point's range
#pragma once

#include <deque>
#include <optional>
#include <vector>

namespace sg::track {

struct RangeReading {
  double hz = 0, v = 0;  // rad: the line of sight when the distance was read
  double s = 0;          // m
};

enum class Face { plumb, sight, any };

struct RangeOptions {
  Face face = Face::plumb;
  int min_readings = 2;        // fewer agreeing readings: no distance for this point
  double outlier_m = 0.01;     // farther from the readings' median: dropped
  double window_s = 2.0;       // points that estimate the slope
  double shrink_rad = 3e-4;    // angular spread below which the slope is shrunk towards 0
  double max_turn_rad = 3e-3;  // farther from the exposure along the track: dropped
};

struct ReducedRange {
  double s = 0;      // m, the mean of the reduced readings
  int used = 0;      // readings averaged
  int dropped = 0;   // too far from the exposure, or outliers
  double slope = 0;  // m/rad, ds/dq
  double sigma = 0;  // m, standard deviation of the mean from the readings' scatter (0 if 1)
};

class RangeReducer {
 public:
  explicit RangeReducer(const RangeOptions& options = {}) : o_(options) {}

  // A point of the track: the target's angles (hz unwrapped by the caller) and range at t.
  void add_point(double t, double hz, double v, double s);
  // The readings reduced to the exposure at telescope angles (hz_e, v_e), t the exposure's
  // time (for the slope's window), and to the tracked point at (dhz, dv) from the line of
  // sight. nullopt when fewer than min_readings agree.
  std::optional<ReducedRange> reduce(const std::vector<RangeReading>& readings, double hz_e,
                                     double v_e, double t, double dhz = 0, double dv = 0);
  // ds/dq at the target's angles (hz, v) and the unit direction of q in (Hz sin V, V), from
  // the points before t.
  double slope(double t, double hz, double v, double& dir_h, double& dir_v);
  void reset() { pts_.clear(); }

 private:
  struct Point {
    double t, a, b, s;  // a = hz sin v, b = v
    double hz;          // as given (unwrapped)
  };
  RangeOptions o_;
  std::deque<Point> pts_;
};

}  // namespace sg::track
