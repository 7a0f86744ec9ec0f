// The web view of `stereograsp run` on the sim cell with armfw-emu: the JSON schemas, the
// metrics growing, the stream, commands, and the token rules (a non-loopback bind without a
// token is refused; with one, nothing is served without it).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../link/emu_fixture.hpp"
#include "pose_json_check.hpp"
#include "prometheus_check.hpp"
#include "web_cell.hpp"

using nlohmann::json;
using namespace std::chrono_literals;
using sg::test::WebCell;
using sg::test::WebTempDir;

namespace {

void expect_pose_schema(const json& p) {
  for (const char* frame : {"camera", "base"}) {
    ASSERT_TRUE(p[frame].is_object()) << p.dump();
    EXPECT_EQ(p[frame]["position"].size(), 3u);
    EXPECT_EQ(p[frame]["quaternion"].size(), 4u);
  }
  EXPECT_EQ(p["sigma_position_m"].size(), 3u);
  EXPECT_EQ(p["sigma_rotation_deg"].size(), 3u);
  EXPECT_TRUE(p["frame"].is_number_unsigned());
  EXPECT_TRUE(p["t"].is_number());
  sg::test::expect_pose_evidence(p, 0);
  // The sim part lies 0.4-1.2 m in front of the camera, with sub-mm sigma.
  const double z = p["camera"]["position"][2];
  EXPECT_GT(z, 0.3);
  EXPECT_LT(z, 1.3);
  EXPECT_LT(p["sigma_position_m"][2].get<double>(), 0.005);
}

}  // namespace

TEST(WebHttp, EndpointsOfARunningSimCell) {
  WebTempDir d("http");
  const std::string cfg = d.write("cell.yaml", sg::test::sim_cell_yaml(""));
  WebCell cell(cfg, "127.0.0.1:0", (d.path / "log.jsonl").string());
  EXPECT_GT(cell.port, 0) << "port 0 must print the port picked";
  EXPECT_EQ(cell.url, "http://127.0.0.1:" + std::to_string(cell.port) + "/");
  auto c = cell.client();

  // Status: the schema, then a located pose (the cell is stopped, frames are still processed).
  json st;
  ASSERT_TRUE(sg::test::wait_until(
      [&] {
        auto r = c->Get("/api/status");
        if (!r || r->status != 200) return false;
        st = json::parse(r->body);
        return st["pose"].is_object() && st["arm"].is_object() && st["link"]["up"] == true &&
               st["stages"].contains("locate");
      },
      90s))
      << st.dump();
  EXPECT_EQ(st["state"], "stopped");
  EXPECT_TRUE(st["frames"].is_number_unsigned());
  EXPECT_TRUE(st["fps"].is_number());
  for (const char* k : {"frames_rx", "frames_tx", "retransmits", "rx_errors"})
    EXPECT_TRUE(st["link"][k].is_number_unsigned()) << k;
  EXPECT_EQ(st["arm"]["q"].size(), 6u);
  EXPECT_TRUE(st["arm"]["state"].is_string());
  EXPECT_TRUE(st["stages"]["locate"]["mean_ms"].is_number());
  expect_pose_schema(st["pose"]);
  auto pose = c->Get("/api/pose");
  ASSERT_TRUE(pose);
  EXPECT_EQ(pose->get_header_value("Content-Type"), "application/json");
  expect_pose_schema(json::parse(pose->body)["pose"]);

  // Metrics: well formed, and the frame counter grows.
  auto m1 = c->Get("/metrics");
  ASSERT_TRUE(m1);
  EXPECT_EQ(m1->get_header_value("Content-Type").rfind("text/plain; version=0.0.4", 0), 0u);
  const sg::test::PromText p1 = sg::test::parse_prometheus(m1->body);
  ASSERT_TRUE(p1.errors.empty()) << p1.errors.front();
  EXPECT_GT(p1.value("stereograsp_stage_latency_seconds_count{stage=\"locate\"}"), 0);
  EXPECT_GE(p1.value("stereograsp_link_retransmits_total"), 0);
  EXPECT_GE(p1.value("stereograsp_grasps_total{result=\"failed\"}"), 0);
  const double f1 = p1.value("stereograsp_frames_processed_total");
  double f2 = f1;
  EXPECT_TRUE(sg::test::wait_until(
      [&] {
        auto r = c->Get("/metrics");
        f2 = r ? sg::test::parse_prometheus(r->body).value("stereograsp_frames_processed_total")
               : f1;
        return f2 > f1;
      },
      60s))
      << "frames_processed_total stayed at " << f1;

  // Pages and the stream.
  auto page = c->Get("/");
  ASSERT_TRUE(page);
  EXPECT_NE(page->body.find("new EventSource(\"/events\")"), std::string::npos);
  EXPECT_NE(page->body.find("/stream.mjpg"), std::string::npos);
  EXPECT_EQ(page->body.find("http://"), std::string::npos) << "the page must load nothing else";
  EXPECT_EQ(c->Get("/calibration")->status, 200);
  const json cal = json::parse(c->Get("/api/calibration")->body);
  EXPECT_EQ(cal["image_size"], json::array({640, 480}));
  EXPECT_GT(cal["baseline_m"].get<double>(), 0.01);
  std::string mjpg;
  c->Get("/stream.mjpg", [&](const char* b, size_t n) {
    mjpg.append(b, n);
    return mjpg.size() < 4000;
  });
  ASSERT_GT(mjpg.size(), 100u);
  EXPECT_EQ(mjpg.rfind("--sgframe\r\nContent-Type: image/jpeg\r\n", 0), 0u);
  EXPECT_NE(mjpg.find("\r\n\r\n\xFF\xD8"), std::string::npos) << "no JPEG in the part";
  std::string ev;
  c->Get("/events", [&](const char* b, size_t n) {
    ev.append(b, n);
    return ev.find("event: history") == std::string::npos;
  });
  EXPECT_NE(ev.find("event: status\ndata: {"), std::string::npos);

  // Commands reach the daemon: start, then stop.
  auto bad = c->Post("/api/cmd", "{\"cmd\": ", "application/json");
  EXPECT_EQ(bad->status, 400);
  auto unknown = c->Post("/api/cmd", R"({"cmd": "dance"})", "application/json");
  EXPECT_EQ(unknown->status, 400);
  EXPECT_NE(json::parse(unknown->body)["message"].get<std::string>().find("dance"),
            std::string::npos);
  auto start = c->Post("/api/cmd", R"({"cmd": "start"})", "application/json");
  ASSERT_TRUE(start);
  EXPECT_EQ(start->status, 200) << start->body;
  EXPECT_EQ(json::parse(start->body), json({{"ok", true}, {"message", "started"}}));
  auto stop = c->Post("/api/cmd", R"({"cmd": "stop"})", "application/json");
  EXPECT_EQ(stop->status, 200) << stop->body;
  EXPECT_TRUE(sg::test::wait_until(
      [&] { return json::parse(c->Get("/api/status")->body)["state"] == "stopped"; }, 20s));
}

