// The daemon's parts on their own: the drop-oldest queue, pose stability, reachability.
#include <gtest/gtest.h>

#include <thread>

#include "core/arm_config.hpp"
#include "daemon/frame_queue.hpp"
#include "daemon/pose_stability.hpp"
#include "daemon/reachability.hpp"
#include "daemon/stage_metrics.hpp"

using namespace sg::daemon;
using namespace std::chrono_literals;

TEST(DropOldestQueue, KeepsTheNewestWhenFull) {
  DropOldestQueue<int> q(2);
  EXPECT_FALSE(q.push(1));
  EXPECT_FALSE(q.push(2));
  EXPECT_TRUE(q.push(3));  // 1 dropped
  EXPECT_TRUE(q.push(4));  // 2 dropped
  EXPECT_EQ(q.dropped(), 2u);
  EXPECT_EQ(q.pop(10ms), 3);
  EXPECT_EQ(q.pop(10ms), 4);
  EXPECT_FALSE(q.pop(10ms).has_value());
}

TEST(DropOldestQueue, CloseWakesAWaitingConsumer) {
  DropOldestQueue<int> q(1);
  std::thread t([&] { q.close(); });
  EXPECT_FALSE(q.pop(60s).has_value());
  t.join();
}

TEST(PoseStability, NeedsNAgreeingPosesAndRestartsOnAJump) {
  PoseStability s({3, 0.002, 0.01});
  const cv::Affine3d a(cv::Vec3d(0, 0, 0.3), cv::Vec3d(0.1, 0.2, 0.6));
  const cv::Affine3d b(cv::Vec3d(0, 0, 0.3), cv::Vec3d(0.1005, 0.2, 0.6));
  const cv::Affine3d far(cv::Vec3d(0, 0, 0.3), cv::Vec3d(0.11, 0.2, 0.6));
  const cv::Affine3d turned(cv::Vec3d(0, 0, 0.35), cv::Vec3d(0.1, 0.2, 0.6));
  EXPECT_FALSE(s.add(a));
  EXPECT_FALSE(s.add(b));
  EXPECT_FALSE(s.add(far));  // 10 mm away: the window restarts at it
  EXPECT_EQ(s.count(), 1);
  EXPECT_FALSE(s.add(a));
  EXPECT_FALSE(s.add(turned));  // 3 deg off: restarts again
  EXPECT_FALSE(s.add(a));
  EXPECT_FALSE(s.add(b));
  EXPECT_TRUE(s.add(a));
  EXPECT_NEAR(s.mean().translation()[0], (0.1 + 0.1005 + 0.1) / 3, 1e-12);
}

TEST(Reachability, ToolDownInFrontOfTheArmIsReachableFarAwayIsNot) {
  const ReachabilityCheck rc(armfw::default_arm_config());
  const std::array<double, 6> q0{};
  const cv::Affine3d down(cv::Vec3d(CV_PI, 0, 0), cv::Vec3d(0.20, 0.0, 0.05));
  const Reach r = rc.check(down, q0, 0.05);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_NEAR(cv::norm(r.T_base_tcp.translation() - down.translation()), 0, 1e-12);
  const Reach far =
      rc.check(cv::Affine3d(cv::Vec3d(CV_PI, 0, 0), cv::Vec3d(0.6, 0, 0.05)), q0, 0.05);
  EXPECT_FALSE(far.ok);
  EXPECT_EQ(far.why, "out_of_reach");
}

TEST(Reachability, PicksTheHalfTurnTwinNearerTheCurrentJoints) {
  const ReachabilityCheck rc(armfw::default_arm_config());
  // Yawed by 170 deg about the vertical: the wrist would turn far; the twin (-10 deg) is closer.
  const cv::Affine3d yawed =
      cv::Affine3d(cv::Vec3d(0, 0, 170 * CV_PI / 180)) * cv::Affine3d(cv::Vec3d(CV_PI, 0, 0));
  const cv::Affine3d T(yawed.rotation(), cv::Vec3d(0.2, 0, 0.05));
  const Reach r = rc.check(T, {}, 0.05);
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_TRUE(r.twin);
  EXPECT_LT(std::abs(r.q[5]), 1.0);
}

TEST(Reachability, PoseToLinkQuaternion) {
  const armfw::Pose3 p = to_pose3(cv::Affine3d(cv::Vec3d(CV_PI, 0, 0), cv::Vec3d(0.2, 0, 0.05)));
  EXPECT_NEAR(std::abs(p.q[1]), 1.0, 1e-6);
  EXPECT_NEAR(p.p[0], 0.2, 1e-7);
}

TEST(StageMetrics, MeanAndMax) {
  StageMetrics m;
  m.add("locate", 2.0);
  m.add("locate", 4.0);
  EXPECT_DOUBLE_EQ(m.get("locate").mean_ms(), 3.0);
  EXPECT_DOUBLE_EQ(m.get("locate").max_ms, 4.0);
  EXPECT_EQ(m.to_json()["locate"]["n"], 2);
}
