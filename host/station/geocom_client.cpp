#include "station/geocom_client.hpp"

#include <chrono>
#include <cstdio>

#include "link/serial_transport.hpp"
#include "station/geocom_request.hpp"
#include "station/station_error.hpp"

namespace sg::station {
namespace {
constexpr int kMaxTrId = 7;

std::string printable(const std::string& s) {
  std::string o;
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      o.push_back(c);
    } else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", u);
      o += b;
    }
    if (o.size() > 120) return o + "...";
  }
  return o;
}
}  // namespace

GeoComClient::GeoComClient(const std::string& port, const ClientOptions& options)
    : port_(port), opt_(options) {
  try {
    io_ = std::make_unique<link::SerialTransport>(port, options.baud);
  } catch (const link::LinkError& e) {
    throw StationError(e.what());
  }
}

GeoComClient::~GeoComClient() = default;

void GeoComClient::log(const std::string& what) {
  if (opt_.log) {
    opt_.log(what);
  } else {
    std::fprintf(stderr, "station %s: %s\n", port_.c_str(), what.c_str());
  }
}

void GeoComClient::discard(const std::string& line, const std::string& why) {
  ++discarded_;
  log("discarded '" + printable(line) + "': " + why);
}

int GeoComClient::next_trid() {
  trid_ = trid_ % kMaxTrId + 1;
  return trid_;
}

void GeoComClient::drain() {
  uint8_t buf[256];
  try {
    // 1 ms, not 0: libserialport reads with timeout 0 wait forever.
    for (size_t n; (n = io_->read(buf, sizeof buf, 1)) > 0;)
      for (const Line& l : lines_.push(buf, n)) discard(l.text, "arrived between calls");
  } catch (const link::LinkError& e) {
    throw StationError(e.what());
  }
  if (!lines_.partial().empty()) discard(lines_.partial(), "unfinished line before a request");
  lines_.clear();
}

Reply GeoComClient::call(const CallSpec& spec, const std::vector<std::string>& params) {
  using Clock = std::chrono::steady_clock;
  drain();
  const int id = next_trid();
  const std::string req = format_request({spec.rpc, id, params});
  const unsigned timeout_ms = unsigned(spec.timeout_ms * opt_.timeout_scale);
  try {
    io_->write(reinterpret_cast<const uint8_t*>(req.data()), req.size(), timeout_ms);
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    uint8_t buf[256];
    while (true) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) break;
      const size_t n = io_->read(buf, sizeof buf, unsigned(left));
      for (const Line& l : lines_.push(buf, n)) {
        if (l.overlong) {
          discard(l.text, "line too long, not a reply");
          continue;
        }
        std::string text = l.text;
        // Noise before the start of a reply: cut it off, then parse strictly.
        if (const size_t at = text.find("%R1P,"); at != std::string::npos && at > 0) {
          discard(text.substr(0, at), "garbage before a reply");
          text.erase(0, at);
        }
        if (text.empty()) continue;  // a bare line end
        std::string why;
        const auto reply = parse_reply(text, &why);
        if (!reply) {
          discard(text, "not a GeoCOM reply: " + why);
          continue;
        }
        if (reply->trid != id) {
          discard(text, std::string(spec.name) + " waits for transaction id " + std::to_string(id) +
                            ", this is " + std::to_string(reply->trid));
          continue;
        }
        return *reply;
      }
    }
  } catch (const link::LinkError& e) {
    throw StationError(std::string(spec.name) + ": " + e.what());
  }
  throw StationError(std::string(spec.name) + ": no reply from " + port_ + " within " +
                     std::to_string(timeout_ms) +
                     " ms (instrument off, wrong baud rate, or not in GeoCOM mode?)");
}

}  // namespace sg::station
