#include "camera_server.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "station/camera_frame.hpp"

namespace sg::station_emu {

namespace {
bool send_all(int fd, const uint8_t* p, size_t n) {
  while (n > 0) {
    const ssize_t w = ::send(fd, p, n, MSG_NOSIGNAL);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= size_t(w);
  }
  return true;
}
}  // namespace

CameraServer::CameraServer(const std::string& path, const OverviewCamera& camera,
                           const EdmSpec& noise, std::function<Pointing()> pointing, uint64_t seed)
    : path_(path), camera_(camera), noise_(noise), pointing_(std::move(pointing)), rng_(seed) {
  sockaddr_un addr{};
  if (path.size() >= sizeof addr.sun_path)
    throw std::runtime_error("camera socket " + path + ": path too long");
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0)
    throw std::runtime_error("camera socket " + path + ": " + std::strerror(errno));
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  ::unlink(path.c_str());
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(listen_fd_, 4) != 0) {
    const std::string why = std::strerror(errno);
    ::close(listen_fd_);
    throw std::runtime_error("camera socket " + path + ": cannot listen: " + why);
  }
  thread_ = std::thread([this] { run(); });
}

CameraServer::~CameraServer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  ::close(listen_fd_);
  ::unlink(path_.c_str());
}

void CameraServer::run() {
  while (!stop_) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    try {
      serve(fd);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "station-emu: camera: %s\n", e.what());
    }
    ::close(fd);
  }
}

void CameraServer::serve(int fd) {
  uint8_t req[station::kCameraRequestBytes];
  size_t have = 0;
  while (!stop_) {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, 100);
    if (r < 0 && errno != EINTR) return;
    if (r <= 0) continue;
    const ssize_t n = ::recv(fd, req + have, sizeof req - have, 0);
    if (n <= 0) return;  // client gone
    have += size_t(n);
    if (have < sizeof req) continue;
    have = 0;
    if (!station::is_camera_request(req)) return;  // not our protocol: hang up
    // The exposure instant: the next one the camera's frame rate allows, the pointing then;
    // the image shows the scene at that time.
    if (const double fps = camera_.spec().fps; fps > 0 && index_ > 0) {
      const auto next =
          last_exposure_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(1.0 / fps));
      std::this_thread::sleep_until(next);
    }
    last_exposure_ = std::chrono::steady_clock::now();
    const Pointing at = pointing_();
    const cv::Mat img = camera_.render(at.t, at.hz, at.v, index_);
    station::CameraFrameHeader h;
    h.index = index_++;
    h.t = at.t;
    h.hz = wrap_2pi(angle_reading(noise_, at.hz, rng_));
    h.v = wrap_2pi(angle_reading(noise_, at.v, rng_));
    h.hz_true = at.hz;
    h.v_true = at.v;
    h.width = uint32_t(img.cols);
    h.height = uint32_t(img.rows);
    h.channels = 3;
    h.payload_bytes = uint32_t(img.total() * img.elemSize());
    const auto head = station::encode_camera_header(h);
    const cv::Mat packed = img.isContinuous() ? img : img.clone();
    if (!send_all(fd, head.data(), head.size()) || !send_all(fd, packed.data, h.payload_bytes))
      return;
  }
}

}  // namespace sg::station_emu