TEST(WebHttp, NonLoopbackBindWithoutTokenRefused) {
  WebTempDir d("refuse");
  const std::string cfg = d.write("cell.yaml", sg::test::sim_cell_yaml(""));
  std::string out;
  EXPECT_EQ(sg::test::run_cli("run --port /dev/null --web 0.0.0.0:0 --config " + cfg, &out), 2)
      << out;
  EXPECT_NE(out.find("token_file"), std::string::npos) << out;
  EXPECT_EQ(out.find("web: http"), std::string::npos) << out;
  // The same from the config file.
  const std::string cfg2 =
      d.write("cell2.yaml", sg::test::sim_cell_yaml("web:\n  listen: \"0.0.0.0:0\"\n"));
  EXPECT_EQ(sg::test::run_cli("run --port /dev/null --config " + cfg2, &out), 2) << out;
  EXPECT_NE(out.find("token_file"), std::string::npos) << out;
  EXPECT_EQ(sg::test::run_cli("run --port /dev/null --web 127.0.0.1 --config " + cfg, &out), 2)
      << out;
  EXPECT_NE(out.find("expected ADDR:PORT"), std::string::npos) << out;
}

TEST(WebHttp, WithATokenNothingIsServedWithoutIt) {
  WebTempDir d("token");
  const std::string tok = d.write("web.token", "Zq7-test-token-42\n");
  const std::string cfg = d.write(
      "cell.yaml",
      sg::test::sim_cell_yaml("web:\n  listen: \"0.0.0.0:0\"\n  token_file: \"" + tok + "\"\n"));
  WebCell cell(cfg, "", (d.path / "log.jsonl").string());
  EXPECT_EQ(cell.url.rfind("http://0.0.0.0:", 0), 0u) << cell.url;
  auto c = cell.client();
  const httplib::Headers right{{"Authorization", "Bearer Zq7-test-token-42"}};
  const httplib::Headers wrong{{"Authorization", "Bearer Zq7-test-token-43"}};
  for (const char* path : {"/", "/api/status", "/metrics", "/events", "/stream.mjpg"}) {
    auto r = c->Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 401) << path;
    EXPECT_EQ(r->get_header_value("WWW-Authenticate"), "Bearer") << path;
  }
  auto ok = c->Get("/api/status", right);
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(json::parse(ok->body)["web"]["token_required_for_commands"], true);
  auto by_query = c->Get("/?token=Zq7-test-token-42");
  EXPECT_EQ(by_query->status, 200);
  EXPECT_NE(by_query->get_header_value("Set-Cookie").find("sg_token="), std::string::npos);
  EXPECT_EQ(c->Get("/api/pose", {{"Cookie", "sg_token=Zq7-test-token-42"}})->status, 200);

  ASSERT_TRUE(sg::test::wait_until(
      [&] {
        auto r = c->Get("/api/status", right);
        return r && json::parse(r->body)["state"] != "starting";
      },
      60s));
  auto none = c->Post("/api/cmd", R"({"cmd": "stop"})", "application/json");
  EXPECT_EQ(none->status, 401);
  EXPECT_EQ(json::parse(none->body)["ok"], false);
  EXPECT_EQ(c->Post("/api/cmd", wrong, R"({"cmd": "stop"})", "application/json")->status, 401);
  auto cmd = c->Post("/api/cmd", right, R"({"cmd": "stop"})", "application/json");
  ASSERT_TRUE(cmd);
  EXPECT_EQ(cmd->status, 200) << cmd->body;
  EXPECT_EQ(json::parse(cmd->body)["ok"], true);
}
