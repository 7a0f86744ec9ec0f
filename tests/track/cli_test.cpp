// The `stereograsp track` CLI: teach and video on a generated sequence written as images (the
// JSON keys of the issue, the truth within a pixel), an annotated output, and bad input: an
// unreadable video, an empty crop, a featureless target, a missing target file.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

#include "generated_sequence.hpp"
#include "station_emu_fixture.hpp"

namespace fs = std::filesystem;
using sg::test::run_stereograsp;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("sg-track-cli-" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
};

}  // namespace

TEST(CliTrack, TeachThenVideoOnGeneratedImages) {
  TempDir dir;
  const auto seq = sg::test::generate_sequence(12);
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "f%03zu.png", i);
    ASSERT_TRUE(cv::imwrite(dir / name, seq.frames[i].image));
  }
  const cv::Rect c = seq.crop;
  std::string out, err;
  ASSERT_EQ(run_stereograsp("track teach " + (dir / "f000.png") + " --crop " + std::to_string(c.x) +
                                "," + std::to_string(c.y) + "," + std::to_string(c.width) + "," +
                                std::to_string(c.height) + " -o " + (dir / "t.yaml") + " --json",
                            &out, &err),
            0)
      << err;
  const auto teach = nlohmann::json::parse(out);
  EXPECT_GE(teach["keypoints"].get<int>(), 20);
  EXPECT_NEAR(teach["centre_px"][0].get<double>(), seq.centre(0).x, 1e-3);

  ASSERT_EQ(run_stereograsp("track video --target " + (dir / "t.yaml") + " '" + (dir / "f*.png") +
                                "' -o " + (dir / "a_%03d.png") + " --json",
                            &out, &err),
            0)
      << err;
  const auto j = nlohmann::json::parse(out);
  ASSERT_EQ(j.size(), 2u);
  ASSERT_EQ(j["frames"].size(), seq.frames.size());
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    const auto& f = j["frames"][i];
    EXPECT_EQ(f.size(), 6u);
    for (const char* k : {"frame", "found", "centre_px", "corners_px", "inliers", "time_ms"})
      EXPECT_TRUE(f.contains(k)) << k;
    ASSERT_TRUE(f["found"].get<bool>()) << "frame " << i;
    EXPECT_EQ(f["frame"].get<int>(), static_cast<int>(i));
    EXPECT_EQ(f["corners_px"].size(), 4u);
    EXPECT_NEAR(f["centre_px"][0].get<double>(), seq.centre(i).x, 1.0);
    EXPECT_NEAR(f["centre_px"][1].get<double>(), seq.centre(i).y, 1.0);
  }
  const auto& s = j["summary"];
  EXPECT_EQ(s.size(), 5u);
  EXPECT_EQ(s["frames"].get<int>(), 12);
  EXPECT_EQ(s["found"].get<int>(), 12);
  EXPECT_GT(s["rate_hz"].get<double>(), 0);
  EXPECT_GE(s["max_ms"].get<double>(), s["mean_ms"].get<double>());
  EXPECT_TRUE(fs::exists(dir / "a_011.png"));
}

TEST(CliTrack, BadInputIsOneLineAndNonZero) {
  TempDir dir;
  const auto seq = sg::test::generate_sequence(1);
  ASSERT_TRUE(cv::imwrite(dir / "f.png", seq.frames[0].image));
  ASSERT_TRUE(cv::imwrite(dir / "flat.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(90))));
  std::string out, err;
  EXPECT_EQ(run_stereograsp(
                "track teach " + (dir / "f.png") + " --crop 10,10,0,50 -o " + (dir / "t.yaml"),
                &out, &err),
            2);
  EXPECT_NE(err.find("is empty"), std::string::npos) << err;
  EXPECT_EQ(run_stereograsp("track teach " + (dir / "flat.png") + " --crop 100,100,200,200 -o " +
                                (dir / "t.yaml"),
                            &out, &err),
            2);
  EXPECT_NE(err.find("has 0 features, needs at least 20"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "t.yaml"));
  EXPECT_EQ(run_stereograsp("track video --target " + (dir / "none.yaml") + " " + (dir / "f.png"),
                            &out, &err),
            2);
  EXPECT_NE(err.find("target file not found"), std::string::npos) << err;

  const cv::Rect c = seq.crop;
  ASSERT_EQ(run_stereograsp("track teach " + (dir / "f.png") + " --crop " + std::to_string(c.x) +
                                "," + std::to_string(c.y) + "," + std::to_string(c.width) + "," +
                                std::to_string(c.height) + " -o " + (dir / "t.yaml"),
                            &out, &err),
            0)
      << err;
  std::ofstream(dir / "broken.mp4") << "not a video";
  EXPECT_EQ(run_stereograsp("track video --target " + (dir / "t.yaml") + " " + (dir / "broken.mp4"),
                            &out, &err),
            2);
  EXPECT_NE(err.find("unreadable video: "), std::string::npos) << err;
}
