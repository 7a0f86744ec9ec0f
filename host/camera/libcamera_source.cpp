#include "camera/libcamera_source.hpp"

#include "camera/files_source.hpp"
#include "camera/frame_pairer.hpp"

#include <libcamera/camera.h>
#include <libcamera/camera_manager.h>
#include <libcamera/control_ids.h>
#include <libcamera/controls.h>
#include <libcamera/formats.h>
#include <libcamera/framebuffer_allocator.h>
#include <libcamera/logging.h>
#include <libcamera/property_ids.h>
#include <libcamera/request.h>
#include <libcamera/stream.h>
#include <opencv2/imgproc.hpp>

#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <mutex>
#include <stdexcept>

namespace sg::camera {
namespace lc = libcamera;

namespace {

// libcamera logs an INFO banner per camera manager to stderr; keep the daemon's output to
// warnings unless the user asks for more with LIBCAMERA_LOG_LEVELS.
void quiet_logging() {
  if (std::getenv("LIBCAMERA_LOG_LEVELS") == nullptr) lc::logSetLevel("Camera", "WARN");
}

std::string location_name(int32_t loc) {
  switch (loc) {
    case lc::properties::CameraLocationFront:
      return "front";
    case lc::properties::CameraLocationBack:
      return "back";
    case lc::properties::CameraLocationExternal:
      return "external";
    default:
      return "";
  }
}

CameraInfo info_of(const lc::Camera& cam) {
  CameraInfo i;
  i.id = cam.id();
  const lc::ControlList& p = cam.properties();
  if (auto m = p.get(lc::properties::Model)) i.model = *m;
  if (auto l = p.get(lc::properties::Location)) i.location = location_name(*l);
  return i;
}

std::unique_ptr<lc::CameraManager> start_manager() {
  auto cm = std::make_unique<lc::CameraManager>();
  quiet_logging();  // after the manager exists: it sets up libcamera's logger
  if (const int r = cm->start(); r != 0)
    throw std::runtime_error("camera libcamera: cannot start the camera manager (error " +
                             std::to_string(r) + ")");
  return cm;
}

// One mmap'ed dmabuf plane.
struct Mapping {
  void* base = MAP_FAILED;
  std::size_t length = 0;
  unsigned offset = 0;
};

}  // namespace

std::vector<CameraInfo> list_libcamera_cameras() {
  auto cm = start_manager();
  std::vector<CameraInfo> out;
  for (const auto& c : cm->cameras()) out.push_back(info_of(*c));
  cm->stop();
  return out;
}

int find_camera(const std::string& wanted, const std::vector<CameraInfo>& found) {
  for (std::size_t i = 0; i < found.size(); ++i)
    if (found[i].id == wanted) return static_cast<int>(i);
  if (!wanted.empty() && wanted.find_first_not_of("0123456789") == std::string::npos &&
      wanted.size() < 4) {
    const int idx = std::stoi(wanted);
    if (idx < static_cast<int>(found.size())) return idx;
  }
  return -1;
}

std::string missing_camera_message(const std::string& wanted, const std::string& role,
                                   const std::vector<CameraInfo>& found) {
  std::string m =
      "camera libcamera: camera '" + wanted + "' (" + role + ") not found; cameras found: ";
  if (found.empty()) return m + "none";
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (i) m += ", ";
    m += std::to_string(i) + ": " + found[i].id;
    if (!found[i].model.empty() || !found[i].location.empty())
      m += " (" + found[i].model + (found[i].location.empty() ? "" : " " + found[i].location) + ")";
  }
  return m;
}

struct LibcameraSource::Impl {
  struct Eye {
    std::string role;  // "left", "right" or "stereo"
    std::shared_ptr<lc::Camera> cam;
    std::unique_ptr<lc::CameraConfiguration> cfg;
    std::unique_ptr<lc::FrameBufferAllocator> alloc;
    std::vector<std::unique_ptr<lc::Request>> requests;
    std::map<const lc::FrameBuffer*, Mapping> maps;
    lc::Stream* stream = nullptr;
    bool acquired = false;
    bool started = false;
  };

