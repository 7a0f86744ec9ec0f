// `stereograsp track`: image-based target tracking (host/track, the IATS paper).
//
//   track teach IMAGE --crop X,Y,W,H -o target.yaml [--detector surf --descriptor freak] [--json]
//   track video --target target.yaml VIDEO_OR_GLOB [-o annotated.mp4] [--fps 30] [--json]
//   track run --station PORT --camera CONFIG --target target.yaml --log track.csv [...]
//   track grab --camera CONFIG -o frame.png [--json]
//
// Exit status: 0 done; 1 a failure while running (an unreadable frame, a station that stops
// answering); 2 bad input (a missing or unreadable file, an empty or featureless crop).
#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "image_list.hpp"
#include "station/camera_client.hpp"
#include "station/station_error.hpp"
#include "station/total_station.hpp"
#include "track/camera_config.hpp"
#include "track/target.hpp"
#include "track/tracker.hpp"
#include "track/tracking_loop.hpp"

namespace {

namespace st = sg::track;
namespace sf = sg::features;
using sg::cli::Failure;

struct TrackArgs {
  // teach
  std::string image, crop, out, detector = "surf", descriptor = "freak";
  // video
  std::string target, input, model = "affine";
  double fps = 30;
  bool json = false;
  // run
  std::string station, camera, log;
  int baud = 115200, frames = 0;
  double duration_s = 10, max_speed = 0.5;
  st::LoopOptions loop;  // the distance step's settings
  std::string face = "plumb";
};

cv::Rect parse_crop(const std::string& s) {
  std::vector<int> v;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');) {
    size_t used = 0;
    try {
      v.push_back(std::stoi(t, &used));
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != t.size()) {
      v.clear();
      break;
    }
  }
  if (v.size() != 4)
    throw Failure("--crop '" + s + "': need X,Y,W,H (four comma-separated integers, px)", 2);
  return {v[0], v[1], v[2], v[3]};
}

nlohmann::json point_json(const cv::Point2f& p) {
  return {p.x, p.y};
}

nlohmann::json corners_json(const std::array<cv::Point2f, 4>& c) {
  nlohmann::json j = nlohmann::json::array();
  for (const cv::Point2f& p : c) j.push_back(point_json(p));
  return j;
}

