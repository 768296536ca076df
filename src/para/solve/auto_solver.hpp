#pragma once
/// linear_solver = auto: KLU or MUMPS, chosen once per pattern from its factorization's size.
/// analyze() runs klu_analyze (AMD ordering) and reads AMD's estimates of the flop count F and of
/// the entries of L + U, N_LU. MUMPS (multifrontal, BLAS-3) is chosen when
///   F ≥ mumps_flops (10⁷)  and  F / N_LU ≥ mumps_density (50),
/// i.e. when there is enough work and it comes in large fronts (F / N_LU grows with the average
/// front's size); otherwise KLU keeps the pattern (left-looking sparse kernels, refactor with the
/// pivot order kept). The choice depends on the pattern only, so a run is reproducible whatever
/// the machine's load. Measured on the problems' own Jacobians (bench/bm_problem_solvers.cpp,
/// docs/performance.md §2): on every matrix past both thresholds (the default cross, the 0.05 m
/// cross, the 0.2, 0.1 and 0.07 m parafoils) MUMPS factors fastest, 1.3–1.9× faster than UMFPACK
/// (which this branch chose before) and 1.7–3.9× faster than KLU refactors (the default cross's
/// full run −11 %, the same iterates to 10 digits); KLU wins on the ring-slot (F / N_LU = 45–49:
/// many small fronts) and below 10⁷ flops. MUMPS would also factor the default parafoil's
/// Jacobian (3·10⁶ flops) faster, but its runs lean on solves with kept factors, where KLU's are
/// 3× cheaper (docs/performance.md §2).
#include <memory>

#include "para/solve/klu_solver.hpp"
#include "para/solve/mumps_solver.hpp"

namespace para {

class AutoLinearSolver final : public LinearSolver {
 public:
  /// The thresholds of the class comment (docs/performance.md, "The linear solvers").
  struct Options {
    double mumps_flops = 1e7;
    double mumps_density = 50;
    KluSolver::Options klu{};  ///< the options of the KLU it analyzes with (and factors with, if chosen)
  };

  AutoLinearSolver();
  explicit AutoLinearSolver(Options o);

  /// "klu" or "mumps" once a pattern is analyzed, "auto" before.
  std::string_view name() const override { return active_ ? active_->name() : "auto"; }
  const Options& options() const { return opt_; }
  /// klu_analyze, then the choice (MUMPS' analysis too if it is chosen).
  Status analyze(const SparsityPattern& p) override;
  Status factor(const PatternMatrix& A) override;
  Status solve(const Vec& b, Vec& x) override;
  /// The chosen solver's counts (zeros before a successful analyze()).
  const LinearSolverStats& stats() const override;
  std::string last_error() const override;

  /// AMD's flop estimate F of the analyzed pattern (NaN before analyze()).
  double estimated_flops() const { return est_flops_; }
  /// F / N_LU of the analyzed pattern (NaN before analyze()).
  double estimated_density() const { return est_density_; }

 private:
  Options opt_;
  std::unique_ptr<KluSolver> klu_;
  std::unique_ptr<MumpsSolver> mumps_;
  LinearSolver* active_ = nullptr;
  double est_flops_, est_density_;
  LinearSolverStats stats_;  ///< the zeros reported while no solver is chosen
  std::string error_;
};

}  // namespace para
