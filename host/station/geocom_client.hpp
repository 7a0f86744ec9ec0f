// The GeoCOM request/reply engine over a serial line (sg::link::SerialTransport, i.e.
// libserialport, or termios on a pseudo-terminal).
//
// One call at a time:
//   1. whatever is waiting on the line (late replies, noise) is read, discarded and logged
//      (this costs up to 1 ms per call: SerialTransport has no non-blocking read);
//   2. the request is sent with the next transaction id (1, 2, ... 7, 1, ...);
//   3. lines are read until the reply with that id arrives or the call's timeout expires.
//      A line that is not a reply, or a reply with another id, is discarded and logged, never
//      taken for the answer. Garbage before "%R1P," on a line is cut off and logged.
// Errors: StationError (no port, port vanished, no reply in time: "TMC_GetAngle5: no reply
// from /dev/ttyUSB0 within 1000 ms (...)"). The reply's return code is the caller's business
// (total_station.hpp turns it into values, warnings or a ReturnCodeError).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "station/geocom_reply.hpp"
#include "station/line_splitter.hpp"

namespace sg::link {
class SerialTransport;
}

namespace sg::station {

// One procedure: its name (for messages), its RPC number and how long its reply may take.
struct CallSpec {
  const char* name;
  int rpc;
  unsigned timeout_ms;
};

using LogSink = std::function<void(const std::string&)>;

struct ClientOptions {
  int baud = 115200;
  LogSink log;                 // discarded lines and other remarks; nullptr = stderr
  double timeout_scale = 1.0;  // multiplies every call's timeout (slow links, tests)
};

class GeoComClient {
 public:
  // Opens the port. Throws StationError ("serial port X: no such device ...").
  GeoComClient(const std::string& port, const ClientOptions& options = {});
  ~GeoComClient();
  GeoComClient(const GeoComClient&) = delete;
  GeoComClient& operator=(const GeoComClient&) = delete;

  // Sends the request and returns the matching reply (any return code).
  Reply call(const CallSpec& spec, const std::vector<std::string>& params = {});

  const std::string& port() const { return port_; }
  // Lines discarded so far (not replies, or wrong transaction id), for tests and diagnostics.
  size_t discarded() const { return discarded_; }

 private:
  void log(const std::string& what);
  void discard(const std::string& line, const std::string& why);
  void drain();
  int next_trid();

  std::unique_ptr<link::SerialTransport> io_;
  std::string port_;
  ClientOptions opt_;
  LineSplitter lines_;
  int trid_ = 0;
  size_t discarded_ = 0;
};

}  // namespace sg::station
