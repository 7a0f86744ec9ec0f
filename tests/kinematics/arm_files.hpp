// The shipped arm files, loaded for the kinematics and motion tests.
#pragma once

#include <random>
#include <string>

#include "arm/arm_yaml.hpp"
#include "core/kinematics/arm_model.hpp"
#include "test_data.hpp"

namespace sg::test {

inline armfw::ArmConfig shipped_arm(const std::string& name) {
  return sg::arm::load_arm_yaml(source_path("firmware/arms/" + name + ".yaml").string());
}

// Uniform random joint vector within the limits.
template <class T>
void random_joints(const armfw::ArmConfig& c, std::mt19937_64& rng, T q[armfw::kMaxJoints]) {
  for (int i = 0; i < armfw::kMaxJoints; ++i) {
    std::uniform_real_distribution<double> u(c.joints[i].q_min, c.joints[i].q_max);
    q[i] = static_cast<T>(u(rng));
  }
}

inline double wrapped_diff(double a, double b) {
  const double d = std::remainder(a - b, 2 * 3.14159265358979323846);
  return std::fabs(d);
}

}  // namespace sg::test
