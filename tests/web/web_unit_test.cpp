// The web view in-process, fed by hand through its observer callbacks: listen addresses, the
// token rules, the JSON API, the Prometheus text, Server-Sent Events, and the MJPEG stream with a
// client that never reads.
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <future>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "prometheus_check.hpp"
#include "web/listen_address.hpp"
#include "web/live_frame.hpp"
#include "web/prometheus_text.hpp"
#include "web/web_server.hpp"
#include "web_cell.hpp"

using namespace sg::web;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

sg::daemon::CellStatus some_status(uint64_t frames) {
  sg::daemon::CellStatus s;
  s.t = 1.5;
  s.state = "search";
  s.frames = frames;
  s.frames_captured = frames + 2;
  s.frames_dropped = 2;
  s.fps = 24.5;
  s.camera_ok = true;
  s.link_up = true;
  s.link = {100, 50, 3, 1};
  s.succeeded = 4;
  s.failed = 1;
  sg::daemon::StageMetrics m;
  for (double ms : {0.5, 3.0, 7.0, 7.5, 40.0, 9000.0}) m.add("locate", ms);
  m.add("send_grasp", 12);
  s.stages = m.snapshot();
  return s;
}

sg::daemon::PoseEvent some_pose(uint64_t frame) {
  sg::daemon::PoseEvent p;
  p.t = 2.0;
  p.frame = frame;
  p.instance.T_cam_obj = cv::Affine3d(cv::Vec3d(0.1, 0.2, 0.3), cv::Vec3d(0.01, 0.02, 0.5));
  p.instance.T_base_obj = cv::Affine3d(cv::Vec3d(0, 0, 1), cv::Vec3d(0.2, 0, 0.02));
  p.instance.sigma_position = {1e-4, 2e-4, 3e-4};
  p.instance.sigma_rotation = {0.001, 0.002, 0.003};
  p.instance.inliers = 40;
  return p;
}

armlink_Telemetry some_telemetry(armlink_ArmState state) {
  armlink_Telemetry t = armlink_Telemetry_init_zero;
  t.state = state;
  t.q_count = 6;
  for (int i = 0; i < 6; ++i) t.q[i] = 0.1f * float(i);
  return t;
}

struct Server {
  std::shared_ptr<WebServer> web;
  std::atomic<int> commands{0};
  explicit Server(std::string token = "") {
    WebOptions o;
    o.listen = "127.0.0.1:0";
    o.token = std::move(token);
    web = std::make_shared<WebServer>(o);
    web->start([this](const std::string& c) {
      ++commands;
      std::promise<sg::daemon::CommandReply> p;
      p.set_value({c != "reset", c == "reset" ? "refused: no link" : "did " + c});
      return p.get_future();
    });
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", web->port());
    c.set_read_timeout(5, 0);
    return c;
  }
};

}  // namespace

TEST(WebUnitListen, ParsesAddressesAndTellsLoopback) {
  EXPECT_EQ(parse_listen("127.0.0.1:8080").port, 8080);
  EXPECT_EQ(parse_listen("[::1]:0").host, "::1");
  EXPECT_TRUE(parse_listen("127.0.0.1:0").loopback());
  EXPECT_TRUE(parse_listen("127.9.1.2:1").loopback());
  EXPECT_TRUE(parse_listen("localhost:80").loopback());
  EXPECT_TRUE(parse_listen("[::1]:80").loopback());
  EXPECT_FALSE(parse_listen("0.0.0.0:80").loopback());
  EXPECT_FALSE(parse_listen("192.168.1.5:80").loopback());
  EXPECT_EQ(parse_listen("[::1]:81").url(81), "http://[::1]:81/");
  EXPECT_EQ(parse_listen(":8081").host, "127.0.0.1");
  EXPECT_EQ(parse_listen("8082").port, 8082);
  EXPECT_TRUE(parse_listen("0").loopback());
  for (const char* bad : {"", ":", "127.0.0.1", ":x80", "127.0.0.1:x", "127.0.0.1:70000", "::1:80",
                          "[::1:80", "host:"})
    EXPECT_THROW(parse_listen(bad), WebConfigError) << bad;
}

TEST(WebUnitListen, NonLoopbackWithoutTokenIsRefused) {
  WebOptions o;
  o.listen = "0.0.0.0:0";
  try {
    WebServer w(o);
    FAIL() << "a non-loopback web view without a token was accepted";
  } catch (const WebConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("token_file"), std::string::npos) << e.what();
  }
}

