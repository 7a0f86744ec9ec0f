// `stereograsp camera`: the cameras this machine has, and grabbing pairs from a cell config.
//   stereograsp camera list [--json]
//   stereograsp camera grab --config cell.yaml [--count N] [--out DIR] [--timeout-s S] [--json]
// `grab` writes left0000.png / right0000.png ..., the layout the `files` backend reads back.
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "camera/libcamera_source.hpp"
#include "camera/make_source.hpp"
#include "command.hpp"

namespace {

struct GrabArgs {
  std::string config, out;
  int count = 1;
  double timeout_s = 2.0;
  bool json = false;
};

void list(bool json) {
  std::vector<sg::camera::CameraInfo> cams;
  try {
    cams = sg::camera::list_libcamera_cameras();
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 1);
  }
  if (json) {
    nlohmann::json j = nlohmann::json::array();
    for (std::size_t i = 0; i < cams.size(); ++i)
      j.push_back({{"index", i},
                   {"id", cams[i].id},
                   {"model", cams[i].model},
                   {"location", cams[i].location}});
    std::printf("%s\n", nlohmann::json{{"libcamera", j}}.dump(2).c_str());
    return;
  }
  if (cams.empty()) std::printf("libcamera: no cameras\n");
  for (std::size_t i = 0; i < cams.size(); ++i)
    std::printf("%zu: %s  %s %s\n", i, cams[i].id.c_str(), cams[i].model.c_str(),
                cams[i].location.c_str());
}

void grab(const GrabArgs& a) {
  if (a.count < 1) throw sg::cli::Failure("--count must be >= 1", 2);
  if (!(a.timeout_s > 0)) throw sg::cli::Failure("--timeout-s must be > 0", 2);
  std::unique_ptr<sg::camera::StereoSource> src;
  try {
    src = sg::camera::make_source(sg::camera::load_camera_config(a.config));
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  if (!a.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.out, ec);
    if (ec) throw sg::cli::Failure("cannot create --out folder " + a.out + ": " + ec.message(), 2);
  }
  const auto timeout = std::chrono::milliseconds(static_cast<int64_t>(a.timeout_s * 1000));
  nlohmann::json frames = nlohmann::json::array();
  for (int i = 0; i < a.count; ++i) {
    std::optional<sg::camera::StereoFrame> f;
    try {
      f = src->next(timeout);
    } catch (const std::exception& e) {
      throw sg::cli::Failure(e.what(), 1);
    }
    if (!f) {
      if (i == 0)
        throw sg::cli::Failure("no frame from " + src->describe() + " within --timeout-s", 1);
      break;
    }
    char name[32];
    if (!a.out.empty()) {
      std::snprintf(name, sizeof name, "%04d.png", i);
      const auto dir = std::filesystem::path(a.out);
      if (!cv::imwrite((dir / ("left" + std::string(name))).string(), f->left) ||
          !cv::imwrite((dir / ("right" + std::string(name))).string(), f->right))
        throw sg::cli::Failure("cannot write images to " + a.out, 1);
    }
    frames.push_back({{"index", f->index},
                      {"width", f->left.cols},
                      {"height", f->left.rows},
                      {"t_left_s", static_cast<double>(f->t_left_ns) * 1e-9},
                      {"skew_s", static_cast<double>(f->t_left_ns - f->t_right_ns) * 1e-9}});
    if (!a.json)
      std::printf("pair %llu  %dx%d  skew %.3f ms\n", static_cast<unsigned long long>(f->index),
                  f->left.cols, f->left.rows,
                  static_cast<double>(f->t_left_ns - f->t_right_ns) * 1e-6);
  }
  if (a.json)
    std::printf("%s\n",
                nlohmann::json{{"source", src->describe()}, {"frames", frames}}.dump(2).c_str());
}

void add_camera(CLI::App& app) {
  auto* c =
      app.add_subcommand("camera", "List cameras; grab stereo pairs from a cell configuration");
  c->group("Cell");
  c->require_subcommand(1);
  auto json_list = std::make_shared<bool>(false);
  auto* l =
      c->add_subcommand("list", "The cameras libcamera sees (ids for camera.left / camera.right)");
  l->add_flag("--json", *json_list, "print the result as JSON");
  l->callback([json_list] { list(*json_list); });

  auto args = std::make_shared<GrabArgs>();
  auto* g =
      c->add_subcommand("grab", "Grab pairs from the `camera:` section of a cell configuration");
  g->footer(
      "Camera backends (cell.yaml `camera:`; every relative path is taken from the folder of the "
      "file): libcamera, v4l2, sim, and files: camera.path is a folder of pairs named "
      "left<name> / right<name> (the prefixes are camera.left / camera.right, default left / "
      "right), e.g. left0001.png + right0001.png, or a side-by-side video.");
  g->add_option("--config", args->config, "cell configuration (YAML)")->required();
  g->add_option("--count", args->count, "pairs to grab");
  g->add_option("-o,--out", args->out, "folder for left%04d.png / right%04d.png");
  g->add_option("--timeout-s", args->timeout_s, "wait at most this long for each pair");
  g->add_flag("--json", args->json, "print the result as JSON");
  g->callback([args] { grab(*args); });
}

}  // namespace

SG_CLI_COMMAND(camera, add_camera);
