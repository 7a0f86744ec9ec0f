// The grasp sequence behind a move-to-pose command with approach and retreat:
//
//   TO_PREGRASP  joint move (S-curve) to the pre-grasp pose: target shifted by `approach`
//                along the tool's -z
//   APPROACH     straight line to the target
//   GRIP         gripper closes; wait gripper_time_s
//   RETREAT      straight line to the target shifted by `retreat` along the tool's -z
//   TO_PLACE     (optional) joint move to the place pose
//   RELEASE      (optional) gripper opens; wait gripper_time_s
//   DONE
//
//   armfw::GraspSequence<float> g;
//   GraspRefusal r = g.start(model, cfg, q_now, request);   // everything checked up front
//   each 1 ms: GraspPhase ph = g.tick(0.001f, q_cmd, qd, &gripper_closed);
//
// start() solves every IK and walks both lines before the arm moves; a refusal carries the
// reason (values mirror NackReason in proto/armlink.proto), and the sequence stays idle.
// Phases mirror MotionPhase. The model must outlive the sequence.
//
// The same checks spread over control ticks (a line walk is 128 IK solutions, too much for one
// 1 ms tick on the MCU): begin() checks the request, solves the pre-grasp pose and plans the
// joint move there; then check(k), once per tick, walks as many points of the lines as k IK
// solutions pay for (or takes the next step between them) and returns kChecking until the
// verdict: kNone = every check passed and the sequence is at TO_PREGRASP, anything else the
// refusal. start() is begin() plus check() until the verdict; both give the same answer and
// the same motion.
//
//   GraspRefusal r = g.begin(model, cfg, q_now, request);
//   while (r == GraspRefusal::kChecking) r = g.check(4);   // one call per tick
#pragma once

#include <cstdint>

#include "core/arm_config.hpp"
#include "core/motion/cartesian_line.hpp"
#include "core/motion/joint_trajectory.hpp"

namespace armfw {

// Values of MotionPhase.
enum class GraspPhase : uint8_t {
  kNone = 0,
  kToPregrasp = 2,
  kApproach = 3,
  kGrip = 4,
  kRetreat = 5,
  kToPlace = 6,
  kRelease = 7,
  kDone = 9,
};

// Values of NackReason.
enum class GraspRefusal : uint8_t {
  kNone = 0,
  kMalformed = 1,
  kOutOfLimits = 3,
  kUnreachable = 4,
  kOrientation = 5,
  kAllBranchesLimited = 6,
  kSingularPath = 10,
  kChecking = 0xFF,  // not a verdict: check() has more to do
};

template <class T>
struct GraspRequest {
  Pose<T> target;        // T_base_tcp at the grasp
  T approach = T(0.05);  // m, pre-grasp distance along the tool's -z (>= 0)
  T retreat = T(0.05);   // m, retreat distance along the tool's -z (>= 0)
  bool has_place = false;
  Pose<T> place;       // T_base_tcp where the part is released
  T speed_scale = 1;   // joint moves and lines, (0, 1]
  LineLimits<T> line;  // straight-line limits
};

template <class T>
class GraspSequence {
 public:
  GraspRefusal start(const ArmModel<T>& m, const ArmConfig& cfg, const T q_now[kMaxJoints],
                     const GraspRequest<T>& req) {
    GraspRefusal r = begin(m, cfg, q_now, req);
    while (r == GraspRefusal::kChecking) r = check(CartesianLine<T>::kCheckSteps);
    return r;
  }

