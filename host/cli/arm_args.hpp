// Shared parsing for the arm kinematics subcommands (fk, ik, plan): the arm file and
// six-joint vectors, with one-line errors naming what and where.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "arm/arm_yaml.hpp"
#include "command.hpp"
#include "core/kinematics/arm_model.hpp"

namespace sg::cli {

struct LoadedArm {
  armfw::ArmConfig config;
  armfw::ArmModel<double> model;
};

inline LoadedArm load_arm(const std::string& path) {
  LoadedArm a;
  try {
    a.config = sg::arm::load_arm_yaml(path);
  } catch (const std::runtime_error& e) {
    throw Failure(e.what(), 2);
  }
  if (!a.model.load(a.config)) throw Failure(path + ": D-H table not usable", 2);
  return a;
}

inline void joints_from(const std::vector<double>& v, const char* option,
                        double q[armfw::kMaxJoints]) {
  if (v.size() != armfw::kMaxJoints)
    throw Failure(
        std::string(option) + ": need 6 joint values (rad), got " + std::to_string(v.size()), 2);
  for (int i = 0; i < armfw::kMaxJoints; ++i) {
    if (!std::isfinite(v[i]))
      throw Failure(std::string(option) + ": value " + std::to_string(i + 1) + " is not finite", 2);
    q[i] = v[i];
  }
}

}  // namespace sg::cli
