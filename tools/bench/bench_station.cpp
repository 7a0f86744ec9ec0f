// GeoCOM round trips against station-emu, and the reply parser's CPU cost.
//
//   build/host/bin/bench_station --benchmark_min_time=1
//
// Each round trip is one typed call through sg::station::TotalStation (request formatted,
// written, the reply read, parsed strictly and typed) over a pseudo-terminal, with station-emu
// pacing both directions as a UART at the given baud rate (`station-emu --baud`, 10 bit times
// per byte); 0 = the unpaced pty. items_per_second of TMC_GetAngle5 is the angle readings per
// second a tracking loop can get, TrackingStep (TMC_GetAngle5 + MOT_SetVelocity) the rate of
// a velocity-steering loop; wire_ms is the time the call's bytes alone occupy the line.
// CameraGrab is a frame of the emulated overview camera over its socket.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <memory>
#include <string>

#include "child_process.hpp"
#include "station/camera_client.hpp"
#include "station/geocom_reply.hpp"
#include "station/geocom_request.hpp"
#include "station/total_station.hpp"

namespace {

using namespace sg::station;

struct Rig {
  std::unique_ptr<sg::test::ChildProcess> emu;
  std::unique_ptr<TotalStation> ts;
  explicit Rig(int baud) {
    std::vector<std::string> a{std::string(SG_BIN_DIR) + "/station-emu"};
    if (baud > 0) a.insert(a.end(), {"--baud", std::to_string(baud)});
    emu = std::make_unique<sg::test::ChildProcess>(a);
    ClientOptions o;
    o.baud = baud > 0 ? baud : 115200;
    ts = std::make_unique<TotalStation>(emu->read_line(), o);
    ts->set_edm_mode(EdmMode::single_reflectorless);
    ts->make_positioning(6.0864, 1.7135);  // at the default scene's target
    ts->do_measure(MeasureCommand::def_dist);
  }
};

enum class Call { null_proc, name, angle5, angle1, simple_mea, quick_dist, set_velocity, step };

// Bytes on the line per call, as station-emu sends them (request incl. leading LF and CR LF, reply
// incl. CR LF).
double wire_bytes(Call c) {
  switch (c) {
    case Call::null_proc:
      return 12 + 12;  // "\n%R1Q,0,1:\r\n" "%R1P,0,1:0\r\n"
    case Call::name:
      return 15 + 19;
    case Call::angle5:
      return 16 + 38;
    case Call::angle1:
      return 16 + 102;
    case Call::simple_mea:
      return 18 + 52;
    case Call::quick_dist:
      return 15 + 52;
    case Call::set_velocity:
      return 40 + 12;
    case Call::step:
      return 16 + 38 + 40 + 12;
  }
  return 0;
}

void BM_RoundTrip(benchmark::State& st, Call call) {
  const int baud = int(st.range(0));
  Rig rig(baud);
  if (call == Call::set_velocity || call == Call::step) rig.ts->start_controller();
  TotalStation& ts = *rig.ts;
  for (auto _ : st) {
    switch (call) {
      case Call::null_proc:
        benchmark::DoNotOptimize(ts.null_proc());
        break;
      case Call::name:
        benchmark::DoNotOptimize(ts.instrument_name());
        break;
      case Call::angle5:
        benchmark::DoNotOptimize(ts.get_angle5());
        break;
      case Call::angle1:
        benchmark::DoNotOptimize(ts.get_angle1());
        break;
      case Call::simple_mea:
        benchmark::DoNotOptimize(ts.get_simple_mea(0));
        break;
      case Call::quick_dist:
        benchmark::DoNotOptimize(ts.quick_dist());
        break;
      case Call::set_velocity:
        benchmark::DoNotOptimize(ts.set_velocity(0.0, 0.0));
        break;
      case Call::step:  // one tracking-loop step: read the angles, command the speeds
        benchmark::DoNotOptimize(ts.get_angle5());
        benchmark::DoNotOptimize(ts.set_velocity(0.0, 0.0));
        break;
    }
  }
  st.SetItemsProcessed(st.iterations());
  if (baud > 0) st.counters["wire_ms"] = wire_bytes(call) * 10.0 / baud * 1e3;
  st.counters["discarded"] = double(ts.client().discarded());
}

#define SG_STATION_BENCH(name, call)          \
  BENCHMARK_CAPTURE(BM_RoundTrip, name, call) \
      ->Arg(19200)                            \
      ->Arg(115200)                           \
      ->Arg(0)                                \
      ->UseRealTime()                         \
      ->Unit(benchmark::kMillisecond)

SG_STATION_BENCH(COM_NullProc, Call::null_proc);
SG_STATION_BENCH(CSV_GetInstrumentName, Call::name);
SG_STATION_BENCH(TMC_GetAngle5, Call::angle5);
SG_STATION_BENCH(TMC_GetAngle1, Call::angle1);
SG_STATION_BENCH(TMC_GetSimpleMea, Call::simple_mea);
SG_STATION_BENCH(TMC_QuickDist, Call::quick_dist);
SG_STATION_BENCH(MOT_SetVelocity, Call::set_velocity);
SG_STATION_BENCH(TrackingStep_GetAngle5_SetVelocity, Call::step);

// The overview camera: one 640 x 480 frame requested, rendered by station-emu (host/sim ray
// caster) at the current pointing and received over the Unix socket.
void BM_CameraGrab(benchmark::State& st) {
  const std::string sock = "/tmp/sg-bench-station-" + std::to_string(::getpid()) + ".sock";
  sg::test::ChildProcess emu({std::string(SG_BIN_DIR) + "/station-emu", "--camera-socket", sock});
  TotalStation ts(emu.read_line());
  ts.make_positioning(6.0864, 1.7135);
  CameraClient cam(sock);
  for (auto _ : st) benchmark::DoNotOptimize(cam.grab().header.index);
  st.SetItemsProcessed(st.iterations());
  ::unlink(sock.c_str());
}
BENCHMARK(BM_CameraGrab)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_ParseReply(benchmark::State& st) {
  const std::string line = "%R1P,0,3:0,4.7123889804,1.5707963268";
  for (auto _ : st) {
    auto r = parse_reply(line);
    benchmark::DoNotOptimize(reply_double(*r, 1));
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_ParseReply);

void BM_FormatRequest(benchmark::State& st) {
  const Request rq{6004, 3, {"0.1234567890", "-0.0123456789"}};
  for (auto _ : st) benchmark::DoNotOptimize(format_request(rq));
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_FormatRequest);

}  // namespace

BENCHMARK_MAIN();
