#include "web/prometheus_text.hpp"

#include <cstdio>
#include <sstream>

namespace sg::web {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

struct Writer {
  std::ostringstream out;
  void head(const std::string& name, const char* type, const char* help) {
    out << "# HELP " << name << " " << help << "\n# TYPE " << name << " " << type << "\n";
  }
  void one(const std::string& name, const char* type, const char* help, double v) {
    head(name, type, help);
    out << name << " " << num(v) << "\n";
  }
};

}  // namespace

std::string prometheus_text(const daemon::CellStatus& s, const WebCounters& web) {
  Writer w;
  const std::string p = "stereograsp_";
  w.one(p + "frames_processed_total", "counter", "Stereo pairs processed by the pipeline.",
        double(s.frames));
  w.one(p + "frames_captured_total", "counter", "Stereo pairs delivered by the camera.",
        double(s.frames_captured));
  w.one(p + "frames_dropped_total", "counter",
        "Stereo pairs dropped by the capture queue (processing too slow).",
        double(s.frames_dropped));
  w.one(p + "pipeline_fps", "gauge", "Pairs processed per second over the last status period.",
        s.fps);
  w.one(p + "camera_up", "gauge", "1 while the camera delivers frames.", s.camera_ok ? 1 : 0);
  w.one(p + "link_up", "gauge", "1 while the serial link to the arm controller is up.",
        s.link_up ? 1 : 0);
  w.one(p + "link_frames_rx_total", "counter", "Frames received on the serial link.",
        double(s.link.frames_rx));
  w.one(p + "link_frames_tx_total", "counter", "Frames sent on the serial link.",
        double(s.link.frames_tx));
  w.one(p + "link_retransmits_total", "counter", "Commands sent again for want of an answer.",
        double(s.link.retransmits));
  w.one(p + "link_rx_errors_total", "counter", "Frames received damaged on the serial link.",
        double(s.link.rx_errors));
  w.head(p + "grasps_total", "counter", "Grasps over, by result.");
  w.out << p << "grasps_total{result=\"succeeded\"} " << s.succeeded << "\n";
  w.out << p << "grasps_total{result=\"failed\"} " << s.failed << "\n";
  w.head(p + "cell_state", "gauge", "1 for the state the cell is in.");
  for (const char* st :
       {"idle", "search", "locate", "check", "grasp", "monitor", "done", "stopped", "estop"})
    w.out << p << "cell_state{state=\"" << st << "\"} " << (s.state == st ? 1 : 0) << "\n";

  const std::string h = p + "stage_latency_seconds";
  w.head(h, "histogram", "Latency of each pipeline stage.");
  for (const auto& [stage, st] : s.stages) {
    long cum = 0;
    for (size_t i = 0; i < daemon::kBucketsMs.size(); ++i) {
      cum += st.counts[i];
      w.out << h << "_bucket{stage=\"" << stage << "\",le=\"" << num(daemon::kBucketsMs[i] / 1e3)
            << "\"} " << cum << "\n";
    }
    w.out << h << "_bucket{stage=\"" << stage << "\",le=\"+Inf\"} " << st.n << "\n";
    w.out << h << "_sum{stage=\"" << stage << "\"} " << num(st.sum_ms / 1e3) << "\n";
    w.out << h << "_count{stage=\"" << stage << "\"} " << st.n << "\n";
  }

  w.head(p + "web_clients", "gauge", "Open streaming connections of the web view.");
  w.out << p << "web_clients{kind=\"stream\"} " << web.stream_clients << "\n";
  w.out << p << "web_clients{kind=\"events\"} " << web.event_clients << "\n";
  w.one(p + "web_jpeg_frames_total", "counter", "Frames encoded for /stream.mjpg.",
        double(web.jpeg_frames));
  w.one(p + "web_requests_total", "counter", "HTTP requests answered by the web view.",
        double(web.requests));
  return w.out.str();
}

}  // namespace sg::web
