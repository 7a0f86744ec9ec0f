#include "station/camera_client.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "station/station_error.hpp"

namespace sg::station {

CameraClient::CameraClient(const std::string& path) : path_(path) {
  sockaddr_un addr{};
  if (path.size() >= sizeof addr.sun_path)
    throw StationError("camera socket " + path + ": path too long");
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw StationError("camera socket " + path + ": " + std::strerror(errno));
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw StationError("camera socket " + path + ": cannot connect: " + why +
                       " (is station-emu running with --camera-socket?)");
  }
}

CameraClient::~CameraClient() {
  if (fd_ >= 0) ::close(fd_);
}

void CameraClient::read_exact(uint8_t* out, size_t n,
                              std::chrono::steady_clock::time_point deadline) {
  size_t done = 0;
  while (done < n) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    if (left <= 0) throw StationError("camera socket " + path_ + ": no frame in time");
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, int(left));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw StationError("camera socket " + path_ + ": " + std::strerror(errno));
    if (r == 0) continue;
    const ssize_t got = ::recv(fd_, out + done, n - done, 0);
    if (got == 0) throw StationError("camera socket " + path_ + ": the emulator closed it");
    if (got < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw StationError("camera socket " + path_ + ": " + std::strerror(errno));
    }
    done += size_t(got);
  }
}

CameraFrame CameraClient::grab(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const auto req = encode_camera_request();
  if (::send(fd_, req.data(), req.size(), MSG_NOSIGNAL) != ssize_t(req.size()))
    throw StationError("camera socket " + path_ +
                       ": cannot send the request: " + std::strerror(errno));
  uint8_t head[kCameraHeaderBytes];
  read_exact(head, sizeof head, deadline);
  std::string why;
  const auto h = decode_camera_header(head, &why);
  if (!h) throw StationError("camera socket " + path_ + ": bad frame header: " + why);
  CameraFrame f;
  f.header = *h;
  f.image.create(int(h->height), int(h->width), CV_8UC3);
  read_exact(f.image.data, h->payload_bytes, deadline);
  return f;
}

}  // namespace sg::station
