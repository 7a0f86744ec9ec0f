// The web view of a running cell (docs/web.md): a CellObserver that serves, over HTTP,
//   /              the live view (image with the detection, state, pose, timings, link, arm
//                  with a joint plot, log lines, start / stop / e-stop / reset buttons)
//   /calibration   the calibration report with its per-view error plot
//   /stream.mjpg   the left image with the detection drawn, MJPEG
//   /events        Server-Sent Events: status, pose, arm, history, log, event, frame
//   /api/status  /api/pose  /api/calibration  /api/frame.jpg   (GET, JSON / JPEG)
//   /api/cmd       POST {"cmd": "start"|"stop"|"estop"|"reset"} -> CommandReply JSON
//   /metrics       Prometheus text
//
// Threads: the daemon's callbacks only copy into bounded slots (the latest status, pose, frame,
// a ring of telemetry samples, log lines and events) and wake the web view's own thread, which
// serialises them and encodes the JPEG (at most stream_fps, only while someone watches). Each
// client is served from the latest slot: a slow one skips frames and events, it never holds up
// the daemon or the other clients.
//
//   auto web = std::make_shared<sg::web::WebServer>(options);   // binds; throws (see below)
//   deps.observers.push_back(web);
//   web->start([&](const std::string& c) { return daemon.command(c); });
//   ... daemon.run(stop) ...
//   web->stop();
#pragma once

#include <opencv2/core.hpp>

#include <functional>
#include <future>
#include <memory>
#include <string>

#include "daemon/cell_config.hpp"
#include "daemon/cell_daemon.hpp"
#include "daemon/cell_observer.hpp"
#include "web/listen_address.hpp"

namespace sg::web {

struct WebOptions {
  std::string listen = "127.0.0.1:8080";  // ADDR:PORT; port 0 picks a free one
  std::string token;                      // bearer token; empty: none (loopback only)
  std::string calibration_file;           // for /calibration; empty: none
  cv::Mat K1, D1;                         // left camera, to draw the object axes; may be empty
  double stream_fps = 10;                 // MJPEG frames per second at most
  int jpeg_quality = 75;
  int max_streams = 48;   // open /stream.mjpg and /events connections at once; more get 503
  double history_s = 10;  // joint positions kept for the plot
};

// The options of a cell config: web.listen (or `listen_override`), web.token_file read,
// calibration file, left intrinsics. Throws WebConfigError.
WebOptions web_options(const daemon::CellConfig& cfg, const daemon::CellDeps& deps,
                       const std::string& listen_override = "");

using CommandFn = std::function<std::future<daemon::CommandReply>(const std::string&)>;

class WebServer : public daemon::CellObserver {
 public:
  // Binds the address. Throws WebConfigError for a bad address or a non-loopback address
  // without a token, std::runtime_error when the address cannot be bound.
  explicit WebServer(WebOptions options);
  ~WebServer() override;
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  // Serves on background threads; commands go to `commands` (unset: refused with 503).
  void start(CommandFn commands);
  void stop();  // closes every connection and joins the threads; idempotent

  int port() const;         // the bound port (the real one when 0 was asked)
  std::string url() const;  // "http://ADDR:PORT/"

  void on_status(const daemon::CellStatus&) override;
  void on_pose(const daemon::PoseEvent&) override;
  void on_event(const nlohmann::json&) override;
  void on_frame(const daemon::FrameEvent&) override;
  void on_telemetry(const armlink_Telemetry&) override;
  void on_log(const nlohmann::json&) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sg::web
