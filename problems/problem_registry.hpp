#pragma once
/// The problem registry: every registered problem by name, with declared parameters.
#include "para/params.hpp"
#include "para/problem.hpp"

namespace para {

/// Adds every problem of para::problems to `r`.
void register_problems(Registry<Problem>& r);

/// The process-wide registry, filled by register_problems() on first use.
Registry<Problem>& problems();

}  // namespace para
