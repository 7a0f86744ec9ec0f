// Straight-line TCP motion: position linear, orientation by slerp, driven by a jerk-limited
// path parameter s(t) in [0, 1]; the closed-form IK runs every control step, choosing the
// solution nearest the previous joints (branch continuity).
//
//   armfw::CartesianLine<float> line;
//   LineStatus st = line.plan(model, q_now, goal, limits);  // refuses before moving
//   while (line.tick(dt, q_cmd, qd)) ...;                    // false once at the goal
//
// plan() walks the line beforehand in kCheckSteps steps: every point must have an in-limit IK
// solution continuing the previous one, at a distance from the wrist, elbow and shoulder
// singularities; otherwise the line is refused (kUnreachable / kOutOfLimits / kSingular).
// The same walk can be spread over control ticks: plan_begin(), then plan_steps(k) until it
// returns false, then plan_end() (what plan() does in one call, with identical results):
//
//   LineStatus st = line.plan_begin(model, q_now, goal, limits);
//   while (st == LineStatus::kOk && line.plan_steps(4)) { /* next tick */ }  // 4 IK solves
//   if (st == LineStatus::kOk) st = line.plan_end();
// The same walk measures the joint-space speed |dq/ds| and curvature |d2q/ds2| along the line,
// and the path parameter's velocity/acceleration/jerk limits are lowered so that no joint
// exceeds its v_max / a_max (slow-down for the worst point of the line, applied to the whole
// line). The model is referenced, not copied: it must outlive the motion.
#pragma once

#include <cmath>
#include <cstdint>

#include "core/kinematics/inverse.hpp"
#include "core/motion/joint_trajectory.hpp"

namespace armfw {

// Mirrors NackReason (proto/armlink.proto).
enum class LineStatus : uint8_t {
  kOk = 0,
  kBadInput = 1,     // NACK_MALFORMED
  kOutOfLimits = 3,  // NACK_OUT_OF_LIMITS: a point of the line needs a joint outside its limits
  kUnreachable = 4,  // NACK_UNREACHABLE: a point of the line is outside the workspace
  kSingular = 10,    // NACK_SINGULAR_PATH: the line passes a singularity or flips branch
  kIkLost = 5,       // FAULT_IK_LOST (FaultCode): continuity lost while moving
};

template <class T>
struct LineLimits {
  T v = T(0.10), a = T(0.5), j = T(5.0);    // TCP: m/s, m/s^2, m/s^3
  T w = T(1.0), aw = T(4.0), jw = T(40.0);  // orientation: rad/s, rad/s^2, rad/s^3
  T speed_scale = 1;                        // (0, 1]
  // Refusal margins from the singularities.
  T min_wrist_sin = T(0.02), min_elbow_sin = T(0.02), min_shoulder_r = T(0.005);
};

template <class T>
class CartesianLine {
 public:
  static constexpr int kCheckSteps = 128;
  static_assert((kCheckSteps & (kCheckSteps - 1)) == 0, "x / ds == x * kCheckSteps needs a power of two");

  LineStatus plan(const ArmModel<T>& m, const T q_start[kMaxJoints], const Pose<T>& goal,
                  const LineLimits<T>& lim = {}) {
    const LineStatus st = plan_begin(m, q_start, goal, lim);
    if (st != LineStatus::kOk) return st;
    while (plan_steps(kCheckSteps)) {
    }
    return plan_end();
  }

