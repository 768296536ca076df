#pragma once
/// Run-time choice of the sparse linear solver by name (the implicit integrators' linear_solver
/// parameter):
///   "auto"      AutoLinearSolver: KLU or MUMPS by the pattern's factorization size;
///   "klu"       KluSolver: sparse LU, analyze once, refactor with pivot checks (nonsymmetric J);
///   "umfpack"   UmfpackSolver: multifrontal sparse LU (BLAS-3), analyze once, pivots anew per factor;
///   "mumps"     MumpsSolver: multifrontal sparse LU on the tree of A + Aᵀ (BLAS-3), analyze once;
///   "symmetric" SymmetricSolver: CHOLMOD LDLᵀ on the lower triangle (the paper's first solver);
///   "iterative" IterativeSolver: BiCGSTAB + ILUT (the paper's second solver).
/// Each is built with its default options, but for KLU's (klu, and auto's KLU); construct the
/// classes directly for others.
#include <array>
#include <memory>
#include <string_view>

#include "para/solve/klu_solver.hpp"
#include "para/solve/linear_solver.hpp"

namespace para {

/// The names make_linear_solver() accepts.
inline constexpr std::array<std::string_view, 6> linear_solver_names = {"auto",  "klu",       "umfpack",
                                                                        "mumps", "symmetric", "iterative"};

/// A new solver of that name with default options, KLU (klu, auto) with `klu`. Throws InputError
/// naming the bad value and the valid choices.
std::unique_ptr<LinearSolver> make_linear_solver(std::string_view name, const KluSolver::Options& klu = {});

}  // namespace para
