// The MCU's working scalar, instantiated once here so every core build (host and
// arm-none-eabi) compiles the kinematics in float.
#include "core/kinematics/arm_model.hpp"
#include "core/kinematics/inverse.hpp"

namespace armfw {

template struct ArmModel<float>;
template Transform<float> fk_tcp<float>(const ArmModel<float>&, const float*);
template int solve_ik<float>(const ArmModel<float>&, const Pose<float>&, const float*,
                             IkSolution<float>*, IkStatus*, uint8_t);
template int best_solution<float>(const ArmModel<float>&, const IkSolution<float>*, int,
                                  const float*, const float*);

}  // namespace armfw
