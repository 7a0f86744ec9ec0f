// Closed-form IK (all branches) next to orocos KDL's ChainIkSolverPos_LMA on the same poses;
// FK; trajectory planning and sampling in double and float.
//
//   bench_kinematics --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>

#include <random>
#include <string>
#include <vector>

#include "arm/arm_yaml.hpp"
#include "core/kinematics/inverse.hpp"
#include "core/motion/joint_trajectory.hpp"

namespace {

using armfw::kMaxJoints;

armfw::ArmConfig arm_config(const std::string& name) {
  return sg::arm::load_arm_yaml(std::string(SG_SOURCE_DIR) + "/firmware/arms/" + name + ".yaml");
}

// 1000 random joint vectors within limits, and their TCP poses.
struct PoseSet {
  armfw::ArmConfig cfg;
  armfw::ArmModel<double> md;
  armfw::ArmModel<float> mf;
  std::vector<std::array<double, kMaxJoints>> q;
  std::vector<armfw::Pose<double>> pd;
  std::vector<armfw::Pose<float>> pf;
  explicit PoseSet(const std::string& name) : cfg(arm_config(name)) {
    md.load(cfg);
    mf.load(cfg);
    std::mt19937_64 rng(5);
    for (int k = 0; k < 1000; ++k) {
      std::array<double, kMaxJoints> v;
      float vf[kMaxJoints];
      for (int i = 0; i < kMaxJoints; ++i) {
        std::uniform_real_distribution<double> u(cfg.joints[i].q_min, cfg.joints[i].q_max);
        v[i] = u(rng);
        vf[i] = float(v[i]);
      }
      q.push_back(v);
      pd.push_back(armfw::fk_tcp(md, v.data()));
      pf.push_back(armfw::fk_tcp(mf, vf));
    }
  }
};

const PoseSet& poses(int arm) {
  static const PoseSet puma("puma560"), desk("desktop6");
  return arm == 0 ? puma : desk;
}

KDL::Frame to_kdl(const armfw::Transform<double>& t) {
  return KDL::Frame(KDL::Rotation(t.R[0][0], t.R[0][1], t.R[0][2], t.R[1][0], t.R[1][1], t.R[1][2],
                                  t.R[2][0], t.R[2][1], t.R[2][2]),
                    KDL::Vector(t.p.x, t.p.y, t.p.z));
}

KDL::Chain kdl_chain(const armfw::ArmModel<double>& m) {
  KDL::Chain c;
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(m.base)));
  for (int i = 0; i < kMaxJoints; ++i)
    c.addSegment(KDL::Segment(
        KDL::Joint(KDL::Joint::RotZ),
        KDL::Frame::DH(m.link[i].a, m.link[i].alpha, m.link[i].d, m.link[i].theta_offset)));
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(m.tool)));
  return c;
}

void BM_IkAllBranchesDouble(benchmark::State& st) {
  const PoseSet& s = poses(int(st.range(0)));
  armfw::IkSolution<double> sol[armfw::kMaxIkSolutions];
  size_t k = 0;
  long found = 0, solved = 0;
  for (auto _ : st) {
    const int n = armfw::solve_ik(s.md, s.pd[k], s.q[k].data(), sol, nullptr);
    benchmark::DoNotOptimize(sol[0].q[0]);
    found += n;
    solved += n > 0;
    k = (k + 1) % s.pd.size();
  }
  st.counters["branches"] = benchmark::Counter(double(found) / st.iterations());
  st.counters["success"] = benchmark::Counter(double(solved) / st.iterations());
}

void BM_IkAllBranchesFloat(benchmark::State& st) {
  const PoseSet& s = poses(int(st.range(0)));
  armfw::IkSolution<float> sol[armfw::kMaxIkSolutions];
  size_t k = 0;
  long solved = 0;
  for (auto _ : st) {
    const int n = armfw::solve_ik(s.mf, s.pf[k], static_cast<const float*>(nullptr), sol, nullptr);
    benchmark::DoNotOptimize(sol[0].q[0]);
    solved += n > 0;
    k = (k + 1) % s.pf.size();
  }
  st.counters["success"] = benchmark::Counter(double(solved) / st.iterations());
}

// Solve + pick the nearest in-limit branch: what the firmware does per command.
void BM_IkNearestDouble(benchmark::State& st) {
  const PoseSet& s = poses(int(st.range(0)));
  double q[kMaxJoints];
  const double seed[kMaxJoints] = {};
  size_t k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(armfw::ik_nearest(s.md, s.pd[k], seed, q));
    k = (k + 1) % s.pd.size();
  }
}

