// `stereograsp features` end to end: JSON keys on real images, and bad input (missing file, image
// too small for the filters, empty image, malformed homography): one clear line, non-zero exit.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_data.hpp"

namespace {

struct CliResult {
  int status = -1;
  std::string out;  // stdout and stderr
};

CliResult run(const std::string& args, bool with_stderr = true) {
  const std::string cmd = sg::test::bin_path("stereograsp").string() + " features " + args +
                          (with_stderr ? " 2>&1" : " 2>/dev/null");
  CliResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::filesystem::path temp(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("sg_features_cli_" + name);
}

std::string graf(int i) {
  return sg::test::data_path("oxford-affine/graf/img" + std::to_string(i) + ".png").string();
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST(FeaturesCli, JsonReportOnGraf) {
  SG_REQUIRE_DATA("oxford-affine/graf");
  const std::string draw = temp("draw.png").string();
  std::filesystem::remove(draw);
  const CliResult r =
      run("--detector surf --descriptor freak --max-keypoints 800 " + graf(1) + " " + graf(2) +
              " --homography " + sg::test::data_path("oxford-affine/graf/H1to2p").string() +
              " --draw " + draw + " --json",
          false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["keypoints"].size(), 2u);
  EXPECT_LE(j["keypoints"][0].get<int>(), 800);
  EXPECT_GT(j["keypoints"][0].get<int>(), 500);
  EXPECT_GT(j["tentative_matches"].get<int>(), 100);
  EXPECT_LE(j["inliers"].get<int>(), j["tentative_matches"].get<int>());
  EXPECT_GT(j["inliers"].get<int>(), 50);
  EXPECT_GT(j["repeatability"].get<double>(), 0.3);
  EXPECT_LE(j["correct_matches"].get<int>(), j["inliers"].get<int>());
  EXPECT_GT(j["correct_ratio"].get<double>(), 0.9);
  const auto& t = j["timings_ms"];
  const double sum = t["detect"].get<double>() + t["describe"].get<double>() +
                     t["match"].get<double>() + t["estimate"].get<double>();
  EXPECT_NEAR(t["total"].get<double>(), sum, 1e-6 * (1 + sum));
  const cv::Mat drawn = cv::imread(draw);
  ASSERT_FALSE(drawn.empty());
  EXPECT_EQ(drawn.cols, 1600);     // two 800-px images side by side
  EXPECT_EQ(drawn.rows, 2 * 640);  // before and after filtering
}

TEST(FeaturesCli, OpenCvPeersBehindTheSameCommand) {
  SG_REQUIRE_DATA("oxford-affine/graf");
  const CliResult r =
      run("--detector orb --descriptor orb " + graf(1) + " " + graf(2) + " --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["keypoints"][0].get<int>(), 1000);
  EXPECT_TRUE(j["repeatability"].is_null());
  const CliResult bad = run("--detector orb --descriptor akaze " + graf(1) + " " + graf(2));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("akaze"), std::string::npos) << bad.out;
}

TEST(FeaturesCli, MissingFile) {
  const CliResult r = run("/nonexistent/a.png /nonexistent/b.png --json");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("/nonexistent/a.png"), std::string::npos) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
}

TEST(FeaturesCli, ImageTooSmallForTheFilters) {
  const std::string small = temp("small.png").string();
  cv::imwrite(small, cv::Mat(20, 24, CV_8U, cv::Scalar(128)));
  const CliResult r = run(small + " " + small + " --json");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("smaller"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(small), std::string::npos) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
}

TEST(FeaturesCli, EmptyImage) {
  const std::string empty = temp("empty.png").string();
  std::ofstream(empty).close();
  const CliResult r = run(empty + " " + empty + " --json");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("empty"), std::string::npos) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
}

TEST(FeaturesCli, MalformedHomography) {
  SG_REQUIRE_DATA("oxford-affine/graf");
  const std::string h = temp("H_bad").string();
  std::ofstream(h) << "1 0 0\n0 1 zero\n0 0 1\n";
  const CliResult r = run(graf(1) + " " + graf(2) + " --homography " + h + " --json");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find(h), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("zero"), std::string::npos) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  const std::string h2 = temp("H_short").string();
  std::ofstream(h2) << "1 0 0 0 1 0\n";
  const CliResult r2 = run(graf(1) + " " + graf(2) + " --homography " + h2 + " --json");
  EXPECT_NE(r2.status, 0);
  EXPECT_NE(r2.out.find("9 numbers"), std::string::npos) << r2.out;
}
