// The emulated instrument's GeoCOM server: one request line in, one reply line out (now, or
// later for calls that wait for the motors), with the state a robotic total station keeps:
// two motorised axes, the motor controller, the EDM mode and the last distance.
//
// Behaviour on bad input, as documented in docs/geocom.md:
//   a line that is not a request            -> %R1P,0,0:2        (GRC_IVPARAM)
//   an unknown RPC                          -> GRC_COM_PROC_UNAVAIL (3081)
//   wrong parameter count, type or range    -> GRC_IVPARAM (2)
//   MOT_SetVelocity without the controller  -> MOT_NOT_OCONST (1794), etc.
// Time is the caller's (seconds since start); step() advances the axes to it.
#pragma once

#include <deque>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "axis.hpp"
#include "emu_scene.hpp"
#include "station/geocom_reply.hpp"
#include "station/geocom_request.hpp"

namespace sg::station_emu {

struct Injection {
  int rc = 0;      // the return code to answer instead
  int count = -1;  // how many calls (-1: all)
};

class Instrument {
 public:
  Instrument(const EmuScene& scene, uint64_t seed);

  // Makes the next `count` calls of `rpc` answer `rc` (values kept when rc is not an error).
  void inject(int rpc, const Injection& inj);

  // A request line (without its CR LF). Returns the reply text (CR LF included) when it is
  // due now, nullopt when the reply waits (positioning, stopping): step() delivers it.
  std::optional<std::string> on_line(const std::string& line, double t);
  // Advances to time t; returns a waiting reply that became due.
  std::optional<std::string> step(double t);
  bool busy() const { return pending_.has_value(); }

  double hz() const { return hz_.angle(); }  // true angles
  double v() const { return v_.angle(); }
  double hz_speed() const { return hz_.velocity(); }
  double v_speed() const { return v_.velocity(); }
  double time() const { return t_; }

 private:
  using Params = std::vector<std::string>;
  station::Reply dispatch(const station::Request& rq);
  station::Reply ok(std::vector<std::string> values = {}) const;
  station::Reply rc(int code) const;
  void measure_distance(bool tracking);

  enum class Wait { none, positioned, stopped };
  struct Pending {
    Wait wait;
    station::Reply reply;  // rc filled in when due
    double deadline;
    bool atr_target;
  };

  const EmuScene& scene_;
  std::mt19937_64 rng_;
  Axis hz_, v_;
  double t_ = 0;
  int trid_ = 0;  // of the request being answered
  bool velocity_controller_ = false;
  int edm_mode_ = 2;  // EDM_SINGLE_STANDARD (IR, prism) at power-on
  bool tracking_ = false;
  enum class Dist { none, measured, failed } dist_state_ = Dist::none;
  double last_distance_ = 0;
  std::optional<Pending> pending_;
  std::map<int, Injection> inject_;
};

}  // namespace sg::station_emu
