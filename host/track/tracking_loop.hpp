// The tracking loop of an image-assisted total station (the IATS paper, sec. 3, at camera
// rate): keep the taught target on the crosshair and log its 3-D track.
//
// Per frame of the instrument's camera:
//   1. the frame (with the angles read at its exposure), the tracker's target centre, and the
//      angles to the target (CameraConfig: the exact model at the last distance, or eqs. 7-8);
//   2. the controller (PointingController, pointing_controller.hpp): the target's angular
//      velocity fed forward plus the remaining error over `time_constant_s`, bounded by
//      `max_speed` (MOT_SetVelocity), no overshoot on a step; an error beyond `jump_rad` is a
//      jump: stop, AUT_MakePositioning to the target, and restart the velocity controller;
//   3. when the target is centred (within `centred_px` across and `centred_v_px` in V), the
//      reflectorless distance: `distance_readings` readings (TMC_DoMeasure + TMC_GetSimpleMea
//      each) taken just before the exposure (when the frame before had the target centred),
//      reduced to it and to the tracked point on the face (`face`), and averaged
//      (RangeReducer, range_reduction.hpp);
//   4. a log row: the frame's time, the target's angles, the distance when there is one, and
//      x, y, z of eqs. 9-11.
// Until the first distance (the parallax of the eccentric camera needs one) the readings are
// taken whenever the target is found. Loss of the target: the motors stop (MOT_SetVelocity 0,
// 0), the tracker searches every frame whole until the target is back, then tracking resumes.
// A station or camera that fails (no reply, an error code) ends the loop: the motors are
// stopped if the instrument still answers, and the result says why.
#pragma once

#include <functional>
#include <string>

#include "station/camera_client.hpp"
#include "station/total_station.hpp"
#include "track/camera_config.hpp"
#include "track/range_reduction.hpp"
#include "track/tracker.hpp"

namespace sg::track {

struct LoopOptions {
  double duration_s = 10;      // wall-clock run time
  int max_frames = 0;          // 0: no limit
  double time_constant_s = 0;  // 0: twice the frame interval (PointingController)
  double max_speed = 0.5;      // rad/s (<= station::kMaxVelocity)
  double jump_rad = 0.03;      // a larger error is corrected by AUT_MakePositioning
  double alpha = 0.85, beta = 0.5;
  bool measure_distance = true;
  int distance_readings = 8;  // reflectorless readings averaged per point
  double centred_px = 2.0;    // |offset| across (Hz) for a distance, image pixels
  double centred_v_px = 2.0;  // |offset| in V for a distance, image pixels
  Face face = Face::plumb;    // the target's face, to reduce a range to the tracked point
};

struct LogRow {
  double t = 0;                // s, the frame's exposure (the instrument's clock)
  double hz = 0, v = 0;        // rad: the target's direction (the telescope's when not found)
  double s = 0;                // m, slope distance; NaN when none
  double x = 0, y = 0, z = 0;  // m, eqs. 9-11; NaN without a distance
  bool found = false;
};

struct LoopResult {
  int frames = 0, found = 0, lost_events = 0, jumps = 0, distances = 0;
  int readings = 0;  // reflectorless readings taken (distance_readings per attempt)
  double duration_s = 0, rate_hz = 0;  // frames per wall-clock second
  std::string error;                   // empty: ended normally
};

// Runs the loop until the duration or frame count is reached or the instrument fails.
// `row` gets every log row, `event` one line per event (lost, found again, jump, failure).
LoopResult run_tracking_loop(station::TotalStation& ts, station::CameraClient& camera,
                             Tracker& tracker, const CameraConfig& config,
                             const LoopOptions& options,
                             const std::function<void(const LogRow&)>& row,
                             const std::function<void(const std::string&)>& event = {});

// The CSV log: header "t,hz,v,s,x,y,z,found", one row per frame, empty fields for NaN.
std::string log_header();
std::string log_line(const LogRow& r);

}  // namespace sg::track
