// The overview-camera channel of station-emu: frames over a Unix-domain stream socket.
//
// The client asks for one frame at a time; the emulator renders what the telescope points at
// at the moment the request arrives and answers with a header and the pixels. All integers
// and doubles little-endian.
//
//   request  (8 bytes)   0 "SGCR"   4 u32 version = 1
//   frame header (72 bytes)
//             0 "SGCF"                     4 u32 version = 1
//             8 u64 index (0, 1, ...)     16 f64 t: emulator time of exposure (s)
//            24 f64 hz, 32 f64 v: the instrument's angle reading at exposure (rad, with noise)
//            40 f64 hz_true, 48 f64 v_true: the true pointing (rad; simulation ground truth)
//            56 u32 width   60 u32 height   64 u32 channels (3 = 8-bit BGR)
//            68 u32 payload bytes (= width * height * channels)
//   pixels   payload bytes, rows top to bottom, no padding
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace sg::station {

inline constexpr size_t kCameraRequestBytes = 8;
inline constexpr size_t kCameraHeaderBytes = 72;
inline constexpr uint32_t kCameraProtocolVersion = 1;

struct CameraFrameHeader {
  uint64_t index = 0;
  double t = 0;
  double hz = 0, v = 0;
  double hz_true = 0, v_true = 0;
  uint32_t width = 0, height = 0, channels = 3;
  uint32_t payload_bytes = 0;
};

struct CameraFrame {
  CameraFrameHeader header;
  cv::Mat image;  // CV_8UC3, BGR
};

std::array<uint8_t, kCameraRequestBytes> encode_camera_request();
bool is_camera_request(const uint8_t* bytes);  // kCameraRequestBytes bytes

std::array<uint8_t, kCameraHeaderBytes> encode_camera_header(const CameraFrameHeader& h);
// nullopt (and *why) when the magic, the version or the sizes are wrong.
std::optional<CameraFrameHeader> decode_camera_header(const uint8_t* bytes, std::string* why);

}  // namespace sg::station
