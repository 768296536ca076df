#include "para/fe/time_function.hpp"

#include <algorithm>
#include <cmath>

#include "para/status.hpp"

namespace para {

TimeFunction::TimeFunction(double value) : times_{0.0}, values_{value} {
  if (!std::isfinite(value)) throw InputError("time function: value is not finite");
}

TimeFunction::TimeFunction(std::vector<double> times, std::vector<double> values, const std::string& what)
    : times_(std::move(times)), values_(std::move(values)) {
  if (times_.empty() || times_.size() != values_.size())
    throw InputError(what + ": needs the same, non-zero number of times and values (got " +
                     std::to_string(times_.size()) + " and " + std::to_string(values_.size()) + ")");
  for (std::size_t i = 0; i < times_.size(); ++i) {
    if (!std::isfinite(times_[i]) || !std::isfinite(values_[i]))
      throw InputError(what + ": point " + std::to_string(i) + " is not finite");
    if (i > 0 && !(times_[i] > times_[i - 1]))
      throw InputError(what + ": times must increase strictly (point " + std::to_string(i) + ")");
  }
}

TimeFunction TimeFunction::ramp(double t0, double v0, double t1, double v1) {
  return TimeFunction({t0, t1}, {v0, v1}, "ramp");
}

double TimeFunction::operator()(double t) const {
  if (times_.size() == 1 || t <= times_.front()) return values_.front();
  if (t >= times_.back()) return values_.back();
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - times_.begin()) - 1;
  const double s = (t - times_[i]) / (times_[i + 1] - times_[i]);
  return values_[i] + s * (values_[i + 1] - values_[i]);
}

double TimeFunction::derivative(double t) const {
  if (times_.size() == 1 || t < times_.front() || t >= times_.back()) return 0.0;
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - times_.begin()) - 1;
  return (values_[i + 1] - values_[i]) / (times_[i + 1] - times_[i]);
}

double TimeFunction::derivative_before(double t) const {
  if (times_.size() == 1 || t <= times_.front() || t > times_.back()) return 0.0;
  const auto it = std::lower_bound(times_.begin(), times_.end(), t);  // first t_i >= t, i >= 1
  const std::size_t i = static_cast<std::size_t>(it - times_.begin()) - 1;
  return (values_[i + 1] - values_[i]) / (times_[i + 1] - times_[i]);
}

double TimeFunction::min_value() const {
  return *std::min_element(values_.begin(), values_.end());
}
double TimeFunction::max_value() const {
  return *std::max_element(values_.begin(), values_.end());
}

}  // namespace para
