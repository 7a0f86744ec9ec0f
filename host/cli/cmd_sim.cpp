// `stereograsp sim`: the scene generator. Renders stereo pairs (with the rig's lens distortion)
// of textured workpieces and clutter on a table, or chessboard views, plus ground truth.
//
//   stereograsp sim rig --out rig.yaml
//   stereograsp sim scene --out DIR [--calib FILE] [--seed N] [--count N] [--json]
//   stereograsp sim boards --out DIR [--calib FILE] [--seed N] [--count N] [--board 9x6] [--square
//   25mm]
#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "calib/board.hpp"
#include "calib/stereo_calibration.hpp"
#include "command.hpp"
#include "sim/chessboard_views.hpp"
#include "sim/default_rig.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"

namespace {

struct SimArgs {
  std::string out, calib, textures, board = "9x6", square = "25mm";
  uint64_t seed = 1;
  int count = 1, workpieces = 0, supersample = 1;
  int clutter_min = 2, clutter_max = 5;
  double noise = 1.5, blur = 0.5;
  bool json = false;
};

sg::calib::StereoCalibration rig_of(const SimArgs& a) {
  if (a.calib.empty()) return sg::sim::default_rig();
  try {
    return sg::calib::load_stereo_calibration(a.calib);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
}

void make_dir(const std::string& d) {
  std::error_code ec;
  std::filesystem::create_directories(d, ec);
  if (ec) throw sg::cli::Failure("cannot create output folder " + d + ": " + ec.message(), 2);
}

void write_png(const std::string& path, const cv::Mat& m) {
  if (!cv::imwrite(path, m)) throw sg::cli::Failure("cannot write " + path, 2);
}

nlohmann::json pose_json(const cv::Affine3d& T) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) j.push_back(T.matrix(r, c));
  return j;
}