// KDL Levenberg-Marquardt from a zero seed (default settings: eps 1e-5, 500 iterations):
// converged = the solver reports success; success = it also reproduces the pose (1e-5 m,
// 1e-3 rad); in_limits = those whose joints also fit the limits (modulo 2*pi).
void BM_KdlLma(benchmark::State& st) {
  const PoseSet& s = poses(int(st.range(0)));
  const KDL::Chain chain = kdl_chain(s.md);
  KDL::ChainIkSolverPos_LMA solver(chain);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::JntArray q0(6), q(6);
  size_t k = 0;
  long ok = 0, in_limits = 0, converged = 0;
  for (auto _ : st) {
    const int rc = solver.CartToJnt(q0, to_kdl(s.pd[k]), q);
    st.PauseTiming();
    KDL::Frame f;
    fk.JntToCart(q, f);
    const KDL::Twist e = KDL::diff(f, to_kdl(s.pd[k]));
    converged += rc >= 0;
    if (rc >= 0 && e.vel.Norm() < 1e-5 && e.rot.Norm() < 1e-3) {
      ++ok;
      bool lim = true;
      for (int i = 0; i < kMaxJoints; ++i) {
        const double v = q(i);
        bool any = false;
        for (int w = -2; w <= 2; ++w) {
          const double c = v + w * 2 * M_PI;
          any = any || (c >= s.cfg.joints[i].q_min && c <= s.cfg.joints[i].q_max);
        }
        lim = lim && any;
      }
      in_limits += lim;
    }
    st.ResumeTiming();
    k = (k + 1) % s.pd.size();
  }
  st.counters["converged"] = benchmark::Counter(double(converged) / st.iterations());
  st.counters["success"] = benchmark::Counter(double(ok) / st.iterations());
  st.counters["in_limits"] = benchmark::Counter(double(in_limits) / st.iterations());
}

void BM_FkDouble(benchmark::State& st) {
  const PoseSet& s = poses(0);
  size_t k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(armfw::fk_tcp(s.md, s.q[k].data()));
    k = (k + 1) % s.q.size();
  }
}

void BM_KdlFk(benchmark::State& st) {
  const PoseSet& s = poses(0);
  const KDL::Chain chain = kdl_chain(s.md);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::JntArray q(6);
  KDL::Frame f;
  size_t k = 0;
  for (auto _ : st) {
    for (int i = 0; i < kMaxJoints; ++i) q(i) = s.q[k][i];
    fk.JntToCart(q, f);
    benchmark::DoNotOptimize(f);
    k = (k + 1) % s.q.size();
  }
}

template <class T>
struct PlanCases {
  struct Case {
    T q0[kMaxJoints], v0[kMaxJoints], a0[kMaxJoints], q1[kMaxJoints];
  };
  std::vector<Case> c;
  armfw::JointLimits<T> lim[kMaxJoints];
  PlanCases(bool moving) {
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < kMaxJoints; ++i) lim[i] = {T(2), T(8), T(80)};
    for (int k = 0; k < 1000; ++k) {
      Case x;
      for (int i = 0; i < kMaxJoints; ++i) {
        x.q0[i] = T(2 * u(rng));
        x.q1[i] = T(2 * u(rng));
        x.v0[i] = moving ? T(u(rng)) : T(0);
        x.a0[i] = moving ? T(3 * u(rng)) : T(0);
      }
      c.push_back(x);
    }
  }
};

template <class T>
void BM_Plan(benchmark::State& st) {
  static const PlanCases<T> rest(false), moving(true);
  const PlanCases<T>& pc = st.range(0) ? moving : rest;
  armfw::JointTrajectory<T> tr;
  size_t k = 0;
  for (auto _ : st) {
    const auto& c = pc.c[k];
    benchmark::DoNotOptimize(tr.plan(kMaxJoints, c.q0, c.v0, c.a0, c.q1, pc.lim));
    k = (k + 1) % pc.c.size();
  }
}

template <class T>
void BM_Sample(benchmark::State& st) {
  static const PlanCases<T> rest(false);
  armfw::JointTrajectory<T> tr;
  const auto& c = rest.c[0];
  tr.plan(kMaxJoints, c.q0, c.v0, c.a0, c.q1, rest.lim);
  T q[kMaxJoints], v[kMaxJoints], a[kMaxJoints];
  T t = 0;
  const T dt = T(1e-3);
  for (auto _ : st) {
    tr.sample(t, q, v, a);
    benchmark::DoNotOptimize(q[0]);
    t += dt;
    if (t > tr.duration()) t = 0;
  }
}

}  // namespace

BENCHMARK(BM_IkAllBranchesDouble)->Arg(0)->Arg(1)->ArgName("arm");
BENCHMARK(BM_IkAllBranchesFloat)->Arg(0)->Arg(1)->ArgName("arm");
BENCHMARK(BM_IkNearestDouble)->Arg(0)->Arg(1)->ArgName("arm");
BENCHMARK(BM_KdlLma)->Arg(0)->Arg(1)->ArgName("arm")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FkDouble);
BENCHMARK(BM_KdlFk);
BENCHMARK(BM_Plan<double>)->Arg(0)->Arg(1)->ArgName("moving");
BENCHMARK(BM_Plan<float>)->Arg(0)->Arg(1)->ArgName("moving");
BENCHMARK(BM_Sample<double>);
BENCHMARK(BM_Sample<float>);

BENCHMARK_MAIN();
