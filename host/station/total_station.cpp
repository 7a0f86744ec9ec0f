#include "station/total_station.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "station/geocom_fields.hpp"
#include "station/return_codes.hpp"
#include "station/station_error.hpp"

namespace sg::station {
namespace {

std::string num(double v) {
  return format_double_field(v);
}
std::string num(int64_t v) {
  return format_integer_field(v);
}
template <class E>
std::string num_enum(E e) {
  return format_integer_field(int64_t(e));
}

[[noreturn]] void malformed(const CallSpec& spec, const Reply& r, const std::string& what) {
  throw StationError(std::string(spec.name) + ": malformed reply '" +
                     format_reply(r).substr(0, format_reply(r).size() - 2) + "': " + what);
}

double get_double(const CallSpec& spec, const Reply& r, size_t i, const char* what) {
  const auto v = reply_double(r, i);
  if (!v) malformed(spec, r, std::string(what) + " is not a number");
  return *v;
}
int64_t get_integer(const CallSpec& spec, const Reply& r, size_t i, const char* what) {
  const auto v = reply_integer(r, i);
  if (!v) malformed(spec, r, std::string(what) + " is not an integer");
  return *v;
}

}  // namespace

std::string SwVersion::text() const {
  return std::to_string(release) + "." + std::to_string(version) + "." + std::to_string(subversion);
}

void check_angle(const char* call, const char* what, double rad) {
  if (!std::isfinite(rad) || rad < 0 || rad >= 2 * std::numbers::pi) {
    char b[200];
    std::snprintf(b, sizeof b, "%s: %s %.6g rad outside [0, 2 pi) rad, not sent", call, what, rad);
    throw ParameterError(b);
  }
}

void check_speed(const char* call, const char* what, double rad_per_s) {
  if (!std::isfinite(rad_per_s) || std::fabs(rad_per_s) > kMaxVelocity) {
    char b[200];
    std::snprintf(b, sizeof b, "%s: %s %.6g rad/s outside [-%.2f, %.2f] rad/s, not sent", call,
                  what, rad_per_s, kMaxVelocity, kMaxVelocity);
    throw ParameterError(b);
  }
}

TotalStation::TotalStation(const std::string& port, const ClientOptions& options)
    : client_(port, options) {}

Reply TotalStation::checked(const CallSpec& spec, const std::vector<std::string>& params,
                            size_t values_expected) {
  const Reply r = client_.call(spec, params);
  if (r.com_rc != 0) throw ReturnCodeError(spec.name, r.com_rc);
  if (!values_valid(r.rc)) throw ReturnCodeError(spec.name, r.rc);
  if (r.values.size() != values_expected)
    malformed(spec, r,
              "expected " + std::to_string(values_expected) +
                  " values after the return code, got " + std::to_string(r.values.size()));
  return r;
}

int TotalStation::null_proc() {
  return checked(calls::kNullProc, {}, 0).rc;
}

Answer<std::string> TotalStation::instrument_name() {
  const auto& s = calls::kGetInstrumentName;
  const Reply r = checked(s, {}, 1);
  const auto name = reply_string(r, 0);
  if (!name) malformed(s, r, "the name is not a quoted string");
  return {r.rc, *name};
}

Answer<int64_t> TotalStation::instrument_no() {
  const auto& s = calls::kGetInstrumentNo;
  const Reply r = checked(s, {}, 1);
  return {r.rc, get_integer(s, r, 0, "the serial number")};
}

Answer<SwVersion> TotalStation::sw_version() {
  const auto& s = calls::kGetSWVersion;
  const Reply r = checked(s, {}, 3);
  return {r.rc,
          {int(get_integer(s, r, 0, "the release")), int(get_integer(s, r, 1, "the version")),
           int(get_integer(s, r, 2, "the subversion"))}};
}

Answer<Angles> TotalStation::get_angle5(InclineMode mode) {
  const auto& s = calls::kGetAngle5;
  const Reply r = checked(s, {num_enum(mode)}, 2);
  return {r.rc, {get_double(s, r, 0, "Hz"), get_double(s, r, 1, "V")}};
}

Answer<FullAngles> TotalStation::get_angle1(InclineMode mode) {
  const auto& s = calls::kGetAngle1;
  const Reply r = checked(s, {num_enum(mode)}, 9);
  FullAngles a;
  a.hz = get_double(s, r, 0, "Hz");
  a.v = get_double(s, r, 1, "V");
  a.angle_accuracy = get_double(s, r, 2, "AngleAccuracy");
  a.angle_time = get_integer(s, r, 3, "AngleTime");
  a.cross_incline = get_double(s, r, 4, "CrossIncline");
  a.length_incline = get_double(s, r, 5, "LengthIncline");
  a.incline_accuracy = get_double(s, r, 6, "AccuracyIncline");
  a.incline_time = get_integer(s, r, 7, "InclineTime");
  a.face = int(get_integer(s, r, 8, "FaceDef"));
  return {r.rc, a};
}

int TotalStation::make_positioning(double hz, double v, PositionMode pos, AtrMode atr) {
  const auto& s = calls::kMakePositioning;
  check_angle(s.name, "Hz", hz);
  check_angle(s.name, "V", v);
  return checked(s, {num(hz), num(v), num_enum(pos), num_enum(atr), "0"}, 0).rc;
}

int TotalStation::start_controller(MotorMode mode) {
  return checked(calls::kStartController, {num_enum(mode)}, 0).rc;
}

int TotalStation::set_velocity(double hz_speed, double v_speed) {
  const auto& s = calls::kSetVelocity;
  check_speed(s.name, "Hz speed", hz_speed);
  check_speed(s.name, "V speed", v_speed);
  return checked(s, {num(hz_speed), num(v_speed)}, 0).rc;
}

int TotalStation::stop_controller(StopMode mode) {
  return checked(calls::kStopController, {num_enum(mode)}, 0).rc;
}

int TotalStation::set_edm_mode(EdmMode mode) {
  return checked(calls::kSetEdmMode, {num_enum(mode)}, 0).rc;
}

int TotalStation::do_measure(MeasureCommand command, InclineMode mode) {
  return checked(calls::kDoMeasure, {num_enum(command), num_enum(mode)}, 0).rc;
}

namespace {
bool distance_in(int rc) {
  // The TMC_ANGLE_* codes: angles valid, no distance.
  return rc != grc::kTmcAngleOk && rc != grc::kTmcAngleNotFullCorr &&
         rc != grc::kTmcAngleNoAccGuaranty;
}
}  // namespace

Answer<PolarMeasurement> TotalStation::get_simple_mea(unsigned wait_ms, InclineMode mode) {
  CallSpec s = calls::kGetSimpleMea;
  if (wait_ms > 60000)
    throw ParameterError("TMC_GetSimpleMea: WaitTime " + std::to_string(wait_ms) +
                         " ms above 60000 ms, not sent");
  s.timeout_ms += wait_ms;
  const Reply r = checked(s, {num(int64_t(wait_ms)), num_enum(mode)}, 3);
  PolarMeasurement m{get_double(s, r, 0, "Hz"), get_double(s, r, 1, "V"),
                     get_double(s, r, 2, "SlopeDistance"), distance_in(r.rc)};
  return {r.rc, m};
}

Answer<PolarMeasurement> TotalStation::quick_dist() {
  const auto& s = calls::kQuickDist;
  const Reply r = checked(s, {}, 3);
  PolarMeasurement m{get_double(s, r, 0, "Hz"), get_double(s, r, 1, "V"),
                     get_double(s, r, 2, "SlopeDistance"), distance_in(r.rc)};
  return {r.rc, m};
}

}  // namespace sg::station