  // The first part of plan(): the line's ends, nothing walked yet. kOk = the walk can start.
  LineStatus plan_begin(const ArmModel<T>& m, const T q_start[kMaxJoints], const Pose<T>& goal,
                        const LineLimits<T>& lim = {}) {
    model_ = &m;
    t_ = 0;
    active_ = false;
    branch_mask_ = 0xFF;
    fault_ = LineStatus::kOk;
    duration_ = 0;
    walk_k_ = kCheckSteps + 1;  // nothing to walk unless the start is accepted
    walk_status_ = LineStatus::kBadInput;
    for (int i = 0; i < kMaxJoints; ++i) {
      if (!std::isfinite(q_start[i])) return LineStatus::kBadInput;
      q_[i] = q_start[i];
      qd_[i] = 0;
    }
    if (!detail::finite_pose(goal)) return LineStatus::kBadInput;
    const Pose<T> start = fk_tcp(m, q_start);
    p0_ = start.p;
    p1_ = goal.p;
    r0_ = to_quat(start.R);
    r1_ = to_quat(goal.R);
    // slerp(r0, r1, s) with what does not depend on s worked out once (as slerp() does it).
    T c = r0_.w * r1_.w + r0_.x * r1_.x + r0_.y * r1_.y + r0_.z * r1_.z;
    rb_ = r1_;
    if (c < 0) {
      rb_ = {-r1_.w, -r1_.x, -r1_.y, -r1_.z};
      c = -c;
    }
    slerp_lerp_ = !(c < T(0.9995));
    slerp_th_ = slerp_lerp_ ? T(0) : std::acos(c);
    slerp_sn_ = slerp_lerp_ ? T(1) : std::sin(slerp_th_);
    lim_ = lim;
    length_ = norm(p1_ - p0_);
    angle_ = quat_angle(r0_, r1_);
    for (int i = 0; i < kMaxJoints; ++i) {
      walk_q_[i] = q_start[i];
      dq_max_[i] = ddq_max_[i] = d_prev_[i] = 0;
    }
    walk_mask_ = 0xFF;
    walk_k_ = 1;
    walk_status_ = LineStatus::kOk;
    return LineStatus::kOk;
  }

  // What a point of the walk costs, in one-branch IK solutions: one that solves every branch
  // (the first point, or when the tracked branch fails or jumps) counts kFullSolveCost.
  static constexpr int kFullSolveCost = 3;

  // Walks as many more points of the line as `budget` one-branch IK solutions pay for (a point
  // that solves every branch costs kFullSolveCost). When a point's tracked branch fails and
  // what is left cannot pay for the full solve, the next call does it: a call never solves
  // more than max(budget, kFullSolveCost), and the walk is the same whatever the budgets.
  // True while points are left (call again); false once the walk is over, by reaching the end
  // or by a refusal (plan_end() says which).
  bool plan_steps(int budget) {
    const T ds = T(1) / kCheckSteps;
    const T per_ds = T(kCheckSteps);  // x / ds, exactly (a power of two)
    IkSolution<T> sol[kMaxIkSolutions];  // out here: zeroing it is ~200 instructions on the M4
    const ArmModel<T>& m = *model_;
    T* q = walk_q_;
    bool first = true;  // the first point of a call is always walked (progress)
    for (; walk_k_ <= kCheckSteps; ++walk_k_, first = false) {
      const int k = walk_k_;
      const bool full = walk_mask_ == 0xFF;
      if (budget < (full ? kFullSolveCost : 1) && !first) break;
      budget -= full ? kFullSolveCost : 1;
      IkStatus st;
      // As tick() will: the branch of the last step alone, all branches if it fails or jumps.
      const Pose<T> pose = pose_at(T(k) * ds);
      int nsol = solve_ik(m, pose, q, sol, &st, walk_mask_);
      int b = st == IkStatus::kOk ? best_solution(m, sol, nsol, q) : -1;
      for (int i = 0; b >= 0 && i < kMaxJoints; ++i)
        if (std::fabs(sol[b].q[i] - q[i]) > T(0.25)) b = -1;
      if (b < 0 && !full) {
        if (budget < kFullSolveCost) {  // this point again next call, every branch
          walk_mask_ = 0xFF;
          return true;
        }
        budget -= kFullSolveCost;
        nsol = solve_ik(m, pose, q, sol, &st);
        b = st == IkStatus::kOk ? best_solution(m, sol, nsol, q) : -1;
      }
      if (st != IkStatus::kOk)
        return stop_walk(st == IkStatus::kOutOfReach ? LineStatus::kUnreachable
                                                     : LineStatus::kOutOfLimits);
      // Every branch solved and the nearest still jumps: a branch flip (sol[-1] before).
      if (b < 0) return stop_walk(LineStatus::kSingular);
      walk_mask_ = uint8_t(1u << sol[b].branch);
      const IkSolution<T>& s = sol[b];
      if (s.wrist_sin < lim_.min_wrist_sin || s.elbow_sin < lim_.min_elbow_sin ||
          s.shoulder_r < lim_.min_shoulder_r)
        return stop_walk(LineStatus::kSingular);
      for (int i = 0; i < kMaxJoints; ++i) {
        const T d = (s.q[i] - q[i]) * per_ds;
        // A jump larger than a quarter turn per step is a branch flip, not motion.
        if (std::fabs(s.q[i] - q[i]) > T(0.25)) return stop_walk(LineStatus::kSingular);
        if (std::fabs(d) > dq_max_[i]) dq_max_[i] = std::fabs(d);
        const T dd = std::fabs((d - d_prev_[i]) * per_ds);
        if (k > 1 && dd > ddq_max_[i]) ddq_max_[i] = dd;
        d_prev_[i] = d;
        q[i] = s.q[i];
      }
    }
    return walk_k_ <= kCheckSteps;
  }

