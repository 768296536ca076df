#pragma once
/// Problem 'cross' (docs/problems.md A; paper Sec. V.A): a cross canopy of five 1.2 m squares with
/// edge tapes, 8 suspension lines to 4 confluences and 4 control lines to a 10 kg payload, opened
/// from a strain-free folded state by a constant pressure, descending, then flown in a box
/// pattern by lengthening one control line after the other (cut-length schedules L0(t)).
/// Probes: "payload" and "node_A" (the apex). The values the paper does not give, and why, are in
/// cross.cpp.
#include "para/params.hpp"
#include "para/problem.hpp"

namespace para {

/// Adds problem 'cross' to `r`.
void register_cross_problem(Registry<Problem>& r);

}  // namespace para