  CameraConfig config;
  std::unique_ptr<lc::CameraManager> cm;
  std::deque<Eye> eyes;  // deque: stable addresses for the callbacks
  std::mutex mutex;
  std::condition_variable cond;
  FramePairer pairer;
  std::deque<StereoFrame> stereo_ready;  // side_by_side frames
  std::string error;
  uint64_t index = 0;
  uint64_t warned = 0;

  explicit Impl(const CameraConfig& c)
      : config(c),
        pairer(static_cast<int64_t>(std::max(c.max_skew_s, 0.5 / c.fps) * 1e9),
               static_cast<int64_t>(c.max_skew_s * 1e9)) {}

  ~Impl() {
    for (auto& e : eyes) {
      if (e.started) e.cam->stop();
      if (e.cam) e.cam->requestCompleted.disconnect();
      e.requests.clear();
      for (auto& [buf, m] : e.maps)
        if (m.base != MAP_FAILED) munmap(m.base, m.length);
      if (e.alloc && e.stream) e.alloc->free(e.stream);
      e.alloc.reset();
      if (e.acquired) e.cam->release();
      e.cam.reset();
    }
    eyes.clear();
    if (cm) cm->stop();
  }

  void open_eye(const std::string& wanted, const std::string& role,
                const std::vector<CameraInfo>& found) {
    const int idx = find_camera(wanted, found);
    if (idx < 0) throw std::runtime_error(missing_camera_message(wanted, role, found));
    Eye& e = eyes.emplace_back();
    e.role = role;
    e.cam = cm->get(found[static_cast<std::size_t>(idx)].id);
    if (!e.cam) throw std::runtime_error(missing_camera_message(wanted, role, found));
    if (e.cam->acquire() != 0)
      throw std::runtime_error("camera libcamera: camera '" + e.cam->id() + "' (" + role +
                               ") is busy");
    e.acquired = true;

    e.cfg = e.cam->generateConfiguration({lc::StreamRole::Viewfinder});
    if (!e.cfg || e.cfg->empty())
      throw std::runtime_error("camera libcamera: camera '" + e.cam->id() +
                               "' offers no viewfinder stream");
    lc::StreamConfiguration& sc = e.cfg->at(0);
    const bool sbs = config.layout == Layout::side_by_side;
    if (config.width > 0)
      sc.size = lc::Size(static_cast<unsigned>(sbs ? 2 * config.width : config.width),
                         static_cast<unsigned>(config.height));
    sc.pixelFormat = config.grey ? lc::formats::YUV420 : lc::formats::RGB888;
    sc.bufferCount = 4;
    if (e.cfg->validate() == lc::CameraConfiguration::Invalid)
      throw std::runtime_error("camera libcamera: camera '" + e.cam->id() + "' cannot deliver " +
                               sc.toString());
    const lc::PixelFormat f = sc.pixelFormat;
    if (f != lc::formats::RGB888 && f != lc::formats::XRGB8888 && f != lc::formats::YUV420 &&
        f != lc::formats::R8)
      throw std::runtime_error("camera libcamera: camera '" + e.cam->id() +
                               "' offers pixel format " + f.toString() +
                               " (need RGB888, XRGB8888, YUV420 or R8)");
    if (e.cam->configure(e.cfg.get()) != 0)
      throw std::runtime_error("camera libcamera: cannot configure camera '" + e.cam->id() +
                               "' as " + sc.toString());
    e.stream = sc.stream();

    e.alloc = std::make_unique<lc::FrameBufferAllocator>(e.cam);
    if (e.alloc->allocate(e.stream) < 0)
      throw std::runtime_error("camera libcamera: cannot allocate buffers for camera '" +
                               e.cam->id() + "'");
    for (const auto& buf : e.alloc->buffers(e.stream)) {
      const lc::FrameBuffer::Plane& p = buf->planes()[0];
      Mapping m;
      m.offset = p.offset;
      m.length = p.offset + p.length;
      m.base = mmap(nullptr, m.length, PROT_READ, MAP_SHARED, p.fd.get(), 0);
      if (m.base == MAP_FAILED)
        throw std::runtime_error("camera libcamera: cannot map a buffer of camera '" + e.cam->id() +
                                 "'");
      e.maps[buf.get()] = m;
      auto req = e.cam->createRequest(e.requests.size());
      if (!req || req->addBuffer(e.stream, buf.get()) != 0)
        throw std::runtime_error("camera libcamera: cannot create a request for camera '" +
                                 e.cam->id() + "'");
      e.requests.push_back(std::move(req));
    }
  }