  // After the walk: the refusal it ended with, or the path parameter's limits and its plan.
  LineStatus plan_end() {
    if (walk_status_ != LineStatus::kOk) return walk_status_;
    if (walk_k_ <= kCheckSteps) return LineStatus::kBadInput;  // the walk is not over
    const ArmModel<T>& m = *model_;
    const LineLimits<T>& lim = lim_;
    const T length = length_, angle = angle_;
    for (int i = 0; i < kMaxJoints; ++i) q_goal_[i] = walk_q_[i];

    // Path-parameter limits: Cartesian ones, then lowered for the joints (with margin for the
    // finite-difference estimates).
    const T sc = (lim.speed_scale > 0 && lim.speed_scale <= 1) ? lim.speed_scale : T(1);
    const T big = T(1e6);
    T vs = big, as = big, js = big;
    if (length > 0) {
      vs = fmin_(vs, lim.v / length);
      as = fmin_(as, lim.a / length);
      js = fmin_(js, lim.j / length);
    }
    if (angle > 0) {
      vs = fmin_(vs, lim.w / angle);
      as = fmin_(as, lim.aw / angle);
      js = fmin_(js, lim.jw / angle);
    }
    constexpr T kMargin = T(0.8);
    for (int i = 0; i < kMaxJoints; ++i) {
      if (dq_max_[i] > 0) {
        vs = fmin_(vs, kMargin * m.v_max[i] / dq_max_[i]);
        as = fmin_(as, T(0.5) * kMargin * m.a_max[i] / dq_max_[i]);
        js = fmin_(js, T(0.25) * kMargin * m.j_max[i] / dq_max_[i]);
      }
      if (ddq_max_[i] > 0)
        vs = fmin_(vs, std::sqrt(T(0.5) * kMargin * m.a_max[i] / ddq_max_[i]));
    }
    if (vs >= big) {  // zero-length line: nothing to do
      duration_ = 0;
      return LineStatus::kOk;
    }
    const JointLimits<T> sl{vs, as, js};
    const T s0 = 0, s1 = 1;
    if (!path_.plan(1, &s0, nullptr, nullptr, &s1, &sl, sc)) return LineStatus::kBadInput;
    duration_ = path_.duration();
    active_ = true;
    return LineStatus::kOk;
  }

