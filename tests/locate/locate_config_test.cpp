// The `locate:` block of cell.yaml: every locate option by its key, over the defaults; a bad key
// or value is refused with one line naming the file and the key.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "daemon/cell_config.hpp"
#include "locate/locate_option_table.hpp"
#include "test_data.hpp"

namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("sg-locate-cfg-" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& locate_block) const {
    const std::string d = sg::test::source_path("tools/cell-sim").string();
    std::ofstream(path / name) << "%YAML:1.0\n---\ncamera:\n  backend: \"sim\"\n  seed: 3\n"
                               << "arm_file: \""
                               << sg::test::source_path("firmware/arms/desktop6.yaml").string()
                               << "\"\ncalibration: \"" << d << "/stereo_calibration.yaml\"\n"
                               << "handeye: \"" << d << "/handeye.yaml\"\nmodel: \"" << d
                               << "/workpiece.yaml.gz\"\n"
                               << locate_block;
    return (path / name).string();
  }
};

std::string error_of(const std::string& file) {
  try {
    sg::daemon::load_cell_config(file);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(LocateConfig, BlockSetsOptionsOverTheDefaults) {
  TempDir t;
  const auto c = sg::daemon::load_cell_config(
      t.write("ok.yaml",
              "locate:\n  z_min_m: 0.35\n  z_max_m: 1.0\n  upsample: 2\n  threads: 1\n"
              "  ratio: 0.75\n  min_correlation: 0.65\n  stereo_fallback: 1\n"
              "  max_lr_disagreement_px: 0.8\n  align_blur_px: 5\n  max_keypoints: 3000\n"));
  EXPECT_DOUBLE_EQ(c.locate.z_min, 0.35);
  EXPECT_DOUBLE_EQ(c.locate.z_max, 1.0);
  EXPECT_DOUBLE_EQ(c.locate.upsample, 2.0);
  EXPECT_EQ(c.locate.threads, 1);  // the default is 2
  EXPECT_FLOAT_EQ(c.locate.recognise.ratio, 0.75f);
  EXPECT_DOUBLE_EQ(c.locate.align.min_correlation, 0.65);
  EXPECT_TRUE(c.locate.stereo_fallback);
  EXPECT_DOUBLE_EQ(c.locate.max_lr_disagreement_px, 0.8);
  EXPECT_EQ(c.locate.align.blur, 5);
  EXPECT_EQ(c.locate.extractor.max_keypoints, 3000);
  // Keys left out keep their defaults.
  const sg::locate::LocateOptions d;
  EXPECT_EQ(c.locate.min_stereo_points, d.min_stereo_points);
  EXPECT_DOUBLE_EQ(c.locate.max_plane_rms, d.max_plane_rms);
  // No block: the defaults.
  const auto none = sg::daemon::load_cell_config(t.write("none.yaml", ""));
  EXPECT_DOUBLE_EQ(none.locate.upsample, d.upsample);
  EXPECT_EQ(none.locate.stereo_fallback, d.stereo_fallback);
}

TEST(LocateConfig, BadValuesNameTheFileAndTheKey) {
  TempDir t;
  struct Case {
    const char* block;
    const char* expect;
  } cases[] = {
      {"locate:\n  upsample: 9\n", "locate.upsample must be in [1, 4], got 9"},
      {"locate:\n  threads: 1.5\n", "locate.threads must be a whole number"},
      {"locate:\n  ratio: \"x\"\n", "locate.ratio must be a number"},
      {"locate:\n  z_min_m: 0.01\n", "locate.z_min_m must be in [0.05, 10] m"},
      {"locate:\n  z_min_m: 1.0\n  z_max_m: 0.8\n", "locate.z_min_m must be less than z_max_m"},
      {"locate:\n  align_blur_px: 4\n", "locate.align_blur_px must be odd"},
      {"locate:\n  plane_view_turns: 30\n", "locate.plane_view_turns must be a multiple of 4"},
      {"locate:\n  stereo_fallback: 2\n", "locate.stereo_fallback must be in [0, 1]"},
      {"locate:\n  depth_min: 0.4\n", "locate.depth_min is not a locate option"},
      {"locate: 3\n", "locate must be a map"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string name = "bad" + std::to_string(i++) + ".yaml";
    const std::string e = error_of(t.write(name, c.block));
    EXPECT_NE(e.find(name), std::string::npos) << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

// Every key of the table reads back what it set, at both ends of its range.
TEST(LocateConfig, EveryOptionRoundTrips) {
  for (const auto& info : sg::locate::locate_option_table()) {
    for (const double v : {info.lo, info.hi}) {
      sg::locate::LocateOptions o;
      sg::locate::set_locate_option(o, info.key, v);
      EXPECT_NEAR(info.get(o), v, 1e-6 * std::max(1.0, std::abs(v))) << info.key;
    }
    sg::locate::LocateOptions o;
    EXPECT_THROW(sg::locate::set_locate_option(o, info.key, info.hi + 1), std::invalid_argument)
        << info.key;
  }
}

}  // namespace
