#include "problem_registry.hpp"

#include "cross.hpp"
#include "parafoil.hpp"
#include "ringslot.hpp"
#include "verification.hpp"

namespace para {

void register_problems(Registry<Problem>& r) {
  register_verification_problems(r);
  register_cross_problem(r);
  register_parafoil_problem(r);
  register_ringslot_problem(r);
}

Registry<Problem>& problems() {
  static Registry<Problem> r = [] {
    Registry<Problem> reg("problem", ParamSyntax::Set);
    register_problems(reg);
    return reg;
  }();
  return r;
}

}  // namespace para
