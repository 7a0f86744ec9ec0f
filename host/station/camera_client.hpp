// The host side of station-emu's overview camera (camera_frame.hpp): connect to the socket,
// grab a frame of what the telescope points at now. A camera backend for the tracking loop.
// Errors: StationError, one line naming the socket and the cause.
#pragma once

#include <chrono>
#include <string>

#include "station/camera_frame.hpp"

namespace sg::station {

class CameraClient {
 public:
  // Connects to the Unix-domain socket at `path` (station-emu --camera-socket).
  explicit CameraClient(const std::string& path);
  ~CameraClient();
  CameraClient(const CameraClient&) = delete;
  CameraClient& operator=(const CameraClient&) = delete;

  // Requests and receives one frame, waiting at most `timeout` for it.
  CameraFrame grab(std::chrono::milliseconds timeout = std::chrono::seconds(5));

  const std::string& path() const { return path_; }

 private:
  void read_exact(uint8_t* out, size_t n, std::chrono::steady_clock::time_point deadline);
  int fd_ = -1;
  std::string path_;
};

}  // namespace sg::station
