#pragma once
/// Error-controlled step sizes for the schemes that estimate their local error (the Newmark
/// family; docs/adaptive-steps.md). The run loop asks the integrator for the local error e of a
/// step it has just taken (Integrator::local_error), measures it in IDA's norm over y = (u, v),
///   ‖e‖ = √( (Σ_i (e_u,i w_u,i)² + Σ_i (e_v,i w_v,i)²) / 2n ),
///   w_u,i = 1/(rtol max(|u_n,i|, |u_n+1,i|) + atol),  w_v,i likewise with v,
/// and controls either the error per step, E = ‖e‖, or the error per unit step,
/// E = ‖e‖ · (1 s)/h (the default: the local errors summed over a run are then within the
/// tolerance per second of simulated time, and the global error is proportional to it).
/// A step with E ≤ 1 is accepted; the next step is h·f with the PI controller
///   f = safety · E_n^(−0.7/q) · E_(n−1)^(0.4/q)      (Gustafsson 1991; Hairer & Wanner IV.2)
/// and the elementary f = safety · E_n^(−1/q) at the first step and after a rejection, q the
/// exponent of h in E (p for the error per step, p − 1 per unit step, p that of the estimate),
/// f bounded to [min_factor, max_factor] and to ≤ 1 right after a rejection. A step with E > 1
/// is rejected and retried from the same state at h·f (f < 1; f ≤ ¼ from the second rejection
/// in a row, where E has not fallen as h^q: a snap or a kink inside the step).
/// Ref: K. Gustafsson (1991), ACM TOMS 17, 533–554; E. Hairer, S. P. Nørsett & G. Wanner,
///      Solving ODEs I, §II.4 and §IV.2; G. Söderlind (2002), Numer. Algorithms 31, 281–310.
#include <string>

#include "para/params.hpp"
#include "para/state.hpp"

namespace para {

/// The local error estimate of one step: displacement and velocity parts, and its order p
/// (‖e‖ = O(h^p) on smooth motion).
struct LocalError {
  Vec u, v;
  int order = 0;  ///< 0: no estimate
};

/// How the run loop controls the step (RunControl::adaptive).
struct AdaptiveControl {
  bool enabled = false;
  double rtol = 1e-3;  ///< relative tolerance, in (0, 1)
  double atol = 1e-6;  ///< absolute tolerance on u (m) and v (m/s), > 0
  enum class Per { Step, UnitStep };
  Per per = Per::UnitStep;  ///< the error per step or per unit step (see above)
  double safety = 0.9;      ///< in (0, 1]
  double min_factor = 0.2;  ///< smallest step ratio, in (0, 1)
  double max_factor = 5.0;  ///< largest step ratio, > 1
};

/// "step" / "unit_step", and back (throws InputError naming the valid values).
std::string_view error_per_name(AdaptiveControl::Per p);
AdaptiveControl::Per error_per_from_name(std::string_view name);

/// Throws InputError naming the field if a value is out of its range.
void validate(const AdaptiveControl& c);

/// The resolved control as parameters ("adaptive.rtol", …) for the run file and the summary.
ParamSet describe(const AdaptiveControl& c);

/// ‖e‖ as above, the state before and after the step giving the weights.
double weighted_error_norm(const AdaptiveControl& c, const State& before, const State& after,
                           const LocalError& e);

/// The step ratio from one step's error norm E (E ≤ 1: accepted), with the memory the PI
/// controller keeps (E_(n−1) and whether the last attempt was rejected).
class StepSizeController {
 public:
  explicit StepSizeController(const AdaptiveControl& c) : c_(c) {}
  /// E of a step of size h (s) from its ‖e‖ (see above).
  double scaled_error(double norm, double h) const;
  /// The ratio h_next / h after an attempt with scaled error E and order p; records the attempt.
  double factor(double E, int p);
  /// A step that failed otherwise (Newton): the next accepted step may not grow.
  void note_failure() { rejected_ = true; }
  /// The controller's memory, for a checkpoint: E_(n−1) (0: none) and the rejection flag.
  double previous_error() const { return e_prev_; }
  bool after_rejection() const { return rejected_; }
  void restore(double previous_error, bool after_rejection) {
    e_prev_ = previous_error;
    rejected_ = after_rejection;
    rejections_in_row_ = after_rejection ? 1 : 0;
  }

 private:
  int exponent(int p) const { return c_.per == AdaptiveControl::Per::UnitStep ? p - 1 : p; }
  AdaptiveControl c_;
  double e_prev_ = 0;
  bool rejected_ = false;
  int rejections_in_row_ = 0;
};

}  // namespace para
