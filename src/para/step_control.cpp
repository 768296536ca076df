#include "para/step_control.hpp"

#include <algorithm>
#include <cmath>

#include "para/status.hpp"

namespace para {

std::string_view error_per_name(AdaptiveControl::Per p) {
  return p == AdaptiveControl::Per::Step ? "step" : "unit_step";
}

AdaptiveControl::Per error_per_from_name(std::string_view name) {
  if (name == "step") return AdaptiveControl::Per::Step;
  if (name == "unit_step") return AdaptiveControl::Per::UnitStep;
  throw InputError("error per '" + std::string(name) + "': expected 'step' or 'unit_step'");
}

void validate(const AdaptiveControl& c) {
  auto fail = [](const std::string& what, double x, const std::string& range) {
    throw InputError("adaptive steps: " + what + " = " + format_param(x) + " is out of range (expected " +
                     range + ")");
  };
  if (!(c.rtol > 0 && c.rtol < 1)) fail("rtol", c.rtol, "0 < rtol < 1");
  if (!(std::isfinite(c.atol) && c.atol > 0)) fail("atol", c.atol, "> 0");
  if (!(c.safety > 0 && c.safety <= 1)) fail("safety", c.safety, "0 < safety <= 1");
  if (!(c.min_factor > 0 && c.min_factor < 1)) fail("min_factor", c.min_factor, "0 < min_factor < 1");
  if (!(std::isfinite(c.max_factor) && c.max_factor > 1)) fail("max_factor", c.max_factor, "> 1");
}

ParamSet describe(const AdaptiveControl& c) {
  if (!c.enabled) return {{"adaptive", "false"}};
  return {{"adaptive", "true"},
          {"adaptive.rtol", format_param(c.rtol)},
          {"adaptive.atol", format_param(c.atol)},
          {"adaptive.error_per", std::string(error_per_name(c.per))},
          {"adaptive.safety", format_param(c.safety)},
          {"adaptive.min_factor", format_param(c.min_factor)},
          {"adaptive.max_factor", format_param(c.max_factor)},
          {"adaptive.controller", "PI (0.7/q, 0.4/q)"}};
}

double weighted_error_norm(const AdaptiveControl& c, const State& before, const State& after,
                           const LocalError& e) {
  const Eigen::Index n = e.u.size();
  if (n == 0) return 0;
  double sum = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double wu = c.rtol * std::max(std::abs(before.u[i]), std::abs(after.u[i])) + c.atol;
    const double wv = c.rtol * std::max(std::abs(before.v[i]), std::abs(after.v[i])) + c.atol;
    const double xu = e.u[i] / wu, xv = e.v[i] / wv;
    sum += xu * xu + xv * xv;
  }
  return std::sqrt(sum / static_cast<double>(2 * n));
}

double StepSizeController::scaled_error(double norm, double h) const {
  return c_.per == AdaptiveControl::Per::UnitStep ? norm / h : norm;  // per unit step: ‖e‖·(1 s)/h
}

double StepSizeController::factor(double E, int p) {
  const double q = std::max(1, exponent(p));
  const bool accepted = E <= 1;
  double f;
  if (!(E > 0)) {
    f = c_.max_factor;  // no measurable error
  } else if (accepted && e_prev_ > 0 && !rejected_) {
    f = c_.safety * std::pow(E, -0.7 / q) * std::pow(e_prev_, 0.4 / q);
  } else {
    f = c_.safety * std::pow(E, -1.0 / q);
  }
  f = std::clamp(f, c_.min_factor, c_.max_factor);
  if (accepted) {
    if (rejected_) f = std::min(f, 1.0);
    e_prev_ = std::max(E, 1e-4);  // a zero error would stall the P part
    rejected_ = false;
    rejections_in_row_ = 0;
  } else {
    f = std::min(f, c_.safety);
    // A second rejection in a row: E did not fall as h^q predicted (a kink or a snap inside the
    // step, where the local error is not yet asymptotic): cut by 4 at least.
    if (++rejections_in_row_ >= 2) f = std::min(f, 0.25);
    rejected_ = true;
  }
  return f;
}

}  // namespace para
