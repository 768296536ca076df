#pragma once
/// Problem 'cross' (problems.md A. cross canopy: opening, descent, box-pattern control).
#include "para/cli/params.hpp"
#include "para/problem.hpp"

namespace para {

/// Adds problem 'cross' to `r`.
void register_cross_problem(Registry<Problem>& r);

}  // namespace para
