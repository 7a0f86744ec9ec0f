// Cell config files: the shipped one loads; bad ones give one clear line naming file and key,
// through the library and through `stereograsp run`.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "../link/emu_fixture.hpp"
#include "daemon/cell_config.hpp"
#include "daemon/cell_setup.hpp"
#include "locate/workpiece_model.hpp"
#include "test_data.hpp"

namespace fs = std::filesystem;
using sg::daemon::load_cell_config;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("sg-daemon-cfg-" + std::to_string(::getpid()) + "-" +
                                        std::to_string(reinterpret_cast<uintptr_t>(this)));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
};

std::string cell_dir() {
  return sg::test::source_path("tools/cell-sim").string();
}

// The shipped sim cell with `extra` lines replacing or adding top-level text.
std::string cell_yaml(const std::string& camera, const std::string& extra,
                      const std::string& model = "") {
  const std::string d = cell_dir();
  return "%YAML:1.0\n---\ncamera:\n" + camera + "arm_file: \"" +
         sg::test::source_path("firmware/arms/desktop6.yaml").string() + "\"\ncalibration: \"" + d +
         "/stereo_calibration.yaml\"\nhandeye: \"" + d + "/handeye.yaml\"\nmodel: \"" +
         (model.empty() ? d + "/workpiece.yaml.gz" : model) + "\"\n" + extra;
}

const std::string kSimCamera = "  backend: \"sim\"\n  seed: 3\n";

