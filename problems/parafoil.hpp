#pragma once
/// Problem 'parafoil' (docs/problems.md B. ram-air parafoil: inflation from the cut pattern, glide, flare).
#include "para/params.hpp"
#include "para/problem.hpp"

namespace para {

/// Adds problem 'parafoil' to `r`.
void register_parafoil_problem(Registry<Problem>& r);

}  // namespace para
