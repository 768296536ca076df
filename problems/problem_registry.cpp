#include "problem_registry.hpp"

#include "verification.hpp"

namespace para {

void register_problems(Registry<Problem>& r) { register_verification_problems(r); }

Registry<Problem>& problems() {
  static Registry<Problem> r = [] {
    Registry<Problem> reg("problem");
    register_problems(reg);
    return reg;
  }();
  return r;
}

}  // namespace para
