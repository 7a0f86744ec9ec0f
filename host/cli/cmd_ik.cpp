// stereograsp ik --arm FILE --pose X Y Z QW QX QY QZ [--seed Q1..Q6] [--json]: every
// closed-form IK solution of a TCP pose, flagged in/out of limits, and the best one.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "arm_args.hpp"
#include "core/kinematics/classify.hpp"
#include "core/kinematics/inverse.hpp"

namespace {

struct IkOptions {
  std::string arm;
  std::vector<double> pose, seed;
  bool json = false;
};

const char* reason_of(armfw::IkStatus s) {
  switch (s) {
    case armfw::IkStatus::kOk:
      return "ok";
    case armfw::IkStatus::kOutOfReach:
      return "pose out of reach";
    case armfw::IkStatus::kOrientationUnreachable:
      return "position reachable, orientation not within the wrist limits";
    case armfw::IkStatus::kAllBranchesLimited:
      return "every solution violates a joint limit";
    case armfw::IkStatus::kBadInput:
      return "pose or seed not finite";
  }
  return "unknown";
}

void run_ik(const IkOptions& o) {
  const sg::cli::LoadedArm a = sg::cli::load_arm(o.arm);
  char why[96];
  if (armfw::classify(a.config, why, sizeof why) == armfw::KinematicClass::kUnsupported)
    throw sg::cli::Failure(o.arm + ": no closed-form IK for this arm: " + why, 2);
  if (o.pose.size() != 7) throw sg::cli::Failure("--pose: need X Y Z QW QX QY QZ", 2);
  for (double v : o.pose)
    if (!std::isfinite(v)) throw sg::cli::Failure("--pose: values must be finite", 2);
  const double qn = std::sqrt(o.pose[3] * o.pose[3] + o.pose[4] * o.pose[4] +
                              o.pose[5] * o.pose[5] + o.pose[6] * o.pose[6]);
  if (std::fabs(qn - 1) > 1e-3)
    throw sg::cli::Failure("--pose: quaternion not unit length (|q| = " + std::to_string(qn) + ")",
                           2);
  armfw::Pose<double> target;
  target.p = {o.pose[0], o.pose[1], o.pose[2]};
  target.R = armfw::to_matrix(armfw::Quat<double>{o.pose[3], o.pose[4], o.pose[5], o.pose[6]});
  double seed[armfw::kMaxJoints];
  if (o.seed.empty()) {
    for (int i = 0; i < armfw::kMaxJoints; ++i) seed[i] = a.config.joints[i].home;
  } else {
    sg::cli::joints_from(o.seed, "--seed", seed);
  }
  armfw::IkSolution<double> sol[armfw::kMaxIkSolutions];
  armfw::IkStatus st;
  const int n = armfw::solve_ik(a.model, target, seed, sol, &st);
  const int best = armfw::best_solution(a.model, sol, n, seed);
  if (o.json) {
    nlohmann::json j;
    j["solutions"] = nlohmann::json::array();
    for (int k = 0; k < n; ++k)
      j["solutions"].push_back({{"q", std::vector<double>(sol[k].q, sol[k].q + armfw::kMaxJoints)},
                                {"in_limits", sol[k].in_limits},
                                {"branch", sol[k].branch}});
    if (best >= 0)
      j["best"] = best;
    else
      j["best"] = nullptr;
    if (st != armfw::IkStatus::kOk) j["error"] = reason_of(st);
    std::cout << j.dump() << "\n";
  } else {
    for (int k = 0; k < n; ++k) {
      std::printf("%c%d branch %d:", k == best ? '*' : ' ', k, sol[k].branch);
      for (double v : sol[k].q) std::printf(" %10.6f", v);
      std::printf("%s\n", sol[k].in_limits ? "" : "   (out of limits)");
    }
  }
  if (st != armfw::IkStatus::kOk) throw sg::cli::Failure(reason_of(st), 3);
}

void add_ik(CLI::App& app) {
  auto o = std::make_shared<IkOptions>();
  CLI::App* c =
      app.add_subcommand("ik", "Closed-form inverse kinematics: every branch of a TCP pose");
  c->group("Arm");
  c->add_option("--arm", o->arm, "arm file (firmware/arms/*.yaml)")->required();
  c->add_option("--pose", o->pose, "TCP pose in the base frame: X Y Z (m) QW QX QY QZ")
      ->required()
      ->expected(7);
  c->add_option("--seed", o->seed, "current joints (rad) for the nearest branch; default home")
      ->expected(6);
  c->add_flag("--json", o->json, "print JSON");
  c->callback([o] { run_ik(*o); });
}

}  // namespace

SG_CLI_COMMAND(ik, add_ik);
