// The cell's metrics in the Prometheus text exposition format (version 0.0.4), for GET /metrics:
// frames, drops, fps, camera and link state, link counters (retransmits, ...), grasps succeeded
// and failed, the cell state, and per-stage latency histograms in seconds (cumulative
// `_bucket{le=...}` over daemon::kBucketsMs, `+Inf`, `_sum`, `_count`).
//
//   std::string body = sg::web::prometheus_text(status, {clients, jpeg_frames});
#pragma once

#include <cstdint>
#include <string>

#include "daemon/cell_observer.hpp"

namespace sg::web {

struct WebCounters {
  int stream_clients = 0, event_clients = 0;  // open /stream.mjpg and /events connections
  uint64_t jpeg_frames = 0;                   // frames encoded for the stream
  uint64_t requests = 0;                      // HTTP requests answered
};

std::string prometheus_text(const daemon::CellStatus& status, const WebCounters& web);

}  // namespace sg::web
