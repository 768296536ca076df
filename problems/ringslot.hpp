#pragma once
/// Problem 'ringslot' (docs/problems.md C. ring-slot round canopy: inflation from a folded bundle).
#include "para/params.hpp"
#include "para/problem.hpp"

namespace para {

/// Adds problem 'ringslot' to `r`.
void register_ringslot_problem(Registry<Problem>& r);

}  // namespace para