  // The cheap part of start(): the request's fields, the pre-grasp IK and the joint move to
  // it. kChecking: the lines are left to check(); any other value is the refusal.
  GraspRefusal begin(const ArmModel<T>& m, const ArmConfig& cfg, const T q_now[kMaxJoints],
                     const GraspRequest<T>& req) {
    phase_ = GraspPhase::kNone;
    stage_ = Stage::kIdle;
    model_ = &m;
    gripper_time_ = cfg.gripper_time_s;
    has_place_ = req.has_place;
    speed_ = (req.speed_scale > 0 && req.speed_scale <= 1) ? req.speed_scale : T(1);
    if (!(req.approach >= 0) || !(req.retreat >= 0) || !detail::finite_pose(req.target) ||
        (req.has_place && !detail::finite_pose(req.place)))
      return GraspRefusal::kMalformed;
    for (int i = 0; i < kMaxJoints; ++i) {
      if (!std::isfinite(q_now[i])) return GraspRefusal::kMalformed;
      q_[i] = q_now[i];
      qd_[i] = 0;
      lim_[i] = {m.v_max[i], m.a_max[i], m.j_max[i]};
    }
    // Pre-grasp joints, and the joint move there.
    T q_pre[kMaxJoints];
    GraspRefusal r = from_ik(ik_nearest(m, offset(req.target, req.approach), q_now, q_pre));
    if (r != GraspRefusal::kNone) return r;
    if (!move_.plan(kMaxJoints, q_now, nullptr, nullptr, q_pre, lim_, speed_))
      return GraspRefusal::kMalformed;
    // The approach line from there; check() walks it, then the retreat line.
    line_ = req.line;
    line_.speed_scale = speed_;
    retreat_goal_ = offset(req.target, req.retreat);
    place_ = req.place;
    r = from_line(approach_.plan_begin(m, q_pre, req.target, line_));
    if (r != GraspRefusal::kNone) return r;
    stage_ = Stage::kApproach;
    return GraspRefusal::kChecking;
  }

  // One slice of the checks begin() left: as much of a line walk as `budget` one-branch IK
  // solutions pay for (CartesianLine::plan_steps), or the step from one check to the next.
  // kChecking while there is more; then the verdict (kNone: the sequence is ready at
  // TO_PREGRASP). A refusal leaves the sequence idle.
  GraspRefusal check(int budget) {
    GraspRefusal r = GraspRefusal::kNone;
    switch (stage_) {
      case Stage::kIdle:
        return GraspRefusal::kMalformed;  // nothing begun
      case Stage::kApproach:
        if (approach_.plan_steps(budget)) return GraspRefusal::kChecking;
        stage_ = Stage::kApproachEnd;
        return GraspRefusal::kChecking;
      case Stage::kApproachEnd:
        r = from_line(approach_.plan_end());
        if (r == GraspRefusal::kNone)
          r = from_line(retreat_.plan_begin(*model_, approach_.goal_joints(), retreat_goal_, line_));
        if (r != GraspRefusal::kNone) return refuse(r);
        stage_ = Stage::kRetreat;
        return GraspRefusal::kChecking;
      case Stage::kRetreat:
        if (retreat_.plan_steps(budget)) return GraspRefusal::kChecking;
        stage_ = Stage::kRetreatEnd;
        return GraspRefusal::kChecking;
      case Stage::kRetreatEnd:
        r = from_line(retreat_.plan_end());
        if (r != GraspRefusal::kNone) return refuse(r);
        if (has_place_) {
          stage_ = Stage::kPlace;
          return GraspRefusal::kChecking;
        }
        break;
      case Stage::kPlace:
        r = from_ik(ik_nearest(*model_, place_, retreat_.goal_joints(), q_place_));
        if (r != GraspRefusal::kNone) return refuse(r);
        break;
      case Stage::kReady:
        return GraspRefusal::kNone;
    }
    stage_ = Stage::kReady;
    t_ = 0;
    gripper_closed_ = false;
    phase_ = GraspPhase::kToPregrasp;
    return GraspRefusal::kNone;
  }

  // A check under way (begin() accepted, no verdict yet).
  bool checking() const { return stage_ != Stage::kIdle && stage_ != Stage::kReady; }
  // Drops a check under way; the sequence is idle afterwards (a running one is left alone:
  // the caller ends that by not ticking it).
  void cancel() {
    if (checking()) stage_ = Stage::kIdle;
  }

  // One control step. Returns the phase after the step (kDone at the end; kNone if idle or
  // after a fault, see fault()).
  GraspPhase tick(T dt, T q_cmd[kMaxJoints], T qd[kMaxJoints], bool* gripper_closed) {
    t_ += dt;
    switch (phase_) {
      case GraspPhase::kToPregrasp:
      case GraspPhase::kToPlace: {
        T a[kMaxJoints];
        move_.sample(t_, q_, qd_, a);
        if (!(t_ < move_.duration())) next();
        break;
      }
      case GraspPhase::kApproach:
      case GraspPhase::kRetreat: {
        CartesianLine<T>& line = phase_ == GraspPhase::kApproach ? approach_ : retreat_;
        if (!line.tick(dt, q_, qd_)) {
          if (line.status() != LineStatus::kOk) {
            fault_ = true;
            phase_ = GraspPhase::kNone;
          } else {
            next();
          }
        }
        break;
      }
      case GraspPhase::kGrip:
      case GraspPhase::kRelease:
        for (int i = 0; i < kMaxJoints; ++i) qd_[i] = 0;
        if (!(t_ < gripper_time_)) next();
        break;
      case GraspPhase::kNone:
      case GraspPhase::kDone:
        for (int i = 0; i < kMaxJoints; ++i) qd_[i] = 0;
        break;
    }
    for (int i = 0; i < kMaxJoints; ++i) {
      q_cmd[i] = q_[i];
      qd[i] = qd_[i];
    }
    if (gripper_closed) *gripper_closed = gripper_closed_;
    return phase_;
  }

