#pragma once
/// Quantities of interest (QoIs): the scalar answers the studies compare across integrators
/// (docs/studies.md). A problem makes a QoiTracker (Problem::make_qoi_tracker); the driver feeds
/// it the state at every output and records its values in the run summary and the run file.
/// The definitions live with each problem; the measuring helpers below are shared.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "para/state.hpp"
#include "para/types.hpp"

namespace para {

struct QoiValue {
  std::string name;                                         ///< identifier ("opening_time")
  double value = std::numeric_limits<double>::quiet_NaN();  ///< NaN: not reached in the run
  std::string unit;                                         ///< SI unit ("s", "N", "m/s", "deg")
  std::string definition;                                   ///< one line: how it is measured
  /// The known answer (verification problems), NaN if none: the error is then exact.
  double known = std::numeric_limits<double>::quiet_NaN();
};

class QoiTracker {
 public:
  virtual ~QoiTracker() = default;
  /// At every output state (t0 first, the final state last).
  virtual void sample(const State& s) = 0;
  /// The values from the samples so far (NaN where a QoI is not reached yet).
  virtual std::vector<QoiValue> values() const = 0;
};

/// A sampled scalar signal y(t).
struct SampledSignal {
  std::vector<double> t, y;
  void add(double time, double value) {
    t.push_back(time);
    y.push_back(value);
  }
};

/// First time at which y reaches `fraction` · max(y) (linear interpolation between samples);
/// NaN when max(y) ≤ 0 or there are no samples. Used for opening and inflation times.
double first_reach_time(const SampledSignal& s, double fraction);

/// Largest sample and its time: {value, t} (NaN, NaN if empty).
struct Peak {
  double value = std::numeric_limits<double>::quiet_NaN();
  double t = std::numeric_limits<double>::quiet_NaN();
  void add(double time, double v) {
    if (!(v <= value)) value = v, t = time;  // the first sample, or a larger one
  }
};

/// Times at which y(t) crosses zero, from samples of y and its rate dy: each root of the cubic
/// Hermite interpolant on an interval whose end values differ in sign (accurate to O(h⁴) for
/// smooth y). `upward` selects the crossings with y increasing, else decreasing.
std::vector<double> zero_crossings(const std::vector<double>& t, const std::vector<double>& y,
                                   const std::vector<double>& dy, bool upward);

/// Mean period from crossings in one direction: (last − first)/(count − 1); NaN for fewer than two.
double mean_period(const std::vector<double>& crossings);

/// Width of the point set `nodes` across the axis from x_base to x_apex: twice the largest
/// distance of a node from that axis (m).
double width_across_axis(const Eigen::Matrix3Xd& x, const std::vector<int>& nodes, int apex, int base);

/// max_e force[e] over `elements` (0 if empty).
double max_over(const Vec& force, const std::vector<int>& elements);

}  // namespace para
