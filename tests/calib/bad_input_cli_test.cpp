// Bad input to `stereograsp calibrate` and `stereo-match`: one clear line, non-zero exit.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_data.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int status = 0;
  std::string err;
};

// Each test has its own folder and error file: ctest runs them in parallel.
fs::path test_dir() {
  return fs::temp_directory_path() /
         (std::string("sg_calib_cli_") +
          ::testing::UnitTest::GetInstance()->current_test_info()->name());
}

Result run(const std::string& args) {
  const fs::path err = test_dir().string() + "_stderr.txt";
  const std::string cmd =
      sg::test::bin_path("stereograsp").string() + " " + args + " >/dev/null 2>" + err.string();
  const int rc = std::system(cmd.c_str());
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WEXITSTATUS(rc), ss.str()};
}

class CalibrateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_dir();
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "l");
    fs::create_directories(dir_ / "r");
  }
  void TearDown() override {
    fs::remove_all(dir_);
    fs::remove(dir_.string() + "_stderr.txt");
  }
  void image(const std::string& rel, int w, int h) {
    cv::Mat m(h, w, CV_8UC1);
    cv::randu(m, 0, 255);
    ASSERT_TRUE(cv::imwrite((dir_ / rel).string(), m));
  }
  std::string args() const {
    return "calibrate --left " + (dir_ / "l").string() + " --right " + (dir_ / "r").string() +
           " --board 9x6 --square 25mm --quiet --out " + (dir_ / "out.yaml").string();
  }
  fs::path dir_;
};

TEST_F(CalibrateCli, NoBoardInAnyView) {
  for (int i = 0; i < 3; ++i) {
    image("l/" + std::to_string(i) + ".png", 320, 240);
    image("r/" + std::to_string(i) + ".png", 320, 240);
  }
  const Result r = run(args());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("not found in any of 3 views"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.yaml"));
}

TEST_F(CalibrateCli, UnequalNumbersOfImages) {
  for (int i = 0; i < 3; ++i) image("l/" + std::to_string(i) + ".png", 320, 240);
  for (int i = 0; i < 2; ++i) image("r/" + std::to_string(i) + ".png", 320, 240);
  const Result r = run(args());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("3 left images but 2 right images"), std::string::npos) << r.err;
}

TEST_F(CalibrateCli, ImagesOfDifferentSizes) {
  for (int i = 0; i < 3; ++i) {
    image("l/" + std::to_string(i) + ".png", 320, 240);
    image("r/" + std::to_string(i) + ".png", i == 1 ? 640 : 320, i == 1 ? 480 : 240);
  }
  const Result r = run(args());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("1.png is 640x480"), std::string::npos) << r.err;
}

TEST_F(CalibrateCli, MissingImagesAndBadSquare) {
  Result r = run("calibrate --left " + (dir_ / "l").string() + " --right " + (dir_ / "r").string() +
                 " --square 25mm --out x.yaml");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("no image files match"), std::string::npos) << r.err;
  image("l/a.png", 32, 32);
  image("r/a.png", 32, 32);
  r = run("calibrate --left " + (dir_ / "l").string() + " --right " + (dir_ / "r").string() +
          " --square 25 --out x.yaml");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("unit"), std::string::npos) << r.err;
}

TEST_F(CalibrateCli, StereoMatchWithACorruptCalibration) {
  image("l/a.png", 320, 240);
  image("r/a.png", 320, 240);
  const fs::path yaml = dir_ / "corrupt.yaml";
  std::ofstream(yaml) << "%YAML:1.0\n---\nK1: [ 1, 2\nimage_width: }}\n";
  const Result r = run("stereo-match --calib " + yaml.string() + " " + (dir_ / "l/a.png").string() +
                       " " + (dir_ / "r/a.png").string() + " --json");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find(yaml.string()), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace
