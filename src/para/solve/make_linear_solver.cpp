#include "para/solve/make_linear_solver.hpp"

#include <string>

#include "para/solve/auto_solver.hpp"
#include "para/solve/iterative_solver.hpp"
#include "para/solve/klu_solver.hpp"
#include "para/solve/mumps_solver.hpp"
#include "para/solve/symmetric_solver.hpp"
#include "para/solve/umfpack_solver.hpp"

namespace para {

std::unique_ptr<LinearSolver> make_linear_solver(std::string_view name, const KluSolver::Options& klu) {
  if (name == "auto") return std::make_unique<AutoLinearSolver>(AutoLinearSolver::Options{.klu = klu});
  if (name == "klu") return std::make_unique<KluSolver>(klu);
  if (name == "umfpack") return std::make_unique<UmfpackSolver>();
  if (name == "mumps") return std::make_unique<MumpsSolver>();
  if (name == "symmetric") return std::make_unique<SymmetricSolver>();
  if (name == "iterative") return std::make_unique<IterativeSolver>();
  std::string choices;
  for (const auto n : linear_solver_names) choices += (choices.empty() ? "" : ", ") + std::string(n);
  throw InputError("unknown linear solver '" + std::string(name) + "' (valid choices: " + choices + ")");
}

}  // namespace para
