#include "parafoil.hpp"

namespace para {

void register_parafoil_problem(Registry<Problem>&) {}

}  // namespace para