  // Advances by dt. Writes the commanded joints and velocities; returns true while moving,
  // false once the goal is reached (q_out = the goal joints) or on a fault (status()).
  bool tick(T dt, T q_out[kMaxJoints], T qd_out[kMaxJoints]) {
    if (active_) {
      t_ += dt;
      T s = 1, sd = 0;
      path_.sample(t_, &s, &sd, nullptr);
      IkSolution<T> sol[kMaxIkSolutions];
      IkStatus st;
      // The start checked the whole line clear of singularities, so the branch of the last
      // step is the nearest one: solve that branch alone (a third of the work), and all of
      // them only if it fails.
      int n = solve_ik(*model_, pose_at(s), q_, sol, &st, branch_mask_);
      int b = st == IkStatus::kOk ? best_solution(*model_, sol, n, q_) : -1;
      for (int i = 0; b >= 0 && i < kMaxJoints; ++i)
        if (std::fabs(sol[b].q[i] - q_[i]) > T(2) * model_->v_max[i] * dt + T(1e-3)) b = -1;
      if (b < 0 && branch_mask_ != 0xFF) {
        n = solve_ik(*model_, pose_at(s), q_, sol, &st);
        b = st == IkStatus::kOk ? best_solution(*model_, sol, n, q_) : -1;
      }
      if (b >= 0) branch_mask_ = uint8_t(1u << sol[b].branch);
      if (b < 0) {
        fault_ = LineStatus::kIkLost;
        active_ = false;
      } else {
        for (int i = 0; i < kMaxJoints; ++i) {
          // More than twice the joint's speed limit in one step: the branch was lost.
          if (std::fabs(sol[b].q[i] - q_[i]) > T(2) * model_->v_max[i] * dt + T(1e-3)) {
            fault_ = LineStatus::kIkLost;
            active_ = false;
          }
        }
        if (active_) {
          for (int i = 0; i < kMaxJoints; ++i) {
            qd_[i] = dt > 0 ? (sol[b].q[i] - q_[i]) / dt : T(0);
            q_[i] = sol[b].q[i];
          }
          if (!(t_ < duration_)) {
            active_ = false;
            for (int i = 0; i < kMaxJoints; ++i) qd_[i] = 0;
          }
        }
      }
      if (!active_)
        for (int i = 0; i < kMaxJoints; ++i) qd_[i] = 0;
    }
    for (int i = 0; i < kMaxJoints; ++i) {
      q_out[i] = q_[i];
      qd_out[i] = qd_[i];
    }
    return active_;
  }

  T duration() const { return duration_; }
  T time() const { return t_; }
  LineStatus status() const { return fault_; }
  // Joint vector at the end of the line, found by plan().
  const T* goal_joints() const { return q_goal_; }
  // The TCP pose on the line at path parameter s in [0, 1].
  Pose<T> pose_at(T s) const {
    Pose<T> p;
    p.p = p0_ + s * (p1_ - p0_);
    // slerp(r0_, r1_, s), its constant part from plan_begin(): the same arithmetic, without an
    // acos and a sin per point.
    T ka = 1 - s, kb = s;
    if (!slerp_lerp_) {
      ka = std::sin((1 - s) * slerp_th_) / slerp_sn_;
      kb = std::sin(s * slerp_th_) / slerp_sn_;
    }
    Quat<T> r{ka * r0_.w + kb * rb_.w, ka * r0_.x + kb * rb_.x, ka * r0_.y + kb * rb_.y,
              ka * r0_.z + kb * rb_.z};
    const T n = std::sqrt(r.w * r.w + r.x * r.x + r.y * r.y + r.z * r.z);
    p.R = to_matrix(Quat<T>{r.w / n, r.x / n, r.y / n, r.z / n});
    return p;
  }
  // Path parameter at the current time.
  T s_now() const {
    if (!(duration_ > 0)) return T(1);
    T s = 1;
    path_.sample(t_, &s, nullptr, nullptr);
    return s;
  }

 private:
  static T fmin_(T a, T b) { return a < b ? a : b; }
  bool stop_walk(LineStatus why) {
    walk_status_ = why;
    walk_k_ = kCheckSteps + 1;
    return false;
  }

  const ArmModel<T>* model_ = nullptr;
  Vec3<T> p0_, p1_;
  Quat<T> r0_, r1_, rb_;  // rb_: r1_ on r0_'s side (slerp's shortest arc)
  T slerp_th_ = 0, slerp_sn_ = 1;
  bool slerp_lerp_ = true;
  JointTrajectory<T> path_;
  T duration_ = 0, t_ = 0;
  bool active_ = false;
  uint8_t branch_mask_ = 0xFF;  // the branch the last step took (0xFF: not yet known)
  LineStatus fault_ = LineStatus::kOk;
  T q_[kMaxJoints] = {}, qd_[kMaxJoints] = {};
  T q_goal_[kMaxJoints] = {};
  // The walk of plan_begin() / plan_steps() / plan_end().
  LineLimits<T> lim_;
  T length_ = 0, angle_ = 0;
  T walk_q_[kMaxJoints] = {}, dq_max_[kMaxJoints] = {}, ddq_max_[kMaxJoints] = {},
    d_prev_[kMaxJoints] = {};
  int walk_k_ = kCheckSteps + 1;  // next point to walk (1..kCheckSteps)
  uint8_t walk_mask_ = 0xFF;
  LineStatus walk_status_ = LineStatus::kBadInput;
};

}  // namespace armfw
