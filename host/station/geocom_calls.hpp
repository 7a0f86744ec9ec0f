// The GeoCOM procedures this client uses: name, RPC number, reply timeout, and the enums of
// their parameters (values as in Leica's GeoCOM reference). Angles are radians, Hz clockwise
// seen from above, V the zenith angle; distances metres; speeds rad/s.
#pragma once

#include "station/geocom_client.hpp"

namespace sg::station {

namespace calls {
// Timeouts cover the instrument's work plus two ~100-byte lines at 19200 baud (~100 ms).
inline constexpr CallSpec kNullProc{"COM_NullProc", 0, 1000};
inline constexpr CallSpec kGetSWVersion{"COM_GetSWVersion", 110, 1000};
inline constexpr CallSpec kGetInstrumentNo{"CSV_GetInstrumentNo", 5003, 1000};
inline constexpr CallSpec kGetInstrumentName{"CSV_GetInstrumentName", 5004, 1000};
inline constexpr CallSpec kGetAngle1{"TMC_GetAngle1", 2003, 1000};
inline constexpr CallSpec kGetAngle5{"TMC_GetAngle5", 2107, 1000};
inline constexpr CallSpec kDoMeasure{"TMC_DoMeasure", 2008, 1000};
inline constexpr CallSpec kSetEdmMode{"TMC_SetEdmMode", 2020, 1000};
// + the requested WaitTime (the instrument waits up to that long for a distance).
inline constexpr CallSpec kGetSimpleMea{"TMC_GetSimpleMea", 2108, 2000};
// Starts a tracking measurement and waits for its first distance (~0.1-1 s on a TS16).
inline constexpr CallSpec kQuickDist{"TMC_QuickDist", 2117, 5000};
// Replies when the telescope arrives: up to half a turn on each axis, ~2-5 s on a TS16.
inline constexpr CallSpec kMakePositioning{"AUT_MakePositioning", 9027, 30000};
inline constexpr CallSpec kStartController{"MOT_StartController", 6001, 1000};
// Replies once the axes stand still (a normal stop decelerates first).
inline constexpr CallSpec kStopController{"MOT_StopController", 6002, 3000};
inline constexpr CallSpec kSetVelocity{"MOT_SetVelocity", 6004, 1000};
}  // namespace calls

// TMC_INCLINE_PRG: how the compensator's inclination enters the angles.
enum class InclineMode { measure = 0, automatic = 1, plane = 2 };
// AUT_POSMODE and AUT_ATRMODE of AUT_MakePositioning.
enum class PositionMode { normal = 0, precise = 1 };
enum class AtrMode { position = 0, target = 1 };
// MOT_MODE of MOT_StartController; this client uses velocity (MOT_OCONST).
enum class MotorMode { posit = 0, velocity = 1, manupos = 2, lock = 3, brake = 4, terminate = 7 };
// MOT_STOPMODE of MOT_StopController.
enum class StopMode { normal = 0, shutdown = 1 };
// EDM_MODE of TMC_SetEdmMode (TPS1200 and later numbering).
enum class EdmMode {
  not_used = 0,
  single_tape = 1,
  single_standard = 2,
  single_fast = 3,
  single_lrange = 4,
  single_reflectorless = 5,  // EDM_SINGLE_SRANGE: reflectorless, static
  cont_standard = 6,
  cont_dynamic = 7,
  cont_reflectorless = 8,  // EDM_CONT_REFLESS: reflectorless tracking
  cont_fast = 9,
  average_ir = 10,
  average_reflectorless = 11,  // EDM_AVERAGE_SR
  average_lr = 12,
  precise_ir = 13,
  precise_tape = 14,
};
// TMC_MEASURE_PRG of TMC_DoMeasure.
enum class MeasureCommand {
  stop = 0,
  def_dist = 1,  // one distance measurement in the EDM mode set
  clear = 3,
  signal = 4,
  do_measure = 6,
  rtrk_dist = 8,
  red_trk_dist = 10,  // reflectorless tracking
  frequency = 11,
};

// MOT_SetVelocity's limit on each axis (GeoCOM reference): |speed| <= 0.79 rad/s.
inline constexpr double kMaxVelocity = 0.79;

}  // namespace sg::station
