// The live view in a real browser: Debian's headless Chromium loads `/` from `stereograsp run`
// (sim camera, armfw-emu); read over the DevTools protocol, the image and the pose in the page
// change as frames come, the page's E-STOP button reaches the emulated arm, whose telemetry
// then reports `estop`, and /calibration plots the per-view errors. Skipped, with a message,
// where Chromium is absent. SG_WEB_SCREENSHOT=PATH saves both pages (base64 PNG, PATH*.b64).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "calib/stereo_calibration.hpp"
#include "cdp_pipe.hpp"
#include "web_cell.hpp"

using nlohmann::json;
using namespace std::chrono_literals;

namespace {

// A fingerprint of the pixels the <img> shows now (drawn onto a canvas); "" before the first.
const char* kImageHash = R"js((() => {
  const i = document.getElementById("live");
  if (!i || !i.complete || !i.naturalWidth) return "";
  const c = document.createElement("canvas");
  c.width = i.naturalWidth; c.height = i.naturalHeight;
  const x = c.getContext("2d"); x.drawImage(i, 0, 0);
  const d = x.getImageData(0, 0, c.width, c.height).data;
  let h = 0; for (let k = 0; k < d.length; k += 3) h = (h * 31 + d[k]) | 0;
  return c.width + "x" + c.height + ":" + h;
})())js";

std::string text_of(sg::test::Chromium& b, const std::string& s, const std::string& id) {
  const json v = b.eval(s, "(document.getElementById('" + id + "') || {}).textContent || ''");
  return v.is_string() ? v.get<std::string>() : "";
}

}  // namespace

TEST(WebBrowser, LiveViewUpdatesAndEStopReachesTheArm) {
  const std::string exe = sg::test::find_chromium();
  if (exe.empty())
    GTEST_SKIP() << "SKIPPED: chromium not found (tools/setup installs it; or set SG_CHROMIUM)";
  sg::test::WebTempDir d("browser");
  // The sim rig's calibration with a per-view error table, as `stereograsp calibrate` writes.
  sg::calib::StereoCalibration cal = sg::calib::load_stereo_calibration(
      sg::test::source_path("tools/cell-sim/stereo_calibration.yaml").string());
  cal.per_view_errors = (cv::Mat_<double>(4, 3) << 0.21, 0.25, 0.3, 0.18, 0.2, 0.26, 0.4, 0.38,
                         0.52, 0.15, 0.17, 0.22);
  const std::string calib_file = (d.path / "stereo_calibration.yaml").string();
  sg::calib::save_stereo_calibration(calib_file, cal);
  const std::string cfg = d.write("cell.yaml", sg::test::sim_cell_yaml("", false, calib_file));
  sg::test::WebCell cell(cfg, "127.0.0.1:0", (d.path / "log.jsonl").string());
  sg::test::Chromium b(exe, cell.url, (d.path / "profile").string());
  const std::string s = b.attach_page();

  // The first pose and the first image arrive.
  std::string pose1, img1;
  ASSERT_TRUE(sg::test::wait_until(
      [&] {
        pose1 = text_of(b, s, "pose-frame");
        img1 = b.eval(s, kImageHash).get<std::string>();
        return !pose1.empty() && !img1.empty();
      },
      90s, 500ms))
      << "pose '" << pose1 << "', image '" << img1 << "'";
  EXPECT_EQ(img1.rfind("640x480:", 0), 0u) << img1;
  EXPECT_EQ(text_of(b, s, "conn"), "live") << "the page is not on /events";

  // Both change as frames come in (the caption names the frame, so the pixels change too).
  std::string pose2 = pose1, img2 = img1;
  EXPECT_TRUE(sg::test::wait_until(
      [&] {
        pose2 = text_of(b, s, "pose-frame");
        img2 = b.eval(s, kImageHash).get<std::string>();
        return pose2 != pose1 && img2 != img1;
      },
      90s, 500ms))
      << "pose frame " << pose1 << " -> " << pose2 << ", image " << img1 << " -> " << img2;
  EXPECT_GT(std::stoull(pose2), std::stoull(pose1));
  EXPECT_NE(text_of(b, s, "pose-cam"), "");
  EXPECT_NE(text_of(b, s, "stages"), "");

  if (const char* shot = std::getenv("SG_WEB_SCREENSHOT"); shot && *shot) {
    const json r = b.call("Page.captureScreenshot", {{"format", "png"}}, s);
    const std::string b64 = r["data"];
    std::ofstream(std::string(shot) + ".b64") << b64;
  }

  // E-STOP in the page: the emulated arm latches it and reports it in its telemetry.
  ASSERT_NE(text_of(b, s, "arm-state"), "estop");
  b.eval(s, "document.getElementById('btn-estop').click(), true");
  auto c = cell.client();
  std::string arm;
  EXPECT_TRUE(sg::test::wait_until(
      [&] {
        auto r = c->Get("/api/status");
        if (!r) return false;
        const json j = json::parse(r->body);
        arm = j["arm"].is_object() ? j["arm"].value("state", "") : "";
        return arm == "estop" && j["state"] == "estop";
      },
      30s))
      << "arm state " << arm;
  EXPECT_TRUE(sg::test::wait_until([&] { return text_of(b, s, "arm-state") == "estop"; }, 20s));
  EXPECT_TRUE(
      sg::test::wait_until([&] { return text_of(b, s, "cmd-reply") == "estop: e-stopped"; }, 20s))
      << text_of(b, s, "cmd-reply");
  EXPECT_EQ(text_of(b, s, "state"), "estop");

  // The calibration report draws one bar per view and camera (4 views x left, right, stereo).
  b.call("Page.navigate", {{"url", cell.url + "calibration"}}, s);
  int bars = 0;
  EXPECT_TRUE(sg::test::wait_until(
      [&] {
        const json n = b.eval(s, "document.querySelectorAll('#views rect.bar').length");
        bars = n.is_number() ? n.get<int>() : 0;
        return bars == 12;
      },
      20s))
      << bars << " bars";
  EXPECT_EQ(text_of(b, s, "views-note"), "4 views used");
  if (const char* shot = std::getenv("SG_WEB_SCREENSHOT"); shot && *shot)
    std::ofstream(std::string(shot) + "-calibration.b64")
        << b.call("Page.captureScreenshot", {{"format", "png"}}, s)["data"].get<std::string>();
}