  void start_eye(Eye& e) {
    lc::ControlList ctrls;
    const int64_t frame_us = static_cast<int64_t>(std::llround(1e6 / config.fps));
    const std::array<int64_t, 2> limits{frame_us, frame_us};
    ctrls.set(lc::controls::FrameDurationLimits, lc::Span<const int64_t, 2>(limits));
    if (config.exposure_s > 0) {
      ctrls.set(lc::controls::AeEnable, false);
      ctrls.set(lc::controls::ExposureTime,
                static_cast<int32_t>(std::llround(config.exposure_s * 1e6)));
    }
    if (config.analogue_gain > 0)
      ctrls.set(lc::controls::AnalogueGain, static_cast<float>(config.analogue_gain));
    e.cam->requestCompleted.connect(this, [this, &e](lc::Request* r) { on_complete(e, r); });
    if (e.cam->start(&ctrls) != 0)
      throw std::runtime_error("camera libcamera: cannot start camera '" + e.cam->id() + "'");
    e.started = true;
    for (auto& r : e.requests)
      if (e.cam->queueRequest(r.get()) != 0)
        throw std::runtime_error("camera libcamera: cannot queue a request on camera '" +
                                 e.cam->id() + "'");
  }

  cv::Mat to_mat(const Eye& e, const lc::FrameBuffer* buf) const {
    const lc::StreamConfiguration& sc = e.cfg->at(0);
    const Mapping& m = e.maps.at(buf);
    auto* data = static_cast<uint8_t*>(m.base) + m.offset;
    const int w = static_cast<int>(sc.size.width), h = static_cast<int>(sc.size.height);
    const std::size_t stride = sc.stride;
    cv::Mat out;
    if (sc.pixelFormat == lc::formats::RGB888) {  // libcamera RGB888 is B,G,R in memory
      out = cv::Mat(h, w, CV_8UC3, data, stride).clone();
    } else if (sc.pixelFormat == lc::formats::XRGB8888) {
      cv::cvtColor(cv::Mat(h, w, CV_8UC4, data, stride), out, cv::COLOR_BGRA2BGR);
    } else {  // YUV420 (Y plane first) or R8: grey
      out = cv::Mat(h, w, CV_8UC1, data, stride).clone();
    }
    if (config.grey && out.channels() == 3) cv::cvtColor(out, out, cv::COLOR_BGR2GRAY);
    if (!config.grey && out.channels() == 1) cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
    return out;
  }