TEST(WebUnitListen, TokenFileFirstLineAtLeastEightCharacters) {
  sg::test::WebTempDir d("token");
  EXPECT_EQ(read_token_file(d.write("a", "  s3cret-token-1 \nsecond line\n")), "s3cret-token-1");
  EXPECT_THROW(read_token_file(d.write("b", "short\n")), WebConfigError);
  EXPECT_THROW(read_token_file((d.path / "missing").string()), WebConfigError);
}

TEST(WebUnitMetrics, PrometheusTextWithCumulativeHistograms) {
  const std::string text = prometheus_text(some_status(120), {2, 3, 77, 9});
  const sg::test::PromText p = sg::test::parse_prometheus(text);
  EXPECT_TRUE(p.errors.empty()) << p.errors.front() << "\n" << text;
  EXPECT_EQ(p.types.at("stereograsp_stage_latency_seconds"), "histogram");
  EXPECT_EQ(p.types.at("stereograsp_frames_processed_total"), "counter");
  EXPECT_EQ(p.value("stereograsp_frames_processed_total"), 120);
  EXPECT_EQ(p.value("stereograsp_frames_dropped_total"), 2);
  EXPECT_EQ(p.value("stereograsp_link_retransmits_total"), 3);
  EXPECT_EQ(p.value("stereograsp_grasps_total{result=\"succeeded\"}"), 4);
  EXPECT_EQ(p.value("stereograsp_grasps_total{result=\"failed\"}"), 1);
  EXPECT_EQ(p.value("stereograsp_cell_state{state=\"search\"}"), 1);
  const std::string b = "stereograsp_stage_latency_seconds_bucket{stage=\"locate\",le=\"";
  EXPECT_EQ(p.value(b + "0.001\"}"), 1);  // 0.5 ms
  EXPECT_EQ(p.value(b + "0.005\"}"), 2);  // + 3 ms
  EXPECT_EQ(p.value(b + "0.01\"}"), 4);   // + 7, 7.5 ms
  EXPECT_EQ(p.value(b + "0.05\"}"), 5);   // + 40 ms
  EXPECT_EQ(p.value(b + "5\"}"), 5);      // 9 s is above the last bound
  EXPECT_EQ(p.value(b + "+Inf\"}"), 6);
  EXPECT_EQ(p.value("stereograsp_stage_latency_seconds_count{stage=\"locate\"}"), 6);
  EXPECT_NEAR(p.value("stereograsp_stage_latency_seconds_sum{stage=\"locate\"}"), 9.058, 1e-9);
  EXPECT_EQ(p.value("stereograsp_web_clients{kind=\"events\"}"), 3);
}

TEST(WebUnitFrame, DrawsTheDetectionOnACopy) {
  sg::web::LiveFrame f;
  f.left = cv::Mat(120, 160, CV_8UC1, cv::Scalar(0));
  f.found = true;
  f.outline_px = {{20, 20}, {140, 20}, {140, 100}, {20, 100}};
  f.centre_px = {80, 60};
  const cv::Mat img = draw_live_frame(f, {}, {});
  ASSERT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(cv::countNonZero(f.left), 0) << "the daemon's pixels were drawn on";
  EXPECT_EQ(img.at<cv::Vec3b>(20, 80), cv::Vec3b(0, 255, 255)) << "outline";
  EXPECT_GT(img.at<cv::Vec3b>(60, 80)[0], 200) << "centre marker";
  const std::vector<uchar> jpg = encode_live_frame(f, {}, {}, 80);
  ASSERT_GT(jpg.size(), 100u);
  EXPECT_EQ(jpg[0], 0xFF);
  EXPECT_EQ(jpg[1], 0xD8);
}

TEST(WebUnitServer, StatusPoseAndArmFromTheCallbacks) {
  Server s;
  httplib::Client c = s.client();
  auto r = c.Get("/api/status");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body)["state"], "starting");
  EXPECT_TRUE(json::parse(c.Get("/api/pose")->body)["pose"].is_null());
  EXPECT_EQ(c.Get("/api/frame.jpg")->status, 503);

  s.web->on_status(some_status(10));
  s.web->on_pose(some_pose(9));
  s.web->on_telemetry(some_telemetry(armlink_ArmState_STATE_ESTOP));
  const json j = json::parse(c.Get("/api/status")->body);
  EXPECT_EQ(j["state"], "search");
  EXPECT_EQ(j["frames"], 10);
  EXPECT_EQ(j["link"]["retransmits"], 3);
  EXPECT_EQ(j["arm"]["state"], "estop");
  EXPECT_EQ(j["pose"]["frame"], 9);
  EXPECT_EQ(j["web"]["token_required_for_commands"], false);
  const json p = json::parse(c.Get("/api/pose")->body)["pose"];
  EXPECT_EQ(p["camera"]["position"].size(), 3u);
  EXPECT_NEAR(p["camera"]["position"][2].get<double>(), 0.5, 1e-9);
  EXPECT_EQ(p["base"]["quaternion"].size(), 4u);
  EXPECT_NEAR(p["sigma_position_m"][1].get<double>(), 2e-4, 1e-9);
  EXPECT_EQ(c.Get("/calibration")->status, 200);
  EXPECT_TRUE(json::parse(c.Get("/api/calibration")->body).contains("error"));
  EXPECT_EQ(c.Get("/nowhere")->status, 404);
}

