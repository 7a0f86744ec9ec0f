// The grasp sequence (MoveToPose with approach, grip, retreat) on the real firmware under QEMU:
// closed-form IK, straight lines and the S-curve trajectories all run in float on the M4 build.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include "core/arm_config.hpp"
#include "core/kinematics/arm_model.hpp"
#include "link/arm_client.hpp"
#include "qemu_machine.hpp"

namespace {

using namespace std::chrono_literals;

TEST(GraspOnQemu, ApproachGripRetreatEndsAboveTheTargetHoldingThePart) {
  std::filesystem::path elf;
  if (const std::string why = sg::test::guest_missing("armfw.elf", elf); !why.empty())
    GTEST_SKIP() << why;
  sg::test::QemuMachine m(elf);
  sg::test::SerialRelay relay(m.serial_fd());
  ASSERT_TRUE(relay.wait_ready(10s).has_value());

  // A reachable grasp pose: FK (host, double) of a joint configuration inside the limits.
  const armfw::ArmConfig cfg = armfw::default_arm_config();
  armfw::ArmModel<double> model;
  ASSERT_TRUE(model.load(cfg));
  const double q[armfw::kMaxJoints] = {0.3, 0.5, -0.4, 0.2, 0.6, -0.3};
  const armfw::Transform<double> T = armfw::fk_tcp(model, q);
  const armfw::Quat<double> o = armfw::to_quat(T.R);
  armfw::Pose3 target;
  target.p[0] = float(T.p.x), target.p[1] = float(T.p.y), target.p[2] = float(T.p.z);
  target.q[0] = float(o.w), target.q[1] = float(o.x), target.q[2] = float(o.y),
  target.q[3] = float(o.z);
  const double approach = 0.04, retreat = 0.05;

  sg::link::ArmClient arm(relay.pty_path());
  arm.connect();
  std::vector<armlink_MotionPhase> phases;
  arm.on_telemetry([&](const armlink_Telemetry& t) {
    if (phases.empty() || phases.back() != t.phase) phases.push_back(t.phase);
  });
  const sg::link::Result r = arm.move_to_pose(target, float(approach), float(retreat), true);
  ASSERT_TRUE(r.ok) << r.error_text();
  const auto fin = arm.wait_idle(30s);
  ASSERT_TRUE(fin.has_value()) << "the grasp did not finish";
  EXPECT_EQ(fin->state, armlink_ArmState_STATE_IDLE);
  EXPECT_TRUE(fin->gripper_closed);

  // Phases in order: to pre-grasp, approach, grip, retreat.
  const std::vector<armlink_MotionPhase> want = {
      armlink_MotionPhase_PHASE_TO_PREGRASP, armlink_MotionPhase_PHASE_APPROACH,
      armlink_MotionPhase_PHASE_GRIP, armlink_MotionPhase_PHASE_RETREAT};
  size_t k = 0;
  for (armlink_MotionPhase p : phases)
    if (k < want.size() && p == want[k]) ++k;
  EXPECT_EQ(k, want.size()) << "phases out of order or missing";

  // The TCP ends `retreat` above the grasp pose along the tool's -z (FK of q_cmd on the MCU).
  ASSERT_TRUE(fin->has_tcp);
  const double ex = T.p.x - retreat * T.R[0][2], ey = T.p.y - retreat * T.R[1][2],
               ez = T.p.z - retreat * T.R[2][2];
  const double err =
      std::hypot(fin->tcp.position.x - ex, fin->tcp.position.y - ey, fin->tcp.position.z - ez);
  EXPECT_LT(err, 1e-3) << "TCP " << fin->tcp.position.x << " " << fin->tcp.position.y << " "
                       << fin->tcp.position.z << " vs " << ex << " " << ey << " " << ez;
}

}  // namespace
