// Eye-to-hand with known truth: arm poses, a board on the gripper, a fixed camera.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cstdio>
#include <filesystem>
#include <random>

#include <unistd.h>

#include "calib/handeye.hpp"
#include "geometry/rotation.hpp"

namespace sg::calib {
namespace {

cv::Affine3d pose(const cv::Vec3d& rv, const cv::Vec3d& t) {
  cv::Matx33d R;
  cv::Rodrigues(rv, R);
  return cv::Affine3d(R, t);
}

double angle_deg(const cv::Matx33d& R) {
  return geometry::rotation_angle(R) * 180 / CV_PI;
}

struct Data {
  cv::Affine3d T_base_cam, T_gripper_board;
  std::vector<cv::Affine3d> arm, board;
};

Data make(double noise_mm, double noise_deg, uint64_t seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(-1, 1);
  Data d;
  // Camera 0.8 m from the base, looking down at the work area.
  d.T_base_cam = pose({2.4, 0.1, -0.05}, {0.45, -0.1, 0.7});
  d.T_gripper_board = pose({0.05, -0.1, 0.3}, {0.01, 0.02, 0.06});
  for (int i = 0; i < 12; ++i) {
    const cv::Affine3d arm = pose({CV_PI + 0.5 * u(g), 0.5 * u(g), 0.8 * u(g)},
                                  {0.4 + 0.1 * u(g), 0.1 * u(g), 0.15 + 0.1 * u(g)});
    const cv::Affine3d meas = d.T_base_cam.inv() * arm * d.T_gripper_board;
    const double k = noise_deg * CV_PI / 180;
    d.arm.push_back(arm);
    d.board.push_back(
        pose({k * n(g), k * n(g), k * n(g)},
             {1e-3 * noise_mm * n(g), 1e-3 * noise_mm * n(g), 1e-3 * noise_mm * n(g)}) *
        meas);
  }
  return d;
}

}  // namespace

TEST(HandEye, EveryMethodSolvesTheExactProblem) {
  const Data d = make(0, 0, 1);
  const HandEyeResult r = solve_eye_to_hand(d.arm, d.board);
  ASSERT_EQ(r.solutions.size(), 7u);
  for (const auto& s : r.solutions) {
    ASSERT_TRUE(s.ok) << s.method;
    EXPECT_LT(cv::norm(s.T_base_cam.translation() - d.T_base_cam.translation()), 1e-4) << s.method;
    EXPECT_LT(angle_deg(s.T_base_cam.rotation() * d.T_base_cam.rotation().t()), 0.01) << s.method;
    EXPECT_LT(s.rms_mm, 0.1) << s.method;
  }
}

TEST(HandEye, KeepsTheBestMethodUnderNoise) {
  const Data d = make(0.5, 0.1, 2);
  const HandEyeResult r = solve_eye_to_hand(d.arm, d.board);
  for (const auto& s : r.solutions)
    std::printf("%-10s residual %.3f mm %.3f deg\n", s.method.c_str(), s.rms_mm, s.rms_deg);
  const HandEyeSolution& b = r.chosen();
  for (const auto& s : r.solutions) {
    if (s.ok) {
      EXPECT_LE(b.rms_mm + b.rms_deg, s.rms_mm + s.rms_deg + 1e-12);
    }
  }
  EXPECT_LT(cv::norm(b.T_base_cam.translation() - d.T_base_cam.translation()) * 1000, 3.0);
  EXPECT_LT(angle_deg(b.T_base_cam.rotation() * d.T_base_cam.rotation().t()), 0.3);
  EXPECT_GT(b.rms_mm, 0.1);  // the residual sees the noise
  EXPECT_LT(b.rms_mm, 2.0);
}

// Whichever method is kept, the file `handeye` writes is one its reader accepts (a rigid motion
// to 1e-6, last row exactly 0 0 0 1): on noisy views the solvers' raw rotations are not that.
TEST(HandEye, EveryMethodsSolutionIsAReadableFile) {
  const Data d = make(0.5, 0.1, 4);
  const HandEyeResult r = solve_eye_to_hand(d.arm, d.board);
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("sg_he_each_" + std::to_string(getpid()) + ".yaml"))
                              .string();
  for (const auto& s : r.solutions) {
    if (!s.ok) continue;
    HandEyeFile f;
    f.T_base_cam = s.T_base_cam;
    f.T_gripper_board = s.T_gripper_board;
    f.method = s.method;
    save_hand_eye(out, f);
    EXPECT_NO_THROW(load_hand_eye(out)) << s.method;
  }
  std::filesystem::remove(out);
}

TEST(HandEye, FilesRoundTripAndBadInputIsRejected) {
  const Data d = make(0, 0, 3);
  const auto dir = std::filesystem::temp_directory_path();
  const std::string poses = (dir / "sg_he_poses.yaml").string(),
                    out = (dir / "sg_he.yaml").string();
  save_poses(poses, d.arm);
  const auto back = load_poses(poses);
  ASSERT_EQ(back.size(), d.arm.size());
  EXPECT_LT(cv::norm(cv::Mat(back[5].matrix), cv::Mat(d.arm[5].matrix)), 1e-12);
  const HandEyeResult r = solve_eye_to_hand(back, d.board);
  save_hand_eye(out, hand_eye_file(r));
  const HandEyeFile back_he = load_hand_eye(out);
  EXPECT_LT(cv::norm(back_he.T_base_cam.translation() - d.T_base_cam.translation()), 1e-4);
  ASSERT_TRUE(back_he.T_gripper_board.has_value());
  EXPECT_LT(cv::norm(back_he.T_gripper_board->translation() - d.T_gripper_board.translation()),
            1e-4);
  EXPECT_EQ(back_he.method, r.chosen().method);
  EXPECT_DOUBLE_EQ(back_he.rms_mm, r.chosen().rms_mm);
  EXPECT_DOUBLE_EQ(back_he.rms_deg, r.chosen().rms_deg);
  EXPECT_EQ(back_he.methods.size(), r.solutions.size());
  EXPECT_THROW(
      solve_eye_to_hand(d.arm, std::vector<cv::Affine3d>(d.board.begin(), d.board.end() - 1)),
      std::invalid_argument);
  EXPECT_THROW(load_poses(out), std::runtime_error);  // no 'poses' list in a result file
  std::filesystem::remove(poses);
  std::filesystem::remove(out);
}

}  // namespace sg::calib
