// Typed GeoCOM calls of a robotic total station (Leica TPS1200, TS/TM30, TS16 families).
//
// Every call returns the instrument's return code with the values of the reply:
//   - GRC_OK, or a code whose values are valid (info/warning, e.g. TMC_ACCURACY_GUARANTEE):
//     returned as Answer<T>{rc, value}; check answer.rc to tell a warning from GRC_OK;
//   - an error code: throws ReturnCodeError ("AUT_MakePositioning: GRC_IVPARAM (2): invalid
//     parameter"); no value is returned.
// Values are checked before sending (finite, inside the range GeoCOM allows) and a bad one
// throws ParameterError without touching the line. A malformed reply (wrong count or type of
// values) throws StationError naming the call and the line.
#pragma once

#include <cstdint>
#include <string>

#include "station/geocom_calls.hpp"
#include "station/geocom_client.hpp"

namespace sg::station {

template <class T>
struct Answer {
  int rc = 0;  // GRC_OK or a code whose values are valid
  T value{};
};

struct SwVersion {
  int release = 0, version = 0, subversion = 0;
  std::string text() const;  // "R.V.S"
};

struct Angles {
  double hz = 0;  // rad, [0, 2 pi), clockwise
  double v = 0;   // rad, zenith angle [0, 2 pi) (> pi: face II)
};

// TMC_GetAngle1: angles with their accuracy and the compensator's inclinations.
struct FullAngles {
  double hz = 0, v = 0;
  double angle_accuracy = 0;  // rad
  int64_t angle_time = 0;     // instrument time of the angles (ms)
  double cross_incline = 0, length_incline = 0, incline_accuracy = 0;  // rad
  int64_t incline_time = 0;                                            // ms
  int face = 0;  // 0 = face I (normal), 1 = face II
};

struct PolarMeasurement {
  double hz = 0, v = 0;       // rad
  double slope_distance = 0;  // m; valid only when distance_valid
  bool distance_valid = false;
};

class TotalStation {
 public:
  explicit TotalStation(const std::string& port, const ClientOptions& options = {});

  int null_proc();
  Answer<std::string> instrument_name();
  Answer<int64_t> instrument_no();
  Answer<SwVersion> sw_version();

  Answer<Angles> get_angle5(InclineMode mode = InclineMode::automatic);
  Answer<FullAngles> get_angle1(InclineMode mode = InclineMode::automatic);

  // Turns the telescope to (hz, v), replying when it arrives. hz, v in [0, 2 pi).
  int make_positioning(double hz, double v, PositionMode pos = PositionMode::normal,
                       AtrMode atr = AtrMode::position);

  int start_controller(MotorMode mode = MotorMode::velocity);
  // Speeds of each axis, rad/s, |speed| <= kMaxVelocity (needs the velocity controller).
  int set_velocity(double hz_speed, double v_speed);
  int stop_controller(StopMode mode = StopMode::normal);

  int set_edm_mode(EdmMode mode);
  int do_measure(MeasureCommand command, InclineMode mode = InclineMode::automatic);
  // Angles and the last distance; waits up to wait_ms for a distance being measured.
  // TMC_ANGLE_OK (angles valid, no distance) returns with distance_valid = false.
  Answer<PolarMeasurement> get_simple_mea(unsigned wait_ms = 1000,
                                          InclineMode mode = InclineMode::automatic);
  // Starts reflector(less) tracking and returns angles and the first distance.
  Answer<PolarMeasurement> quick_dist();

  GeoComClient& client() { return client_; }

 private:
  Reply checked(const CallSpec& spec, const std::vector<std::string>& params,
                size_t values_expected);
  GeoComClient client_;
};

// The range checks the typed calls make before sending (exposed for the CLI and tests).
// Throw ParameterError naming the call, the value and the range.
void check_angle(const char* call, const char* what, double rad);
void check_speed(const char* call, const char* what, double rad_per_s);

}  // namespace sg::station
