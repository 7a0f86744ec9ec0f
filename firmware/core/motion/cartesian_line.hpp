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

  LineStatus plan(const ArmModel<T>& m, const T q_start[kMaxJoints], const Pose<T>& goal,
                  const LineLimits<T>& lim = {}) {
    model_ = &m;
    t_ = 0;
    active_ = false;
    branch_mask_ = 0xFF;
    fault_ = LineStatus::kOk;
    duration_ = 0;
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
    const T length = norm(p1_ - p0_), angle = quat_angle(r0_, r1_);

    // Walk the line: reachability, limits, singularity margins, continuity, |q'| and |q''|.
    T dq_max[kMaxJoints] = {}, ddq_max[kMaxJoints] = {}, d_prev[kMaxJoints] = {};
    T q[kMaxJoints];
    for (int i = 0; i < kMaxJoints; ++i) q[i] = q_start[i];
    const T ds = T(1) / kCheckSteps;
    uint8_t mask = 0xFF;
    for (int k = 1; k <= kCheckSteps; ++k) {
      IkSolution<T> sol[kMaxIkSolutions];
      IkStatus st;
      // As tick() will: the branch of the last step alone, all branches if it fails or jumps
      // (a third of the work on the MCU, where this walk runs inside the MoveToPose command).
      int n = solve_ik(m, pose_at(T(k) * ds), q, sol, &st, mask);
      int b = st == IkStatus::kOk ? best_solution(m, sol, n, q) : -1;
      if (b >= 0)
        for (int i = 0; i < kMaxJoints; ++i)
          if (std::fabs(sol[b].q[i] - q[i]) > T(0.25)) b = -1;
      if (b < 0 && mask != 0xFF) {
        n = solve_ik(m, pose_at(T(k) * ds), q, sol, &st);
        b = st == IkStatus::kOk ? best_solution(m, sol, n, q) : -1;
      }
      if (st == IkStatus::kOutOfReach) return LineStatus::kUnreachable;
      if (st != IkStatus::kOk) return LineStatus::kOutOfLimits;
      mask = uint8_t(1u << sol[b].branch);
      const IkSolution<T>& s = sol[b];
      if (s.wrist_sin < lim.min_wrist_sin || s.elbow_sin < lim.min_elbow_sin ||
          s.shoulder_r < lim.min_shoulder_r)
        return LineStatus::kSingular;
      for (int i = 0; i < kMaxJoints; ++i) {
        const T d = (s.q[i] - q[i]) / ds;
        // A jump larger than a quarter turn per step is a branch flip, not motion.
        if (std::fabs(s.q[i] - q[i]) > T(0.25)) return LineStatus::kSingular;
        if (std::fabs(d) > dq_max[i]) dq_max[i] = std::fabs(d);
        if (k > 1 && std::fabs((d - d_prev[i]) / ds) > ddq_max[i])
          ddq_max[i] = std::fabs((d - d_prev[i]) / ds);
        d_prev[i] = d;
        q[i] = s.q[i];
      }
    }
    for (int i = 0; i < kMaxJoints; ++i) q_goal_[i] = q[i];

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
      if (dq_max[i] > 0) {
        vs = fmin_(vs, kMargin * m.v_max[i] / dq_max[i]);
        as = fmin_(as, T(0.5) * kMargin * m.a_max[i] / dq_max[i]);
        js = fmin_(js, T(0.25) * kMargin * m.j_max[i] / dq_max[i]);
      }
      if (ddq_max[i] > 0) vs = fmin_(vs, std::sqrt(T(0.5) * kMargin * m.a_max[i] / ddq_max[i]));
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
      if (b >= 0) {
        for (int i = 0; i < kMaxJoints; ++i)
          if (std::fabs(sol[b].q[i] - q_[i]) > T(2) * model_->v_max[i] * dt + T(1e-3)) b = -1;
      }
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
    p.R = to_matrix(slerp(r0_, r1_, s));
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

  const ArmModel<T>* model_ = nullptr;
  Vec3<T> p0_, p1_;
  Quat<T> r0_, r1_;
  JointTrajectory<T> path_;
  T duration_ = 0, t_ = 0;
  bool active_ = false;
  uint8_t branch_mask_ = 0xFF;  // the branch the last step took (0xFF: not yet known)
  LineStatus fault_ = LineStatus::kOk;
  T q_[kMaxJoints] = {}, qd_[kMaxJoints] = {};
  T q_goal_[kMaxJoints] = {};
};

}  // namespace armfw
