#pragma once
/// The integrator registry: names, declared parameters and factories (docs/architecture.md §2.8).
///   newmark             gamma (alias alpha: the paper's α is Newmark's γ) ∈ [½, 1], default ½;
///                       beta ∈ (0, 1], default ¼(½ + γ)²
///   generalized_alpha   rho_inf ∈ [0, 1], default 0.8 (Chung–Hulbert)
///   hht                 rho_inf ∈ [½, 1], default 0.8 (α_f = (1 − ρ∞)/(1 + ρ∞))
///   central_difference  safety ∈ [0, 1] (0: requested Δt), power_iters, estimate_every
/// Every implicit integrator also takes linear_solver ∈ {klu, symmetric, iterative} and the
/// Newton options max_iters, residual_tol, increment_tol, line_search, max_backtracks and the
/// length_floor of the Newton length scale (NewmarkSystem). With the
/// symmetric solver the follower-pressure load stiffness is left out of J
/// (JacobianCoeffs::load_stiffness = false) and Newton iterates on that load.
#include "para/integrator.hpp"
#include "para/params.hpp"

namespace para {

/// Adds every in-house integrator to `r`.
void register_integrators(Registry<Integrator>& r);

/// The process-wide registry, filled by register_integrators() on first use.
Registry<Integrator>& integrators();

}  // namespace para