  GraspPhase phase() const { return phase_; }
  bool fault() const { return fault_; }
  bool active() const { return phase_ != GraspPhase::kNone && phase_ != GraspPhase::kDone; }

  // The target shifted by d along its own -z (T * Tz(-d)).
  static Pose<T> offset(const Pose<T>& target, T d) {
    Pose<T> p = target;
    p.p = target.p + (-d) * Vec3<T>{target.R.m[0][2], target.R.m[1][2], target.R.m[2][2]};
    return p;
  }

 private:
  static GraspRefusal from_ik(IkStatus s) {
    switch (s) {
      case IkStatus::kOk:
        return GraspRefusal::kNone;
      case IkStatus::kOutOfReach:
        return GraspRefusal::kUnreachable;
      case IkStatus::kOrientationUnreachable:
        return GraspRefusal::kOrientation;
      case IkStatus::kAllBranchesLimited:
        return GraspRefusal::kAllBranchesLimited;
      case IkStatus::kBadInput:
        return GraspRefusal::kMalformed;
    }
    return GraspRefusal::kMalformed;
  }
  static GraspRefusal from_line(LineStatus s) {
    switch (s) {
      case LineStatus::kOk:
        return GraspRefusal::kNone;
      case LineStatus::kUnreachable:
        return GraspRefusal::kUnreachable;
      case LineStatus::kOutOfLimits:
        return GraspRefusal::kOutOfLimits;
      case LineStatus::kSingular:
      case LineStatus::kIkLost:
        return GraspRefusal::kSingularPath;
      case LineStatus::kBadInput:
        return GraspRefusal::kMalformed;
    }
    return GraspRefusal::kMalformed;
  }

  GraspRefusal refuse(GraspRefusal r) {
    stage_ = Stage::kIdle;
    phase_ = GraspPhase::kNone;
    return r;
  }

  void next() {
    t_ = 0;
    for (int i = 0; i < kMaxJoints; ++i) qd_[i] = 0;
    switch (phase_) {
      case GraspPhase::kToPregrasp:
        phase_ = GraspPhase::kApproach;
        break;
      case GraspPhase::kApproach:
        phase_ = GraspPhase::kGrip;
        gripper_closed_ = true;
        break;
      case GraspPhase::kGrip:
        phase_ = GraspPhase::kRetreat;
        break;
      case GraspPhase::kRetreat:
        if (has_place_ && move_.plan(kMaxJoints, q_, nullptr, nullptr, q_place_, lim_, speed_)) {
          phase_ = GraspPhase::kToPlace;
        } else {
          phase_ = GraspPhase::kDone;
        }
        break;
      case GraspPhase::kToPlace:
        phase_ = GraspPhase::kRelease;
        gripper_closed_ = false;
        break;
      case GraspPhase::kRelease:
        phase_ = GraspPhase::kDone;
        break;
      default:
        break;
    }
  }

  enum class Stage : uint8_t {
    kIdle,         // nothing begun, or refused
    kApproach,     // walking the approach line
    kApproachEnd,  // approach limits; the retreat line's ends
    kRetreat,      // walking the retreat line
    kRetreatEnd,   // retreat limits
    kPlace,        // the place pose's IK
    kReady,        // every check passed
  };

  const ArmModel<T>* model_ = nullptr;
  Stage stage_ = Stage::kIdle;
  LineLimits<T> line_;
  Pose<T> retreat_goal_, place_;
  GraspPhase phase_ = GraspPhase::kNone;
  bool fault_ = false, has_place_ = false, gripper_closed_ = false;
  T t_ = 0, gripper_time_ = 0, speed_ = 1;
  T q_[kMaxJoints] = {}, qd_[kMaxJoints] = {}, q_place_[kMaxJoints] = {};
  JointLimits<T> lim_[kMaxJoints];
  JointTrajectory<T> move_;
  CartesianLine<T> approach_, retreat_;
};

}  // namespace armfw
