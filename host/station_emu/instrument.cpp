#include "instrument.hpp"

#include <cmath>
#include <numbers>

#include "station/geocom_fields.hpp"
#include "station/return_codes.hpp"

namespace sg::station_emu {

namespace grc = station::grc;
using station::format_double_field;
using station::format_integer_field;
using station::Reply;
using station::Request;

namespace {
constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kMaxVelocity = 0.79;
constexpr double kPositioningTimeout = 20.0;  // s, then AUT_TIMEOUT

bool is_reflectorless(int mode) {
  return mode == 5 || mode == 8 || mode == 11;
}
}  // namespace

Instrument::Instrument(const EmuScene& scene, uint64_t seed)
    : scene_(scene),
      rng_(seed),
      hz_(scene.config().start_hz, scene.config().motors),
      v_(scene.config().start_v, scene.config().motors) {}

void Instrument::inject(int rpc, const Injection& inj) {
  inject_[rpc] = inj;
}

Reply Instrument::ok(std::vector<std::string> values) const {
  return Reply{0, trid_, grc::kOk, std::move(values)};
}

Reply Instrument::rc(int code) const {
  return Reply{0, trid_, code, {}};
}

void Instrument::measure_distance(bool tracking) {
  if (!is_reflectorless(edm_mode_)) {
    dist_state_ = Dist::failed;  // prism modes: no reflector in the emulated scene
    return;
  }
  const auto d =
      edm_measure(scene_.config().edm, scene_.distance_along(hz(), v(), t_), tracking, rng_);
  dist_state_ = d ? Dist::measured : Dist::failed;
  last_distance_ = d ? *d : 0.0;
}

std::optional<std::string> Instrument::on_line(const std::string& line, double t) {
  step(t);
  const auto rq = station::parse_request(line);
  if (!rq) return station::format_reply(Reply{0, 0, grc::kIvParam, {}});
  trid_ = rq->trid.value_or(0);
  Reply r = dispatch(*rq);
  if (auto it = inject_.find(rq->rpc); it != inject_.end() && it->second.count != 0) {
    if (it->second.count > 0) --it->second.count;
    r.rc = it->second.rc;
    if (!station::values_valid(r.rc)) r.values.clear();
    if (pending_) {
      // An injected answer replaces the wait: reply now, leave the motion running.
      pending_.reset();
      r.values.clear();
    }
    return station::format_reply(r);
  }
  if (pending_) {
    pending_->reply = r;
    return std::nullopt;
  }
  return station::format_reply(r);
}

std::optional<std::string> Instrument::step(double t) {
  if (t > t_) {
    hz_.step(t - t_);
    v_.step(t - t_);
    t_ = t;
  }
  if (!pending_) return std::nullopt;
  Reply r = pending_->reply;
  if (pending_->wait == Wait::positioned) {
    if (hz_.arrived() && v_.arrived()) {
      r.rc = pending_->atr_target ? grc::kAutNoTarget : grc::kOk;
    } else if (t_ > pending_->deadline) {
      hz_.hold();
      v_.hold();
      r.rc = grc::kAutTimeout;
    } else {
      return std::nullopt;
    }
  } else if (pending_->wait == Wait::stopped) {
    if (!(hz_.at_rest() && v_.at_rest())) return std::nullopt;
    r.rc = grc::kOk;
  }
  pending_.reset();
  return station::format_reply(r);
}

Reply Instrument::dispatch(const Request& rq) {
  const Params& p = rq.params;
  auto integer = [&](size_t i) { return station::parse_integer_field(p[i]); };
  auto real = [&](size_t i) { return station::parse_double_field(p[i]); };
  auto inclination_ok = [&](size_t i) {
    const auto m = integer(i);
    return m && *m >= 0 && *m <= 2;
  };
  auto angles = [&]() {
    const EdmSpec& e = scene_.config().edm;
    return std::pair{wrap_2pi(angle_reading(e, hz(), rng_)), wrap_2pi(angle_reading(e, v(), rng_))};
  };
  auto polar_reply = [&]() {
    const auto [h, vv] = angles();
    const bool have = dist_state_ == Dist::measured;
    Reply r = ok({format_double_field(h), format_double_field(vv),
                  format_double_field(have ? last_distance_ : 0.0)});
    if (!have) r.rc = grc::kTmcAngleOk;  // angles valid, no distance
    return r;
  };
  const EmuConfig& cfg = scene_.config();

  switch (rq.rpc) {
    case 0:  // COM_NullProc
      return p.empty() ? ok() : rc(grc::kIvParam);
    case 110:  // COM_GetSWVersion
      if (!p.empty()) return rc(grc::kIvParam);
      return ok({format_integer_field(cfg.identity.release),
                 format_integer_field(cfg.identity.version),
                 format_integer_field(cfg.identity.subversion)});
    case 5003:  // CSV_GetInstrumentNo
      return p.empty() ? ok({format_integer_field(cfg.identity.serial)}) : rc(grc::kIvParam);
    case 5004:  // CSV_GetInstrumentName
      return p.empty() ? ok({station::format_string_field(cfg.identity.name)}) : rc(grc::kIvParam);
    case 2107: {  // TMC_GetAngle5: Mode -> Hz, V
      if (p.size() != 1 || !inclination_ok(0)) return rc(grc::kIvParam);
      const auto [h, vv] = angles();
      return ok({format_double_field(h), format_double_field(vv)});
    }
    case 2003: {  // TMC_GetAngle1: Mode -> Hz, V, accuracy, time, incl. x 2, acc., time, face
      if (p.size() != 1 || !inclination_ok(0)) return rc(grc::kIvParam);
      const auto [h, vv] = angles();
      const int64_t ms = int64_t(t_ * 1000.0);
      return ok({format_double_field(h), format_double_field(vv),
                 format_double_field(cfg.edm.angle_sigma_rad), format_integer_field(ms),
                 format_double_field(0.0), format_double_field(0.0),
                 format_double_field(cfg.edm.angle_sigma_rad), format_integer_field(ms),
                 format_integer_field(vv < std::numbers::pi ? 0 : 1)});
    }
    case 9027: {  // AUT_MakePositioning: Hz, V, PosMode, ATRMode, bDummy
      if (p.size() != 5) return rc(grc::kIvParam);
      const auto h = real(0), vv = real(1);
      const auto pm = integer(2), atr = integer(3), dummy = integer(4);
      if (!h || !vv || !pm || !atr || !dummy) return rc(grc::kIvParam);
      if (*h < 0 || *h >= kTwoPi || *vv < 0 || *vv >= kTwoPi) return rc(grc::kIvParam);
      if ((*pm != 0 && *pm != 1) || (*atr != 0 && *atr != 1) || *dummy != 0)
        return rc(grc::kIvParam);
      if (velocity_controller_) return rc(grc::kMotBusy);
      hz_.position_to(*h);
      v_.position_to(*vv);
      pending_ = Pending{Wait::positioned, {}, t_ + kPositioningTimeout, *atr == 1};
      return ok();
    }
    case 6001: {  // MOT_StartController: ControlMode
      if (p.size() != 1) return rc(grc::kIvParam);
      const auto m = integer(0);
      if (!m || !(*m == 0 || *m == 1 || *m == 2 || *m == 3 || *m == 4 || *m == 7))
        return rc(grc::kIvParam);
      if (velocity_controller_) return rc(grc::kMotNotConfig);
      if (*m != 1) return rc(grc::kNotImpl);  // the emulator drives velocity mode only
      velocity_controller_ = true;
      hz_.velocity_to(0);
      v_.velocity_to(0);
      return ok();
    }
    case 6004: {  // MOT_SetVelocity: HzSpeed, VSpeed (rad/s)
      if (p.size() != 2) return rc(grc::kIvParam);
      const auto h = real(0), vv = real(1);
      if (!h || !vv || std::fabs(*h) > kMaxVelocity || std::fabs(*vv) > kMaxVelocity)
        return rc(grc::kIvParam);
      if (!velocity_controller_) return rc(grc::kMotNotOconst);
      hz_.velocity_to(*h);
      v_.velocity_to(*vv);
      return ok();
    }
    case 6002: {  // MOT_StopController: Mode (0 normal, 1 shutdown)
      if (p.size() != 1) return rc(grc::kIvParam);
      const auto m = integer(0);
      if (!m || (*m != 0 && *m != 1)) return rc(grc::kIvParam);
      if (!velocity_controller_) return rc(grc::kMotUnready);
      velocity_controller_ = false;
      if (*m == 1) {
        hz_.stop_now();
        v_.stop_now();
        return ok();
      }
      hz_.hold();
      v_.hold();
      pending_ = Pending{Wait::stopped, {}, t_ + kPositioningTimeout, false};
      return ok();
    }
    case 2020: {  // TMC_SetEdmMode: Mode
      if (p.size() != 1) return rc(grc::kIvParam);
      const auto m = integer(0);
      if (!m || *m < 0 || *m > 14) return rc(grc::kIvParam);
      edm_mode_ = int(*m);
      tracking_ = false;
      return ok();
    }
    case 2008: {  // TMC_DoMeasure: Command, Mode
      if (p.size() != 2 || !inclination_ok(1)) return rc(grc::kIvParam);
      const auto c = integer(0);
      if (!c) return rc(grc::kIvParam);
      switch (*c) {
        case 0:  // TMC_STOP
          tracking_ = false;
          return ok();
        case 3:  // TMC_CLEAR
          tracking_ = false;
          dist_state_ = Dist::none;
          return ok();
        case 1:  // TMC_DEF_DIST
        case 6:  // TMC_DO_MEASURE
          tracking_ = false;
          measure_distance(edm_mode_ == 8);
          return ok();
        case 8:   // TMC_RTRK_DIST (prism tracking)
        case 10:  // TMC_RED_TRK_DIST (reflectorless tracking)
          tracking_ = *c == 10;
          if (!tracking_) dist_state_ = Dist::failed;
          return ok();
        case 4:   // TMC_SIGNAL
        case 11:  // TMC_FREQUENCY
          return rc(grc::kNotImpl);
        default:
          return rc(grc::kIvParam);
      }
    }
    case 2108: {  // TMC_GetSimpleMea: WaitTime (ms), Mode -> Hz, V, SlopeDistance
      if (p.size() != 2 || !inclination_ok(1)) return rc(grc::kIvParam);
      const auto w = integer(0);
      if (!w || *w < 0) return rc(grc::kIvParam);
      if (tracking_) measure_distance(true);
      return polar_reply();
    }
    case 2117: {  // TMC_QuickDist -> Hz, V, SlopeDistance
      if (!p.empty()) return rc(grc::kIvParam);
      tracking_ = is_reflectorless(edm_mode_);
      measure_distance(true);
      return polar_reply();
    }
    default:
      return rc(grc::kComProcUnavail);
  }
}

}  // namespace sg::station_emu