std::string error_of(const std::string& file) {
  try {
    load_cell_config(file);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CellConfig, ShippedSimCellLoadsWithRepoFilesOnly) {
  const auto c = load_cell_config(sg::test::source_path("tools/cell-sim/cell.yaml"));
  EXPECT_EQ(c.camera.backend, "sim");
  for (const auto& p : {c.arm_file, c.calibration, c.handeye, c.model}) {
    EXPECT_TRUE(fs::is_regular_file(p)) << p;
    EXPECT_EQ(fs::path(p).string().rfind(sg::test::source_path("").lexically_normal().string(), 0),
              0u)
        << p << " is outside the repository";
  }
  EXPECT_EQ(c.cell.stable_frames, 3);
  EXPECT_EQ(c.link.port, "");
  EXPECT_TRUE(c.daemon.track);
  EXPECT_EQ(c.daemon.redetect_every, 150);
  EXPECT_EQ(c.daemon.plane_view_every, 4);
  // And everything it references is readable by its loader.
  const sg::daemon::CellDeps d = sg::daemon::load_cell(c, "/dev/null");
  // The daemon alone knows no `sim` camera: the program that offers it passes it in.
  EXPECT_THROW(d.open_camera(), std::runtime_error);
  EXPECT_GT(d.locator->model().size(), 50);
}

// A model whose simulated views stop short of the camera's steepest view of the table is one
// warning naming the model and the fix; one that reaches it, or an older file that does not
// record its views (the shipped cell's), none.
TEST(CellConfig, WarnsOfAModelWhoseViewsStopShortOfTheCamera) {
  const auto shipped = load_cell_config(sg::test::source_path("tools/cell-sim/cell.yaml"));
  EXPECT_TRUE(sg::daemon::load_cell(shipped, "/dev/null").setup_warnings.empty());
  TempDir t;
  auto model = sg::locate::load_model(shipped.model);
  ASSERT_FALSE(model.views_known);
  model.views_known = true;
  model.view_scales = {1};
  model.view_tilts_deg = {};  // the taught view alone; the cell sees the table up to 50.5 deg
  const std::string flat = (t.path / "flat.yaml").string();
  sg::locate::save_model(flat, model);
  const auto warned = sg::daemon::load_cell(
      load_cell_config(t.write("flat_cell.yaml", cell_yaml(kSimCamera, "", flat))), "/dev/null");
  ASSERT_EQ(warned.setup_warnings.size(), 1u);
  const std::string& w = warned.setup_warnings[0];
  EXPECT_NE(w.find("flat.yaml"), std::string::npos) << w;
  EXPECT_NE(w.find("50.5 deg"), std::string::npos) << w;
  EXPECT_NE(w.find("--calibration"), std::string::npos) << w;
  model.view_tilts_deg = {35, 55};
  const std::string steep = (t.path / "steep.yaml").string();
  sg::locate::save_model(steep, model);
  EXPECT_TRUE(sg::daemon::load_cell(
                  load_cell_config(t.write("steep_cell.yaml", cell_yaml(kSimCamera, "", steep))),
                  "/dev/null")
                  .setup_warnings.empty());
}

TEST(CellConfig, BadValuesNameTheFileAndTheKey) {
  TempDir t;
  const std::string speed = t.write("speed.yaml", cell_yaml(kSimCamera, "cell:\n  speed: 2\n"));
  EXPECT_NE(error_of(speed).find("cell.speed"), std::string::npos) << error_of(speed);
  EXPECT_NE(error_of(speed).find("speed.yaml"), std::string::npos) << error_of(speed);
  const std::string depth =
      t.write("q.yaml", cell_yaml(kSimCamera, "daemon:\n  queue_depth: \"x\"\n"));
  EXPECT_NE(error_of(depth).find("daemon.queue_depth must be a number"), std::string::npos)
      << error_of(depth);
  const std::string redetect =
      t.write("r.yaml", cell_yaml(kSimCamera, "daemon:\n  redetect_every: -1\n"));
  EXPECT_NE(error_of(redetect).find("daemon.redetect_every"), std::string::npos)
      << error_of(redetect);
  const std::string pv =
      t.write("pv.yaml", cell_yaml(kSimCamera, "daemon:\n  plane_view_every: -2\n"));
  EXPECT_NE(error_of(pv).find("daemon.plane_view_every"), std::string::npos) << error_of(pv);
  const std::string nomodel =
      t.write("nomodel.yaml", cell_yaml(kSimCamera, "", (t.path / "absent.yaml").string()));
  EXPECT_NE(error_of(nomodel).find("model: no such file"), std::string::npos) << error_of(nomodel);
  const std::string nocam = t.write("nocam.yaml", "%YAML:1.0\n---\nlink:\n  port: \"/dev/x\"\n");
  EXPECT_NE(error_of(nocam).find("camera"), std::string::npos) << error_of(nocam);
  EXPECT_NE(error_of((t.path / "missing.yaml").string()).find("no such config file"),
            std::string::npos);
  const std::string garbage = t.write("garbage.yaml", "camera: [unclosed\n  : :\n");
  EXPECT_NE(error_of(garbage).find("garbage.yaml"), std::string::npos) << error_of(garbage);
}

TEST(CellConfig, RunRejectsBadFilesWithOneLineAndStatus2) {
  TempDir t;
  std::string out;
  EXPECT_EQ(sg::test::run_cli("run --config " + (t.path / "none.yaml").string(), &out), 2) << out;
  EXPECT_NE(out.find("no such config file"), std::string::npos) << out;

  // A model file that is not a model, a calibration that is not one.
  const std::string bad_model = t.write("bad_model.yaml", "%YAML:1.0\n---\nname: \"x\"\n");
  const std::string cfg1 = t.write("m.yaml", cell_yaml(kSimCamera, "", bad_model));
  EXPECT_EQ(sg::test::run_cli("run --port /dev/null --config " + cfg1, &out), 2) << out;
  EXPECT_NE(out.find("bad_model.yaml"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;

  std::string text = cell_yaml(kSimCamera, "");
  text =
      std::regex_replace(text, std::regex("calibration: \"[^\"]*\""),
                         "calibration: \"" + t.write("cal.yaml", "%YAML:1.0\n---\nK1: 3\n") + "\"");
  const std::string cfg2 = t.write("c.yaml", text);
  EXPECT_EQ(sg::test::run_cli("run --port /dev/null --config " + cfg2, &out), 2) << out;
  EXPECT_NE(out.find("cal.yaml"), std::string::npos) << out;

  // No port anywhere.
  const std::string cfg3 = t.write("p.yaml", cell_yaml(kSimCamera, ""));
  EXPECT_EQ(sg::test::run_cli("run --config " + cfg3, &out), 2) << out;
  EXPECT_NE(out.find("link.port is empty"), std::string::npos) << out;
}

TEST(CellConfig, MissingCameraIsFatalWithAClearError) {
  TempDir t;
  const std::string cam =
      "  backend: \"v4l2\"\n  layout: \"side_by_side\"\n  left: \"/dev/video-absent\"\n";
  const std::string cfg = t.write("cam.yaml", cell_yaml(cam, "daemon:\n  camera_timeout_s: 0.5\n"));
  std::string out;
  EXPECT_EQ(sg::test::run_cli("run --json --port /dev/null --config " + cfg, &out), 3) << out;
  EXPECT_NE(out.find("stereograsp run: camera: "), std::string::npos) << out;
  EXPECT_NE(out.find("/dev/video-absent"), std::string::npos) << out;
}

// While nothing is found, the plane view runs on the first whole-image pair and then on every
// plane_view_every-th; 1 is every pair, 0 never.
TEST(CellConfig, PlaneViewEveryFewPairsWhileNothingIsFound) {
  sg::daemon::DaemonSettings d;
  d.plane_view_every = 4;
  std::string due;
  for (int misses = 0; misses < 10; ++misses)
    due += sg::daemon::plane_view_due(d, misses) ? 'x' : '.';
  EXPECT_EQ(due, "x...x...x.");
  d.plane_view_every = 1;
  for (int misses = 0; misses < 5; ++misses) EXPECT_TRUE(sg::daemon::plane_view_due(d, misses));
  d.plane_view_every = 0;
  for (int misses = 0; misses < 5; ++misses) EXPECT_FALSE(sg::daemon::plane_view_due(d, misses));
}
