#include "para/qoi.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace para {

double first_reach_time(const SampledSignal& s, double fraction) {
  if (s.y.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double level = fraction * *std::max_element(s.y.begin(), s.y.end());
  if (!(level > 0)) return std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < s.y.size(); ++k) {
    if (s.y[k] < level) continue;
    if (k == 0) return s.t[0];
    const double w = (level - s.y[k - 1]) / (s.y[k] - s.y[k - 1]);
    return s.t[k - 1] + w * (s.t[k] - s.t[k - 1]);
  }
  return std::numeric_limits<double>::quiet_NaN();  // unreachable: the maximum reaches the level
}

std::vector<double> zero_crossings(const std::vector<double>& t, const std::vector<double>& y,
                                   const std::vector<double>& dy, bool upward) {
  std::vector<double> roots;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double y0 = y[k - 1], y1 = y[k];
    if (upward ? !(y0 < 0 && y1 >= 0) : !(y0 > 0 && y1 <= 0)) continue;
    const double h = t[k] - t[k - 1], m0 = dy[k - 1] * h, m1 = dy[k] * h;
    // p(σ) = (2σ³ − 3σ² + 1) y0 + (σ³ − 2σ² + σ) m0 + (−2σ³ + 3σ²) y1 + (σ³ − σ²) m1, σ ∈ [0, 1]:
    // p(0) and p(1) differ in sign, so bisection brackets a root.
    auto p = [&](double s) {
      const double s2 = s * s, s3 = s2 * s;
      return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * m1;
    };
    double a = 0, b = 1;
    for (int it = 0; it < 60; ++it) {
      const double c = 0.5 * (a + b);
      ((p(c) < 0) == (y0 < 0) ? a : b) = c;
    }
    roots.push_back(t[k - 1] + 0.5 * (a + b) * h);
  }
  return roots;
}

double mean_period(const std::vector<double>& crossings) {
  if (crossings.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  return (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
}

double width_across_axis(const Eigen::Matrix3Xd& x, const std::vector<int>& nodes, int apex, int base) {
  const Vec3 axis = (x.col(apex) - x.col(base)).normalized();
  double r2 = 0;
  for (int n : nodes) {
    const Vec3 rel = x.col(n) - x.col(apex);
    r2 = std::max(r2, (rel - rel.dot(axis) * axis).squaredNorm());
  }
  return 2 * std::sqrt(r2);
}

double max_over(const Vec& force, const std::vector<int>& elements) {
  double peak = 0;
  for (int e : elements) peak = std::max(peak, force[e]);
  return peak;
}

}  // namespace para