void teach(const TrackArgs& a) {
  if (a.out.empty()) throw Failure("-o/--out FILE is required (where to write the target)", 2);
  const cv::Rect crop = parse_crop(a.crop);
  if (!std::filesystem::exists(a.image)) throw Failure("image not found: " + a.image, 2);
  const cv::Mat img = cv::imread(a.image, cv::IMREAD_COLOR);
  if (img.empty()) throw Failure("empty or unreadable image: " + a.image, 2);
  st::TeachOptions o;
  o.detector = *sf::parse_detector(a.detector);
  o.descriptor = *sf::parse_descriptor(a.descriptor);
  st::Target t;
  try {
    t = st::teach(img, crop, o);
  } catch (const std::invalid_argument& e) {  // an unsupported detector/descriptor pair
    throw Failure(e.what(), 2);
  } catch (const st::TeachError& e) {
    throw Failure(a.image + ": " + e.what(), 2);
  }
  try {
    st::save_target(t, a.out);
  } catch (const std::runtime_error& e) {
    throw Failure(e.what(), 1);
  }
  if (a.json) {
    nlohmann::json j{{"target", a.out},
                     {"detector", a.detector},
                     {"descriptor", a.descriptor},
                     {"keypoints", t.keypoints.size()},
                     {"crop", {crop.x, crop.y, crop.width, crop.height}},
                     {"centre_px", point_json(t.centre)},
                     {"corners_px", corners_json(t.corners)}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("taught %zu %s+%s features of %s crop %s -> %s\n", t.keypoints.size(),
                a.detector.c_str(), a.descriptor.c_str(), a.image.c_str(), a.crop.c_str(),
                a.out.c_str());
  }
}

// Frames of a video file, or of a list of images (glob, folder or comma-separated list).
class FrameInput {
 public:
  FrameInput(const std::string& spec, double fps) : fps_(fps) {
    namespace fs = std::filesystem;
    const bool listy = spec.find_first_of("*?[,") != std::string::npos || fs::is_directory(spec);
    if (!listy) {
      if (!fs::exists(spec)) throw Failure("video not found: " + spec, 2);
      if (is_image(spec)) {
        images_ = {spec};
        return;
      }
      try {
        // FFmpeg alone: a file it cannot read is unreadable (no GStreamer pipeline guesses).
        cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
        video_.open(spec, cv::CAP_FFMPEG);
      } catch (const cv::Exception&) {
      }
      if (!video_.isOpened()) throw Failure("unreadable video: " + spec, 2);
      const double f = video_.get(cv::CAP_PROP_FPS);
      if (f > 0 && f < 1000) fps_ = f;
      return;
    }
    try {
      images_ = sg::cli::expand_images(spec, "images");
    } catch (const std::invalid_argument& e) {
      throw Failure(e.what(), 2);
    }
  }
  // The next frame and its time (s); false at the end.
  bool next(cv::Mat& frame, double& t, std::string& name) {
    if (video_.isOpened()) {
      bool ok = false;
      try {
        ok = video_.read(frame);
      } catch (const cv::Exception&) {
        ok = false;
      }
      if (!ok || frame.empty()) return false;
      t = index_++ / fps_;
      name = "frame " + std::to_string(index_ - 1);
      return true;
    }
    if (index_ >= images_.size()) return false;
    name = images_[index_];
    frame = cv::imread(name, cv::IMREAD_COLOR);
    if (frame.empty()) throw Failure("unreadable image: " + name, 2);
    t = index_++ / fps_;
    return true;
  }
  bool is_video() const { return video_.isOpened(); }
  double fps() const { return fps_; }

 private:
  static bool is_image(const std::string& p) {
    std::string e = std::filesystem::path(p).extension().string();
    std::transform(e.begin(), e.end(), e.begin(), ::tolower);
    return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".tif";
  }
  cv::VideoCapture video_;
  std::vector<std::string> images_;
  size_t index_ = 0;
  double fps_;
};

// Annotated output: a video (.mp4, .avi, ...) or an image sequence (a printf pattern, e.g.
// out/frame_%04d.png).
class Annotator {
 public:
  Annotator(const std::string& path, double fps) : path_(path), fps_(fps) {}
  void write(const cv::Mat& frame, const st::TrackResult& r) {
    if (path_.empty()) return;
    cv::Mat img = frame.clone();
    if (r.found) {
      std::vector<cv::Point> poly;
      for (const cv::Point2f& p : r.corners) poly.emplace_back(cvRound(p.x), cvRound(p.y));
      cv::polylines(img, poly, true, cv::Scalar(0, 255, 0), 2, cv::LINE_AA);
      cv::drawMarker(img, cv::Point(cvRound(r.centre.x), cvRound(r.centre.y)),
                     cv::Scalar(0, 0, 255), cv::MARKER_CROSS, 20, 2);
    } else {
      cv::putText(img, "target lost", {10, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.8,
                  cv::Scalar(0, 0, 255), 2);
    }
    cv::rectangle(img, r.region, cv::Scalar(255, 128, 0), 1);
    if (path_.find('%') != std::string::npos) {
      char name[4096];
      std::snprintf(name, sizeof name, path_.c_str(), static_cast<int>(r.frame));
      if (!imwrite_ok(name, img))
        throw Failure("cannot write annotated image " + std::string(name), 1);
      return;
    }
    if (!writer_.isOpened()) {
      const int fourcc = path_.ends_with(".avi") ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                                                 : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
      try {
        writer_.open(path_, fourcc, fps_, img.size());
      } catch (const cv::Exception&) {
      }
      if (!writer_.isOpened()) throw Failure("cannot write annotated video " + path_, 1);
    }
    writer_.write(img);
  }

 private:
  static bool imwrite_ok(const std::string& name, const cv::Mat& img) {
    try {
      return cv::imwrite(name, img);
    } catch (const cv::Exception&) {
      return false;
    }
  }
  std::string path_;
  double fps_;
  cv::VideoWriter writer_;
};

void video(const TrackArgs& a) {
  if (!(a.fps > 0)) throw Failure("--fps must be > 0", 2);
  st::Target target;
  try {
    target = st::load_target(a.target);
  } catch (const std::runtime_error& e) {
    throw Failure(e.what(), 2);
  }
  FrameInput in(a.input, a.fps);
  st::TrackOptions o;
  o.detect.model = a.model == "homography" ? sf::Model::homography : sf::Model::affine;
  st::Tracker tracker(std::move(target), o);
  Annotator out(a.out, in.fps());
  nlohmann::json frames = nlohmann::json::array();
  cv::Mat frame;
  double t = 0, sum_ms = 0, max_ms = 0;
  std::string name;
  int n = 0, found = 0;
  while (in.next(frame, t, name)) {
    const st::TrackResult r = tracker.step(frame, t);
    out.write(frame, r);
    ++n;
    found += r.found ? 1 : 0;
    sum_ms += r.time_ms;
    max_ms = std::max(max_ms, r.time_ms);
    frames.push_back({{"frame", r.frame},
                      {"found", r.found},
                      {"centre_px", r.found ? point_json(r.centre) : nlohmann::json(nullptr)},
                      {"corners_px", r.found ? corners_json(r.corners) : nlohmann::json(nullptr)},
                      {"inliers", r.inliers},
                      {"time_ms", r.time_ms}});
    if (!a.json) {
      if (r.found)
        std::printf("%s: found at %.2f, %.2f px, %d inliers, %.1f ms\n", name.c_str(), r.centre.x,
                    r.centre.y, r.inliers, r.time_ms);
      else
        std::printf("%s: not found, %.1f ms\n", name.c_str(), r.time_ms);
    }
  }
  if (n == 0) throw Failure("unreadable video: no frame could be read from " + a.input, 2);
  const double mean_ms = sum_ms / n;
  const nlohmann::json summary{{"frames", n},
                               {"found", found},
                               {"mean_ms", mean_ms},
                               {"max_ms", max_ms},
                               {"rate_hz", mean_ms > 0 ? 1000.0 / mean_ms : 0.0}};
  if (a.json) {
    std::printf("%s\n", nlohmann::json{{"frames", frames}, {"summary", summary}}.dump(2).c_str());
  } else {
    std::printf("%d frames, target found in %d, %.1f ms mean, %.1f ms max (%.1f Hz)\n", n, found,
                mean_ms, max_ms, summary["rate_hz"].get<double>());
  }
}

void run_loop(const TrackArgs& a) {
  if (!(a.duration_s > 0)) throw Failure("--duration must be > 0 s", 2);
  if (!(a.max_speed > 0 && a.max_speed <= sg::station::kMaxVelocity))
    throw Failure("--max-speed must be in (0, 0.79] rad/s", 2);
  st::Target target;
  st::CameraConfig cam_cfg;
  try {
    target = st::load_target(a.target);
    cam_cfg = st::load_camera_config(a.camera);
  } catch (const std::runtime_error& e) {
    throw Failure(e.what(), 2);
  }
  if (cam_cfg.socket.empty()) throw Failure("camera file " + a.camera + " names no socket", 2);
  std::ofstream log(a.log);
  if (!log) throw Failure("cannot write log " + a.log, 2);
  log << st::log_header() << "\n";
  st::LoopResult r;
  try {
    sg::station::ClientOptions co;
    co.baud = a.baud;
    sg::station::TotalStation ts(a.station, co);
    sg::station::CameraClient cam(cam_cfg.socket);
    st::Tracker tracker(std::move(target));
    st::LoopOptions lo = a.loop;
    lo.face = a.face == "sight" ? st::Face::sight
              : a.face == "any" ? st::Face::any
                                : st::Face::plumb;
    lo.duration_s = a.duration_s;
    lo.max_frames = a.frames;
    lo.max_speed = a.max_speed;
    r = st::run_tracking_loop(
        ts, cam, tracker, cam_cfg, lo,
        [&](const st::LogRow& row) { log << st::log_line(row) << "\n"; },
        [&](const std::string& e) { std::fprintf(stderr, "track run: %s\n", e.c_str()); });
  } catch (const sg::station::StationError& e) {
    throw Failure(e.what(), 1);
  }
  log.close();
  const nlohmann::json j{
      {"frames", r.frames},
      {"found", r.found},
      {"lost_events", r.lost_events},
      {"jumps", r.jumps},
      {"distances", r.distances},
      {"distance_readings", r.readings},
      {"duration_s", r.duration_s},
      {"rate_hz", r.rate_hz},
      {"log", a.log},
      {"error", r.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.error)}};
  if (a.json)
    std::printf("%s\n", j.dump(2).c_str());
  else
    std::printf(
        "%d frames in %.1f s (%.1f Hz), target found in %d, lost %d times, %d distances -> %s\n",
        r.frames, r.duration_s, r.rate_hz, r.found, r.lost_events, r.distances, a.log.c_str());
  if (!r.error.empty()) throw Failure(r.error + " (log closed: " + a.log + ")", 1);
}

// One frame of the instrument's camera to an image file (to teach a target from).
void grab(const TrackArgs& a) {
  st::CameraConfig cfg;
  try {
    cfg = st::load_camera_config(a.camera);
  } catch (const std::runtime_error& e) {
    throw Failure(e.what(), 2);
  }
  if (cfg.socket.empty()) throw Failure("camera file " + a.camera + " names no socket", 2);
  sg::station::CameraFrame f;
  try {
    sg::station::CameraClient cam(cfg.socket);
    f = cam.grab();
  } catch (const sg::station::StationError& e) {
    throw Failure(e.what(), 1);
  }
  bool ok = false;
  try {
    ok = cv::imwrite(a.out, f.image);
  } catch (const cv::Exception&) {
  }
  if (!ok) throw Failure("cannot write image " + a.out, 1);
  const nlohmann::json j{{"image", a.out},  {"t", f.header.t},       {"hz", f.header.hz},
                         {"v", f.header.v}, {"width", f.image.cols}, {"height", f.image.rows}};
  std::printf("%s\n",
              a.json ? j.dump(2).c_str()
                     : ("frame at t = " + std::to_string(f.header.t) + " s -> " + a.out).c_str());
}

void add_track(CLI::App& app) {
  auto a = std::make_shared<TrackArgs>();
  CLI::App* c = app.add_subcommand(
      "track",
      "Image-based target tracking: teach a target, follow it in a video, steer a station");
  c->group("Station");
  c->require_subcommand(1);

  CLI::App* t = c->add_subcommand("teach", "teach a target from a crop of one photo");
  t->add_option("IMAGE", a->image, "the photo")->required();
  t->add_option("--crop", a->crop, "X,Y,W,H of the target in the photo (px)")->required();
  t->add_option("-o,--out", a->out, "target file to write (YAML)")->required();
  t->add_option("--detector", a->detector, "surf|sift|orb|brisk|akaze")
      ->check(CLI::IsMember({"surf", "sift", "orb", "brisk", "akaze"}));
  t->add_option("--descriptor", a->descriptor, "freak|surf|sift|orb|brisk|akaze")
      ->check(CLI::IsMember({"freak", "surf", "sift", "orb", "brisk", "akaze"}));
  t->add_flag("--json", a->json, "print the result as JSON");
  t->callback([a] { teach(*a); });

  CLI::App* v = c->add_subcommand("video", "track a taught target through a video or images");
  v->add_option("--target", a->target, "target file (track teach)")->required();
  v->add_option("VIDEO_OR_GLOB", a->input,
                "a video file, or images: a glob ('f/*.png'), a folder or a comma list")
      ->required();
  v->add_option("-o,--out", a->out,
                "annotated video (.mp4, .avi) or image pattern (out/frame_%04d.png)");
  v->add_option("--fps", a->fps, "frame rate of an image list (s of frame i = i / fps)");
  v->add_option("--model", a->model, "affine (eq. 5) | homography")
      ->check(CLI::IsMember({"affine", "homography"}));
  v->add_flag("--json", a->json, "print the result as JSON");
  v->callback([a] { video(*a); });

  CLI::App* r =
      c->add_subcommand("run", "keep a total station's crosshair on the target, log its track");
  r->add_option("--station", a->station, "serial device of the instrument (or station-emu's pty)")
      ->required();
  r->add_option("--baud", a->baud, "baud rate");
  r->add_option("--camera", a->camera,
                "camera file (calibrate-camera's output, or socket + nominal model)")
      ->required();
  r->add_option("--target", a->target, "target file (track teach)")->required();
  r->add_option("--log", a->log, "CSV log to write: t,hz,v,s,x,y,z,found (s, rad, m)")->required();
  r->add_option("--duration", a->duration_s, "run time in seconds");
  r->add_option("--frames", a->frames, "stop after this many frames (0: no limit)");
  r->add_option("--max-speed", a->max_speed, "speed limit of each axis, rad/s (<= 0.79)");
  r->add_option("--distance-readings", a->loop.distance_readings,
                "reflectorless readings averaged per point")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  r->add_option("--centred-px", a->loop.centred_px,
                "a distance only with the target this close to the crosshair across (px)")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str();
  r->add_option("--centred-v-px", a->loop.centred_v_px,
                "... and this close in V (px; the face is seen obliquely in V)")
      ->check(CLI::Range(0.05, 100.0))
      ->capture_default_str();
  r->add_option("--face", a->face,
                "the target's face, to reduce a range to the tracked point: plumb (vertical, "
                "turned to the instrument), sight (square to the line of sight), any")
      ->check(CLI::IsMember({"plumb", "sight", "any"}))
      ->capture_default_str();
  r->add_flag("--json", a->json, "print the summary as JSON");
  r->callback([a] { run_loop(*a); });

  CLI::App* g = c->add_subcommand("grab", "write one frame of the instrument's camera to an image");
  g->add_option("--camera", a->camera, "camera file naming the socket")->required();
  g->add_option("-o,--out", a->out, "image file to write")->required();
  g->add_flag("--json", a->json, "print the frame's time and angles as JSON");
  g->callback([a] { grab(*a); });
}

}  // namespace

SG_CLI_COMMAND(track, add_track);
