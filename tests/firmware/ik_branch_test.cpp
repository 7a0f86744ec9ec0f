// solve_ik restricted to one branch (what a Cartesian line solves each tick) gives exactly the
// solution the full solve gives for that branch, and nothing else.
#include <gtest/gtest.h>

#include <random>

#include "core/kinematics/arm_model.hpp"
#include "core/kinematics/inverse.hpp"

namespace {

TEST(IkBranch, OneBranchEqualsThatBranchOfTheFullSolve) {
  armfw::ArmModel<float> m;
  ASSERT_TRUE(m.load(armfw::default_arm_config()));
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  int compared = 0;
  for (int k = 0; k < 500; ++k) {
    float q[6];
    for (float& v : q) v = u(rng);
    const armfw::Pose<float> pose = armfw::fk_tcp(m, q);
    armfw::IkSolution<float> all[armfw::kMaxIkSolutions];
    const int n = armfw::solve_ik(m, pose, q, all);
    for (int s = 0; s < n; ++s) {
      armfw::IkSolution<float> one[armfw::kMaxIkSolutions];
      const int n1 = armfw::solve_ik(m, pose, q, one, nullptr, uint8_t(1u << all[s].branch));
      ASSERT_EQ(n1, 1) << "pose " << k << " branch " << int(all[s].branch);
      EXPECT_EQ(one[0].branch, all[s].branch);
      EXPECT_EQ(one[0].in_limits, all[s].in_limits);
      for (int i = 0; i < 6; ++i) EXPECT_EQ(one[0].q[i], all[s].q[i]) << "pose " << k;
      ++compared;
    }
    armfw::IkSolution<float> none[armfw::kMaxIkSolutions];
    EXPECT_EQ(armfw::solve_ik(m, pose, q, none, nullptr, 0), 0);
  }
  EXPECT_GT(compared, 2000);
}

}  // namespace
