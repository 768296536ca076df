#pragma once
/// Scalar schedules ψ(t): pressure factors, damping η(t), cut-length factors L0(t)/L0.
/// Piecewise linear through (t_i, f_i), constant before the first and after the last point.
/// Its breakpoints are the schedule's corners (IDA stop times, output alignment).
#include <span>
#include <string>
#include <vector>

namespace para {

class TimeFunction {
 public:
  /// The constant function f(t) = value.
  explicit TimeFunction(double value = 1.0);
  /// Piecewise linear through the points; times must be strictly increasing and every value
  /// finite. `what` names the schedule in error messages.
  TimeFunction(std::vector<double> times, std::vector<double> values, const std::string& what = "schedule");
  /// A linear ramp from v0 at t0 to v1 at t1 (t1 > t0), constant outside.
  static TimeFunction ramp(double t0, double v0, double t1, double v1);

  double operator()(double t) const;
  /// df/dt (right derivative at a breakpoint).
  double derivative(double t) const;
  /// df/dt (left derivative at a breakpoint: the slope of the segment that ends at t).
  double derivative_before(double t) const;
  bool is_constant() const { return times_.size() <= 1; }
  std::span<const double> breakpoints() const { return times_; }
  std::span<const double> values() const { return values_; }
  double min_value() const;
  double max_value() const;

 private:
  std::vector<double> times_;
  std::vector<double> values_;
};

}  // namespace para
