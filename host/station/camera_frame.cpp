#include "station/camera_frame.hpp"

#include <bit>
#include <cstring>

namespace sg::station {
namespace {
static_assert(std::endian::native == std::endian::little, "the camera channel is little-endian");

template <class T>
void put(uint8_t* at, T v) {
  std::memcpy(at, &v, sizeof v);
}
template <class T>
T get(const uint8_t* at) {
  T v;
  std::memcpy(&v, at, sizeof v);
  return v;
}
constexpr uint32_t kMaxSide = 8192;
}  // namespace

std::array<uint8_t, kCameraRequestBytes> encode_camera_request() {
  std::array<uint8_t, kCameraRequestBytes> b{};
  std::memcpy(b.data(), "SGCR", 4);
  put(b.data() + 4, kCameraProtocolVersion);
  return b;
}

bool is_camera_request(const uint8_t* bytes) {
  return std::memcmp(bytes, "SGCR", 4) == 0 && get<uint32_t>(bytes + 4) == kCameraProtocolVersion;
}

std::array<uint8_t, kCameraHeaderBytes> encode_camera_header(const CameraFrameHeader& h) {
  std::array<uint8_t, kCameraHeaderBytes> b{};
  uint8_t* p = b.data();
  std::memcpy(p, "SGCF", 4);
  put(p + 4, kCameraProtocolVersion);
  put(p + 8, h.index);
  put(p + 16, h.t);
  put(p + 24, h.hz);
  put(p + 32, h.v);
  put(p + 40, h.hz_true);
  put(p + 48, h.v_true);
  put(p + 56, h.width);
  put(p + 60, h.height);
  put(p + 64, h.channels);
  put(p + 68, h.payload_bytes);
  return b;
}

std::optional<CameraFrameHeader> decode_camera_header(const uint8_t* p, std::string* why) {
  auto fail = [&](const char* w) -> std::optional<CameraFrameHeader> {
    if (why) *why = w;
    return std::nullopt;
  };
  if (std::memcmp(p, "SGCF", 4) != 0) return fail("no SGCF magic");
  if (get<uint32_t>(p + 4) != kCameraProtocolVersion) return fail("unknown protocol version");
  CameraFrameHeader h;
  h.index = get<uint64_t>(p + 8);
  h.t = get<double>(p + 16);
  h.hz = get<double>(p + 24);
  h.v = get<double>(p + 32);
  h.hz_true = get<double>(p + 40);
  h.v_true = get<double>(p + 48);
  h.width = get<uint32_t>(p + 56);
  h.height = get<uint32_t>(p + 60);
  h.channels = get<uint32_t>(p + 64);
  h.payload_bytes = get<uint32_t>(p + 68);
  if (h.width == 0 || h.height == 0 || h.width > kMaxSide || h.height > kMaxSide)
    return fail("image size out of range");
  if (h.channels != 3) return fail("only 3-channel BGR frames are supported");
  if (uint64_t(h.width) * h.height * h.channels != h.payload_bytes)
    return fail("payload size does not match width x height x channels");
  return h;
}

}  // namespace sg::station
