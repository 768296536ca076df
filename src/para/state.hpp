#pragma once
/// Time-stepping state on the free DOFs (the DofMap removes constrained components).
#include "para/types.hpp"

namespace para {

struct State {
  double t = 0.0;
  Vec u;  ///< displacements D of the free DOFs (m)
  Vec v;  ///< velocities (m/s)
  Vec a;  ///< accelerations (m/s^2)
};

}  // namespace para
