// The MCU's working scalar, instantiated once here so every core build (host and
// arm-none-eabi) compiles the motion code in float.
#include "core/motion/cartesian_line.hpp"
#include "core/motion/grasp_sequence.hpp"
#include "core/motion/joint_trajectory.hpp"

namespace armfw {

template class JointTrajectory<float>;
template class CartesianLine<float>;
template class GraspSequence<float>;

}  // namespace armfw
