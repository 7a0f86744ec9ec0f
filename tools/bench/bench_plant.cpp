// What the plant bridge costs the daemon's threads, and how fast an event reaches the plant.
//
//   build/host/bin/bench_plant --benchmark_min_time=1
//
// The observer callbacks (on_pose, on_event, on_status) run on the daemon's processing thread:
// their time per call is what the bridge takes from the pipeline, with the broker down (the
// queue only) and up (a real Mosquitto on a free loopback port, the publisher thread sending).
// The peer in the same run: the JSON of the pose alone, which on_pose builds. Event latency:
// on_event on this thread until a libmosquitto subscriber has the message, through the broker.
#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "broker_process.hpp"
#include "mqtt_test_client.hpp"
#include "plant/plant_bridge.hpp"
#include "plant/plant_messages.hpp"

namespace {

sg::daemon::PoseEvent pose() {
  sg::daemon::PoseEvent p;
  p.t = 12.5;
  p.frame = 400;
  p.instance.T_cam_obj = cv::Affine3d(cv::Vec3d(0.1, 0.2, 0.3), cv::Vec3d(0.03, 0.05, 0.56));
  p.instance.T_base_obj = cv::Affine3d(cv::Vec3d(0, 0, 0.6), cv::Vec3d(0.23, -0.05, 0.017));
  p.instance.inliers = 140;
  p.instance.pose_source = "both_faces";
  return p;
}

sg::daemon::CellStatus status() {
  sg::daemon::CellStatus s;
  s.t = 100;
  s.state = "search";
  s.model = "part";
  s.pose = pose();
  for (const char* k : {"locate", "locate.features", "locate.match", "locate.stereo"})
    s.stages[k] = sg::daemon::StageStats{};
  return s;
}

sg::daemon::MqttConfig mqtt(const std::string& broker) {
  sg::daemon::MqttConfig c;
  c.broker = broker;
  c.cell = "bench";
  return c;
}

std::unique_ptr<sg::test::BrokerProcess> broker_or_skip(benchmark::State& st) {
  if (sg::test::mosquitto_binary().empty()) {
    st.SkipWithError("mosquitto is not installed");
    return nullptr;
  }
  return std::make_unique<sg::test::BrokerProcess>();
}

std::string down_address() {
  return "127.0.0.1:" + std::to_string(sg::test::free_tcp_port());
}

void BM_PoseJsonOnly(benchmark::State& st) {
  const auto p = pose();
  for (auto _ : st) benchmark::DoNotOptimize(sg::plant::pose_message("bench", p, 1.0).dump());
}
BENCHMARK(BM_PoseJsonOnly);

void BM_OnPose(benchmark::State& st) {
  std::unique_ptr<sg::test::BrokerProcess> b;
  if (st.range(0)) {
    b = broker_or_skip(st);
    if (!b) return;
  }
  sg::plant::PlantBridge bridge(mqtt(b ? b->address() : down_address()));
  const auto p = pose();
  for (auto _ : st) bridge.on_pose(p);
  st.SetLabel(st.range(0) ? "broker up" : "broker down");
}
BENCHMARK(BM_OnPose)->Arg(0)->Arg(1);

void BM_OnEvent(benchmark::State& st) {
  std::unique_ptr<sg::test::BrokerProcess> b;
  if (st.range(0)) {
    b = broker_or_skip(st);
    if (!b) return;
  }
  sg::plant::PlantBridge bridge(mqtt(b ? b->address() : down_address()));
  const nlohmann::json e = {{"t", 1.0}, {"event", "grasp_failed"}, {"reason", "nack:busy"}};
  for (auto _ : st) bridge.on_event(e);
  st.SetLabel(st.range(0) ? "broker up" : "broker down");
}
BENCHMARK(BM_OnEvent)->Arg(0)->Arg(1);

void BM_OnStatus(benchmark::State& st) {
  sg::plant::PlantBridge bridge(mqtt(down_address()));
  const auto s = status();
  for (auto _ : st) bridge.on_status(s);
}
BENCHMARK(BM_OnStatus);

void BM_EventToSubscriber(benchmark::State& st) {
  auto b = broker_or_skip(st);
  if (!b) return;
  sg::plant::PlantBridge bridge(mqtt(b->address()));
  sg::test::MqttTestClient sub(b->port());
  sub.subscribe("stereograsp/bench/event", 1);
  while (!bridge.counters().connected) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  int n = 0;
  for (auto _ : st) {
    const size_t before = sub.messages().size();
    bridge.on_event({{"t", 1.0}, {"event", "grasp_started"}, {"n", n++}});
    while (sub.messages().size() == before) std::this_thread::yield();
  }
}
BENCHMARK(BM_EventToSubscriber)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