void run_rig(const SimArgs& a) {
  const auto c = sg::sim::default_rig();
  try {
    sg::calib::save_stereo_calibration(a.out, c);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  if (a.json)
    std::cout << nlohmann::json{{"calibration", a.out}, {"baseline_m", c.baseline()}}.dump(2)
              << "\n";
  else
    std::printf("wrote %s (default simulated rig, baseline %.4f m)\n", a.out.c_str(), c.baseline());
}

// The texture set --textures names (the bundled one when empty); a bad folder is a usage error.
std::shared_ptr<const sg::sim::TextureSet> textures_of(const SimArgs& a) {
  try {
    return std::make_shared<const sg::sim::TextureSet>(a.textures);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
}

void run_scene(const SimArgs& a) {
  const auto calib = rig_of(a);
  make_dir(a.out);
  const auto tex = textures_of(a);
  const sg::sim::StereoRenderer renderer(calib, tex);
  sg::sim::SceneOptions opt;
  opt.random_workpieces = a.workpieces;
  opt.min_clutter = a.clutter_min;
  opt.max_clutter = a.clutter_max;
  opt.noise_sigma = a.noise;
  opt.blur_sigma = a.blur;
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < a.count; ++i) {
    const uint64_t seed = a.seed + static_cast<uint64_t>(i);
    sg::sim::SimScene s;
    try {
      s = sg::sim::generate_scene(calib, *tex, opt, seed);
    } catch (const std::exception& e) {
      throw sg::cli::Failure(e.what(), 1);
    }
    const auto pair = renderer.render(s, 0, a.supersample);
    char stem[64];
    std::snprintf(stem, sizeof stem, "scene_%06llu", static_cast<unsigned long long>(seed));
    const std::string base = (std::filesystem::path(a.out) / stem).string();
    write_png(base + "_left.png", pair.left);
    write_png(base + "_right.png", pair.right);
    try {
      sg::sim::save_ground_truth(base + "_truth.yaml", s, calib);
    } catch (const std::exception& e) {
      throw sg::cli::Failure(e.what(), 2);
    }
    nlohmann::json objs = nlohmann::json::array();
    for (const auto& o : s.objects)
      objs.push_back({{"name", o.name},
                      {"shape", sg::sim::to_string(o.shape)},
                      {"size_m", {o.size[0], o.size[1], o.size[2]}},
                      {"workpiece", o.workpiece},
                      {"T_cam_obj", pose_json(o.T_cam_obj)}});
    out.push_back({{"seed", seed},
                   {"left", base + "_left.png"},
                   {"right", base + "_right.png"},
                   {"truth", base + "_truth.yaml"},
                   {"objects", objs}});
    if (!a.json)
      std::fprintf(stderr, "[%d/%d] %s: %zu objects\n", i + 1, a.count, stem, s.objects.size());
  }
  if (a.json) std::cout << nlohmann::json{{"scenes", out}}.dump(2) << "\n";
}

void run_boards(const SimArgs& a) {
  const auto calib = rig_of(a);
  make_dir(a.out);
  sg::sim::BoardSpec b;
  try {
    const auto [cols, rows] = sg::calib::parse_grid(a.board);
    b.inner_cols = cols;
    b.inner_rows = rows;
    b.square_m = sg::calib::parse_length(a.square);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  const auto tex = textures_of(a);
  const sg::sim::StereoRenderer renderer(calib, tex);
  sg::sim::BoardViewOptions vo;
  vo.noise_sigma = a.noise;
  vo.blur_sigma = a.blur;
  std::vector<sg::sim::BoardView> views;
  try {
    views = sg::sim::generate_board_views(renderer, b, a.count, a.seed, vo);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 1);
  }
  nlohmann::json out = nlohmann::json::array();
  const std::string truth = (std::filesystem::path(a.out) / "truth.yaml").string();
  cv::FileStorage fs(truth, cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw sg::cli::Failure("cannot write " + truth, 2);
  sg::calib::write_stereo_calibration(fs, calib);
  fs << "board_inner_cols" << b.inner_cols << "board_inner_rows" << b.inner_rows << "square_m"
     << b.square_m << "views"
     << "[";
  for (size_t i = 0; i < views.size(); ++i) {
    char nm[32];
    std::snprintf(nm, sizeof nm, "%02zu.png", i + 1);
    const std::string l = (std::filesystem::path(a.out) / ("left" + std::string(nm))).string();
    const std::string r = (std::filesystem::path(a.out) / ("right" + std::string(nm))).string();
    write_png(l, views[i].left);
    write_png(r, views[i].right);
    fs << cv::Mat(views[i].T_cam_board.matrix, true);
    out.push_back({{"left", l}, {"right", r}, {"T_cam_board", pose_json(views[i].T_cam_board)}});
    if (!a.json) std::fprintf(stderr, "[%zu/%zu] %s\n", i + 1, views.size(), l.c_str());
  }
  fs << "]";
  if (a.json) std::cout << nlohmann::json{{"truth", truth}, {"views", out}}.dump(2) << "\n";
}

void add_sim(CLI::App& app) {
  auto* sim = app.add_subcommand("sim", "Scene generator: rendered stereo pairs with ground truth");
  sim->group("Vision");
  sim->require_subcommand(1);
  auto a = std::make_shared<SimArgs>();

  auto* rig = sim->add_subcommand("rig", "Write the default simulated rig's calibration YAML");
  rig->add_option("-o,--out", a->out, "Output YAML")->required();
  rig->add_flag("--json", a->json, "Print the result as JSON");
  rig->callback([a] { run_rig(*a); });

  auto common = [&](CLI::App* c) {
    c->add_option("-o,--out", a->out, "Output folder")->required();
    c->add_option("--calib", a->calib,
                  "Stereo calibration YAML of the rig (default: built-in rig)");
    c->add_option("--seed", a->seed, "Random seed (scenes use seed, seed+1, ...)");
    c->add_option("--count", a->count, "How many scenes or views")->check(CLI::Range(1, 10000));
    c->add_option("--noise", a->noise, "Gaussian noise sigma (grey levels)");
    c->add_option("--blur", a->blur, "Gaussian blur sigma (px)");
    c->add_option("--textures", a->textures, "Texture folder (default: tools/assets/textures)");
    c->add_flag("--json", a->json, "Print the written files and truth as JSON");
  };
  auto* scene = sim->add_subcommand("scene", "Render workpieces and clutter on a table");
  common(scene);
  scene->add_option("--workpieces", a->workpieces,
                    "Extra random workpieces besides the default one");
  scene->add_option("--clutter-min", a->clutter_min, "Fewest clutter objects");
  scene->add_option("--clutter-max", a->clutter_max, "Most clutter objects");
  scene->add_option("--supersample", a->supersample, "Rays per pixel side")
      ->check(CLI::Range(1, 4));
  scene->callback([a] { run_scene(*a); });

  auto* boards = sim->add_subcommand("boards", "Render chessboard calibration views");
  common(boards);
  boards->add_option("--board", a->board, "Inner corners WxH (default 9x6)");
  boards->add_option("--square", a->square,
                     "square size with its unit (mm, cm or m; default 25mm)");
  boards->callback([a] { run_boards(*a); });
}

}  // namespace

SG_CLI_COMMAND(sim, add_sim);
