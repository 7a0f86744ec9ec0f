// Ground-truth helpers: the homography file reader and the repeatability criterion.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "features/evaluation.hpp"

namespace sf = sg::features;

namespace {
std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("sg_features_" + name);
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST(Homography, ReadsOxfordLayout) {
  const auto p = write_temp("h_ok",
                            "8.7976964e-01 3.1245438e-01 -3.9430589e+01\n"
                            "-1.8389418e-01 9.3847198e-01 1.5315784e+02\n"
                            "1.9641425e-04 -1.6015275e-05 1.0000000e+00\n");
  const cv::Matx33d H = sf::read_homography(p);
  EXPECT_DOUBLE_EQ(H(0, 0), 0.87976964);
  EXPECT_DOUBLE_EQ(H(1, 2), 153.15784);
  EXPECT_DOUBLE_EQ(H(2, 2), 1.0);
}

TEST(Homography, MalformedFilesAreRejectedWithTheFileName) {
  for (const auto& [name, text] :
       std::vector<std::pair<std::string, std::string>>{{"h_short", "1 0 0\n0 1 0\n"},
                                                        {"h_long", "1 0 0 0 1 0 0 0 1 5"},
                                                        {"h_text", "1 0 0\n0 one 0\n0 0 1\n"},
                                                        {"h_singular", "1 2 3\n2 4 6\n0 0 0\n"}}) {
    const auto p = write_temp(name, text);
    try {
      sf::read_homography(p);
      ADD_FAILURE() << name << " accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(sf::read_homography("/nonexistent/H1to2p"), std::runtime_error);
}

TEST(Repeatability, IdentityScaleAndMisses) {
  std::vector<cv::KeyPoint> k1;
  for (int i = 0; i < 50; ++i) k1.emplace_back(cv::Point2f(10.f + 7 * i, 20.f + 3 * i), 12.f);
  const cv::Size s(400, 400);
  EXPECT_DOUBLE_EQ(sf::repeatability(k1, k1, cv::Matx33d::eye(), s, s).repeatability, 1.0);
  // Scale 2: positions and sizes double.
  const cv::Matx33d S(2, 0, 0, 0, 2, 0, 0, 0, 1);
  std::vector<cv::KeyPoint> k2;
  for (const auto& k : k1) k2.emplace_back(k.pt * 2.f, k.size * 2.f);
  auto r = sf::repeatability(k1, k2, S, s, {800, 800});
  EXPECT_DOUBLE_EQ(r.repeatability, 1.0);
  // Same positions, wrong size: no correspondence.
  for (auto& k : k2) k.size = 12.f;
  EXPECT_EQ(sf::repeatability(k1, k2, S, s, {800, 800}).correspondences, 0);
  // Shifted by 3 px: beyond 2.5 px.
  std::vector<cv::KeyPoint> k3 = k1;
  for (auto& k : k3) k.pt.x += 3.f;
  EXPECT_EQ(sf::repeatability(k1, k3, cv::Matx33d::eye(), s, s).correspondences, 0);
}
