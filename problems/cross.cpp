#include "cross.hpp"

namespace para {

void register_cross_problem(Registry<Problem>&) {}

}  // namespace para
