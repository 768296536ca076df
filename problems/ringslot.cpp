#include "ringslot.hpp"

namespace para {

void register_ringslot_problem(Registry<Problem>&) {}

}  // namespace para