TEST(WebUnitServer, CommandsValidatedAndPassedOn) {
  Server s;
  httplib::Client c = s.client();
  auto ok = c.Post("/api/cmd", R"({"cmd": "stop"})", "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(json::parse(ok->body), json({{"ok", true}, {"message", "did stop"}}));
  auto refused = c.Post("/api/cmd", R"({"cmd": "reset"})", "application/json");
  EXPECT_EQ(refused->status, 409);
  EXPECT_EQ(json::parse(refused->body)["ok"], false);
  for (const char* bad : {"{", "[1]", R"({"cmd": 3})", R"({"command": "stop"})",
                          R"({"cmd": "launch"})", R"({"cmd": "model"})"}) {
    auto r = c.Post("/api/cmd", bad, "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << bad;
    EXPECT_FALSE(json::parse(r->body)["message"].get<std::string>().empty());
  }
  EXPECT_EQ(s.commands, 2);
}

TEST(WebUnitServer, TokenGuardsCommandsOnLoopback) {
  Server s("correct-horse");
  httplib::Client c = s.client();
  EXPECT_EQ(c.Post("/api/cmd", R"({"cmd": "stop"})", "application/json")->status, 401);
  httplib::Headers wrong{{"Authorization", "Bearer correct-hors"}};
  EXPECT_EQ(c.Post("/api/cmd", wrong, R"({"cmd": "stop"})", "application/json")->status, 401);
  EXPECT_EQ(s.commands, 0);
  httplib::Headers right{{"Authorization", "Bearer correct-horse"}};
  EXPECT_EQ(c.Post("/api/cmd", right, R"({"cmd": "stop"})", "application/json")->status, 200);
  EXPECT_EQ(s.commands, 1);
  EXPECT_EQ(c.Get("/api/status")->status, 200) << "read-only pages are open on loopback";
}

TEST(WebUnitServer, EventsPushStatusAndPose) {
  Server s;
  s.web->on_status(some_status(1));
  std::string got;
  std::atomic<bool> saw{false};
  std::thread reader([&] {
    httplib::Client c = s.client();
    c.Get("/events", [&](const char* d, size_t n) {
      got.append(d, n);
      if (got.find("\"frame\":77") != std::string::npos) saw = true;
      return !saw.load();
    });
  });
  EXPECT_TRUE(sg::test::wait_until(
      [&] {
        s.web->on_pose(some_pose(77));
        return saw.load();
      },
      10s));
  reader.join();
  EXPECT_NE(got.find("event: status\ndata: {"), std::string::npos);
  EXPECT_NE(got.find("event: history"), std::string::npos);
  EXPECT_NE(got.find("event: pose"), std::string::npos);
}

TEST(WebUnitServer, AStalledViewerHoldsUpNobody) {
  Server s;
  // A viewer that opens the stream and never reads a byte.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(s.web->port()));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  const std::string req = "GET /stream.mjpg HTTP/1.1\r\nHost: x\r\n\r\n";
  ASSERT_EQ(::send(fd, req.data(), req.size(), 0), static_cast<ssize_t>(req.size()));
  cv::Mat img(480, 640, CV_8UC3);
  cv::randu(img, 0, 255);  // noise: large JPEGs fill the socket buffers quickly
  for (uint64_t i = 0; i < 60; ++i) {
    sg::daemon::FrameEvent f{double(i), i, img, nullptr};
    s.web->on_frame(f);
    s.web->on_status(some_status(i));
    std::this_thread::sleep_for(20ms);
  }
  httplib::Client c = s.client();
  auto r = c.Get("/api/status");
  ASSERT_TRUE(r) << "another client got no answer";
  EXPECT_EQ(json::parse(r->body)["frames"], 59);
  const sg::test::PromText p = sg::test::parse_prometheus(c.Get("/metrics")->body);
  EXPECT_GT(p.value("stereograsp_web_jpeg_frames_total"), 1);
  EXPECT_EQ(p.value("stereograsp_web_clients{kind=\"stream\"}"), 1);
  ::close(fd);
}
