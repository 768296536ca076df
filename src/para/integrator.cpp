#include "para/integrator.hpp"

namespace para {

const std::vector<CounterSpec>& step_counters() {
  using M = CounterSpec::Merge;
  using S = StepStats;
  static const std::vector<CounterSpec> table = {
      {"newton_iters", "1", "Newton (nonlinear) iterations", M::Sum, &S::newton_iters, nullptr, "counters",
       "newton_iters", "newton", ""},
      {"factorizations", "1", "sparse LU (or Cholesky) factorizations", M::Sum, &S::factorizations, nullptr,
       "counters", "factorizations", "factor", ""},
      {"residual_evals", "1", "residual evaluations", M::Sum, &S::residual_evals, nullptr, "counters",
       "residual_evals", "residuals", ""},
      {"internal_steps", "1", "internal steps of an integrator with its own step control (IDA)", M::Sum,
       &S::internal_steps, nullptr, "counters", "internal_steps", "", "internal steps"},
      {"error_test_fails", "1",
       "local error-test failures (IDA's, or the steps the adaptive control rejected)", M::Sum,
       &S::error_test_fails, nullptr, "counters", "error_test_fails", "", "error-test failures"},
      {"nonlinear_fails", "1", "its nonlinear convergence failures", M::Sum, &S::nonlinear_fails, nullptr,
       "counters", "nonlinear_fails", "", "nonlinear failures"},
      {"jacobian_evals", "1", "Jacobian evaluations", M::Sum, &S::jacobian_evals, nullptr, "counters",
       "jacobian_evals", "", "Jacobian evaluations"},
      {"order", "1", "its method order at the last internal step (0: a fixed-order scheme)", M::Latest,
       &S::order, nullptr, "counters", "order", "", "order"},
      {"last_internal_step", "s", "its last internal step size (0: none)", M::Latest, nullptr,
       &S::last_internal_step, "counters", "last_internal_step", "", "last step (s)"},
      {"linear_iters", "1",
       "Krylov iterations: of an iterative linear solver, and the GMRES vectors of `lag_gmres` (0 otherwise)",
       M::Sum, &S::linear_iters, nullptr, "counters", "linear_iters", "", ""},
      {"solves", "1", "linear solves", M::Sum, &S::solves, nullptr, "counters", "solves", "", ""},
      {"rejected", "1", "step attempts cut back inside the integrator's steps", M::Sum, &S::rejected, nullptr,
       "counters", "rejected_inside_steps", "", ""},
      {"t_assembly", "s", "wall time in residual and Jacobian assembly", M::Sum, nullptr, &S::t_assembly,
       "timing", "assembly", "t_asm [s]", ""},
      {"t_factor", "s", "wall time in factorizations", M::Sum, nullptr, &S::t_factor, "timing", "factor",
       "t_fac [s]", ""},
      {"t_solve", "s", "wall time in linear solves", M::Sum, nullptr, &S::t_solve, "timing", "solve",
       "t_sol [s]", ""},
  };
  return table;
}

std::string counters_markdown() {
  // Appended piece by piece (GCC 12 warns falsely, -Wrestrict, on "literal" + std::string&&).
  std::string md =
      "| counter | unit | over steps | JSON summary | summary row | meaning |\n"
      "| --- | --- | --- | --- | --- | --- |\n";
  auto code = [&md](std::string_view text) {
    md += '`';
    md += text;
    md += '`';
  };
  for (const CounterSpec& c : step_counters()) {
    md += "| ";
    code(c.name);
    md += " | ";
    md += c.unit;
    md += " | ";
    if (c.merge == CounterSpec::Merge::Sum) {
      md += "summed (";
      code(std::string("total.") + std::string(c.name));
      md += ")";
    } else {
      md += "latest non-zero";
    }
    md += " | ";
    code(std::string(c.summary_group) + "." + std::string(c.summary_key));
    md += " | ";
    if (!c.column.empty())
      code(c.column);
    else if (!c.own_step_phrase.empty())
      md += "own step control";
    md += " | ";
    md += c.meaning;
    md += " |\n";
  }
  return md;
}

double counter_value(const StepStats& s, const CounterSpec& c) {
  return c.count ? static_cast<double>(s.*c.count) : s.*c.value;
}

void set_counter(StepStats& s, const CounterSpec& c, double value) {
  if (c.count)
    s.*c.count = static_cast<int>(value);
  else
    s.*c.value = value;
}

StepStats& StepStats::operator+=(const StepStats& o) {
  for (const CounterSpec& c : step_counters()) {
    if (c.merge == CounterSpec::Merge::Sum) {
      if (c.count) this->*c.count += o.*c.count;
      if (c.value) this->*c.value += o.*c.value;
    } else if (const double x = counter_value(o, c); x != 0) {
      set_counter(*this, c, x);  // the latest value, not a sum
    }
  }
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
