// FK against an independent implementation: orocos KDL on the same D-H tables.
#include <gtest/gtest.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/frames.hpp>

#include "arm_files.hpp"

namespace {

using armfw::kMaxJoints;

KDL::Frame to_kdl(const armfw::Transform<double>& t) {
  return KDL::Frame(KDL::Rotation(t.R[0][0], t.R[0][1], t.R[0][2], t.R[1][0], t.R[1][1], t.R[1][2],
                                  t.R[2][0], t.R[2][1], t.R[2][2]),
                    KDL::Vector(t.p.x, t.p.y, t.p.z));
}

KDL::Chain kdl_chain(const armfw::ArmModel<double>& m) {
  KDL::Chain c;
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(m.base)));
  for (int i = 0; i < kMaxJoints; ++i) {
    const auto& l = m.link[i];
    // Segment pose = Rz(q) * DH(a, alpha, d, theta_offset) = Rz(q + offset) Tz(d) Tx(a) Rx(alpha).
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                              KDL::Frame::DH(l.a, l.alpha, l.d, l.theta_offset)));
  }
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(m.tool)));
  return c;
}

TEST(FkKdl, AgreesOnShippedArms) {
  for (const char* arm : {"puma560", "desktop6"}) {
    const armfw::ArmConfig cfg = sg::test::shipped_arm(arm);
    armfw::ArmModel<double> m;
    ASSERT_TRUE(m.load(cfg));
    const KDL::Chain chain = kdl_chain(m);
    ASSERT_EQ(chain.getNrOfJoints(), 6u);
    KDL::ChainFkSolverPos_recursive fk(chain);
    std::mt19937_64 rng(11);
    double worst = 0;
    for (int k = 0; k < 20000; ++k) {
      double q[kMaxJoints];
      sg::test::random_joints(cfg, rng, q);
      KDL::JntArray jq(6);
      for (int i = 0; i < kMaxJoints; ++i) jq(i) = q[i];
      KDL::Frame ref;
      ASSERT_GE(fk.JntToCart(jq, ref), 0);
      const armfw::Transform<double> got = armfw::fk_tcp(m, q);
      for (int r = 0; r < 3; ++r) {
        worst = std::max(worst, std::fabs(ref.p(r) - got.p[r]));
        for (int col = 0; col < 3; ++col)
          worst = std::max(worst, std::fabs(ref.M(r, col) - got.R[r][col]));
      }
    }
    EXPECT_LT(worst, 1e-12) << arm;
  }
}

// The float model agrees with KDL (double) to float precision.
TEST(FkKdl, FloatModelAgrees) {
  const armfw::ArmConfig cfg = sg::test::shipped_arm("desktop6");
  armfw::ArmModel<double> md;
  armfw::ArmModel<float> mf;
  ASSERT_TRUE(md.load(cfg) && mf.load(cfg));
  const KDL::Chain chain = kdl_chain(md);  // the solver keeps a reference
  KDL::ChainFkSolverPos_recursive fk(chain);
  std::mt19937_64 rng(12);
  for (int k = 0; k < 2000; ++k) {
    float q[kMaxJoints];
    sg::test::random_joints(cfg, rng, q);
    KDL::JntArray jq(6);
    for (int i = 0; i < kMaxJoints; ++i) jq(i) = q[i];
    KDL::Frame ref;
    fk.JntToCart(jq, ref);
    const armfw::Transform<float> got = armfw::fk_tcp(mf, q);
    for (int r = 0; r < 3; ++r) ASSERT_NEAR(ref.p(r), got.p[r], 1e-5);
  }
}

}  // namespace
