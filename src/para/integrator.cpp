#include "para/integrator.hpp"

namespace para {

StepStats& StepStats::operator+=(const StepStats& o) {
  newton_iters += o.newton_iters;
  residual_evals += o.residual_evals;
  jacobian_evals += o.jacobian_evals;
  factorizations += o.factorizations;
  linear_iters += o.linear_iters;
  solves += o.solves;
  rejected += o.rejected;
  internal_steps += o.internal_steps;
  error_test_fails += o.error_test_fails;
  nonlinear_fails += o.nonlinear_fails;
  if (o.order > 0) order = o.order;  // the latest order, not a sum
  t_assembly += o.t_assembly;
  t_factor += o.t_factor;
  t_solve += o.t_solve;
  return *this;
}

const std::vector<double>& saved_entry(const IntegratorState& saved, std::string_view integrator,
                                       std::string_view name, std::size_t size) {
  const auto it = saved.find(name);
  if (it == saved.end())
    throw InputError("checkpoint of integrator '" + std::string(integrator) + "': no entry '" +
                     std::string(name) + "'");
  if (it->second.size() != size)
    throw InputError("checkpoint of integrator '" + std::string(integrator) + "': entry '" +
                     std::string(name) + "' has " + std::to_string(it->second.size()) + " values, expected " +
                     std::to_string(size));
  return it->second;
}

void add_solve_report(StepStats& s, const SolveReport& r) {
  s.newton_iters += r.iterations;
  s.residual_evals += r.residual_evals;
  s.jacobian_evals += r.jacobian_evals;
  s.factorizations += r.factorizations;
  s.linear_iters += r.linear_iters;
  s.solves += r.iterations;
  s.t_assembly += r.t_assembly;
  s.t_factor += r.t_factor;
  s.t_solve += r.t_solve;
}

}  // namespace para
