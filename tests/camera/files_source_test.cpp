// The files backend on real images: OpenCV's stereo calibration pairs (left01.jpg + right01.jpg
// ...).
#include "camera/files_source.hpp"

#include "test_data.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <chrono>
#include <filesystem>

namespace {

using namespace std::chrono_literals;
using sg::camera::CameraConfig;
using sg::camera::FilesSource;

CameraConfig folder_config() {
  CameraConfig c;
  c.backend = "files";
  c.path = sg::test::data_path("stereo-calib-opencv").string();
  return c;
}

TEST(FilesSource, FolderOfPairsInNameOrder) {
  SG_REQUIRE_DATA("stereo-calib-opencv/left01.jpg");
  CameraConfig c = folder_config();
  c.fps = 10;
  FilesSource src(c);
  EXPECT_EQ(src.pair_count(), 13u);  // left/right 01..14 without 10 (which lives in excluded/)
  const cv::Mat ref_l = cv::imread(sg::test::data_path("stereo-calib-opencv/left01.jpg").string());
  const cv::Mat ref_r = cv::imread(sg::test::data_path("stereo-calib-opencv/right01.jpg").string());
  auto f0 = src.next(0ms);
  ASSERT_TRUE(f0.has_value());
  EXPECT_EQ(f0->index, 0u);
  EXPECT_EQ(f0->left.size(), cv::Size(640, 480));
  EXPECT_EQ(cv::norm(f0->left, ref_l, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(f0->right, ref_r, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(f0->left, f0->right, cv::NORM_L1), 0.0);
  int n = 1;
  int64_t last_t = f0->t_left_ns;
  while (auto f = src.next(0ms)) {
    EXPECT_EQ(f->t_left_ns - last_t, 100'000'000);  // 1 / fps
    EXPECT_EQ(f->t_left_ns, f->t_right_ns);
    last_t = f->t_left_ns;
    ++n;
  }
  EXPECT_EQ(n, 13);
  EXPECT_FALSE(src.next(0ms).has_value());  // stays at the end
}

TEST(FilesSource, LoopGreyAndResize) {
  SG_REQUIRE_DATA("stereo-calib-opencv/left01.jpg");
  CameraConfig c = folder_config();
  c.loop = true;
  c.grey = true;
  c.width = 320;
  c.height = 240;
  FilesSource src(c);
  cv::Mat first;
  for (int i = 0; i < 14; ++i) {
    auto f = src.next(0ms);
    ASSERT_TRUE(f.has_value()) << "frame " << i;
    EXPECT_EQ(f->left.type(), CV_8UC1);
    EXPECT_EQ(f->left.size(), cv::Size(320, 240));
    if (i == 0) first = f->left;
    if (i == 13) {
      EXPECT_EQ(cv::norm(f->left, first, cv::NORM_INF), 0.0);  // wrapped to left01
    }
  }
}

TEST(FilesSource, PrefixesSelectMiddleburyViews) {
  SG_REQUIRE_DATA("middlebury/tsukuba");
  CameraConfig c;
  c.path = sg::test::data_path("middlebury/tsukuba").string();
  c.left = "im2";
  c.right = "im6";
  c.width = 0;
  c.height = 0;
  FilesSource src(c);
  ASSERT_EQ(src.pair_count(), 1u);
  auto f = src.next(0ms);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->left.size(), f->right.size());
  EXPECT_GT(f->left.cols, 0);
}

TEST(FilesSource, SideBySideVideo) {
  SG_REQUIRE_DATA("stereo-calib-opencv/left01.jpg");
  const auto dir = std::filesystem::temp_directory_path() / "sg_files_source_video";
  std::filesystem::create_directories(dir);
  const auto video = (dir / "sbs.avi").string();
  std::vector<cv::Mat> lefts;
  {
    cv::VideoWriter w(video, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15,
                      cv::Size(1280, 480));
    ASSERT_TRUE(w.isOpened());
    for (const char* n : {"01", "02", "03"}) {
      cv::Mat l = cv::imread(
          sg::test::data_path(std::string("stereo-calib-opencv/left") + n + ".jpg").string());
      cv::Mat r = cv::imread(
          sg::test::data_path(std::string("stereo-calib-opencv/right") + n + ".jpg").string());
      cv::Mat sbs;
      cv::hconcat(l, r, sbs);
      w.write(sbs);
      lefts.push_back(l);
    }
  }
  CameraConfig c;
  c.path = video;
  FilesSource src(c);
  EXPECT_EQ(src.pair_count(), 0u);
  for (std::size_t i = 0; i < lefts.size(); ++i) {
    auto f = src.next(0ms);
    ASSERT_TRUE(f.has_value()) << "frame " << i;
    ASSERT_EQ(f->left.size(), cv::Size(640, 480));
    // MJPEG is lossy: the left half is the left image, and not the right one.
    EXPECT_GT(cv::PSNR(f->left, lefts[i]), 28.0);
    EXPECT_LT(cv::PSNR(f->right, lefts[i]), 20.0);
  }
  EXPECT_FALSE(src.next(0ms).has_value());
  std::filesystem::remove_all(dir);
}

TEST(FilesSource, ClearErrors) {
  CameraConfig c;
  c.path = "/nonexistent/pairs";
  try {
    FilesSource src(c);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/pairs"), std::string::npos);
  }
  SG_REQUIRE_DATA("oxford-affine/graf");
  c.path = sg::test::data_path("oxford-affine/graf").string();  // images, but no left*/right* pairs
  try {
    FilesSource src(c);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no image pairs"), std::string::npos) << e.what();
  }
}

TEST(SplitSideBySide, HalvesAndOddWidth) {
  cv::Mat m(2, 4, CV_8UC1);
  for (int x = 0; x < 4; ++x) m.col(x).setTo(x);
  auto [l, r] = sg::camera::split_side_by_side(m);
  EXPECT_EQ(l.at<uint8_t>(0, 1), 1);
  EXPECT_EQ(r.at<uint8_t>(1, 0), 2);
  EXPECT_THROW(sg::camera::split_side_by_side(cv::Mat(2, 5, CV_8UC1)), std::runtime_error);
}

}  // namespace