  // Runs on libcamera's thread.
  void on_complete(Eye& e, lc::Request* r) {
    if (r->status() == lc::Request::RequestCancelled) return;
    const lc::FrameBuffer* buf = r->findBuffer(e.stream);
    if (r->status() != lc::Request::RequestComplete || buf == nullptr ||
        buf->metadata().status != lc::FrameMetadata::FrameSuccess) {
      std::lock_guard lock(mutex);
      error =
          "camera libcamera: camera '" + e.cam->id() + "' (" + e.role + ") reported a failed frame";
      cond.notify_all();
      return;
    }
    int64_t t = static_cast<int64_t>(buf->metadata().timestamp);
    if (auto st = r->metadata().get(lc::controls::SensorTimestamp)) t = *st;
    cv::Mat img = to_mat(e, buf);
    r->reuse(lc::Request::ReuseBuffers);
    e.cam->queueRequest(r);

    std::lock_guard lock(mutex);
    if (e.role == "stereo") {
      auto [lh, rh] = split_side_by_side(img);
      StereoFrame f;
      f.left = lh.clone();
      f.right = rh.clone();
      f.t_left_ns = f.t_right_ns = t;
      stereo_ready.push_back(std::move(f));
      while (stereo_ready.size() > 2) stereo_ready.pop_front();  // drop the oldest rather than lag
    } else if (e.role == "left") {
      pairer.push_left({std::move(img), t});
    } else {
      pairer.push_right({std::move(img), t});
    }
    cond.notify_all();
  }

  std::optional<StereoFrame> take_locked() {
    if (!stereo_ready.empty()) {
      StereoFrame f = std::move(stereo_ready.front());
      stereo_ready.pop_front();
      return f;
    }
    const uint64_t warnings_before = pairer.stats().skew_warnings;
    auto p = pairer.pop();
    if (!p) return std::nullopt;
    if (pairer.stats().skew_warnings != warnings_before && warned++ % 100 == 0)
      std::fprintf(
          stderr,
          "camera libcamera: warning: left/right skew %.2f ms > max_skew_s %.2f ms (%llu so far)\n",
          static_cast<double>(p->skew_ns()) * 1e-6, config.max_skew_s * 1e3,
          static_cast<unsigned long long>(pairer.stats().skew_warnings));
    StereoFrame f;
    f.left = std::move(p->left.image);
    f.right = std::move(p->right.image);
    f.t_left_ns = p->left.t_ns;
    f.t_right_ns = p->right.t_ns;
    return f;
  }
};

std::string same_camera_message(const CameraConfig& config, const std::vector<CameraInfo>& found) {
  const int l = find_camera(config.left, found), r = find_camera(config.right, found);
  if (config.layout != Layout::pair || l < 0 || l != r) return "";
  return "camera libcamera: left '" + config.left + "' and right '" + config.right +
         "' name the same camera '" + found[static_cast<std::size_t>(l)].id + "'";
}

LibcameraSource::LibcameraSource(const CameraConfig& config)
    : impl_(std::make_unique<Impl>(config)) {
  validate(config, "camera libcamera");
  impl_->cm = start_manager();
  std::vector<CameraInfo> found;
  for (const auto& c : impl_->cm->cameras()) found.push_back(info_of(*c));
  if (config.layout == Layout::side_by_side) {
    impl_->open_eye(config.left.empty() ? "0" : config.left, "stereo", found);
  } else {
    if (const std::string same = same_camera_message(config, found); !same.empty())
      throw std::runtime_error(same);
    impl_->open_eye(config.left, "left", found);
    impl_->open_eye(config.right, "right", found);
  }
  for (auto& e : impl_->eyes) impl_->start_eye(e);
}

LibcameraSource::~LibcameraSource() = default;

std::string LibcameraSource::describe() const {
  std::string d = "libcamera";
  for (const auto& e : impl_->eyes) {
    d.append(" ").append(e.role).append("=").append(e.cam->id());
    d.append(" ").append(e.cfg->at(0).toString());
  }
  return d;
}

std::optional<StereoFrame> LibcameraSource::next(std::chrono::milliseconds timeout) {
  std::unique_lock lock(impl_->mutex);
  std::optional<StereoFrame> f;
  impl_->cond.wait_for(lock, timeout, [&] {
    if (!impl_->error.empty()) return true;
    f = impl_->take_locked();
    return f.has_value();
  });
  if (!impl_->error.empty()) throw std::runtime_error(impl_->error);
  if (f) f->index = impl_->index++;
  return f;
}

}  // namespace sg::camera
