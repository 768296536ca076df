#pragma once
/// A named, reproducible scenario (docs/problems.md): model, initial state, time span, probes and,
/// for verification problems, the known answers. Problems live in problems/ and never see an
/// integrator; the command line makes them by name from the same kind of Registry as the
/// integrators, so their parameters are declared, documented and range-checked.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "para/model.hpp"
#include "para/params.hpp"  // ParamSet
#include "para/qoi.hpp"
#include "para/state.hpp"

namespace para {

class StructuralModel;

/// When and how often a problem wants to be run.
struct TimeSpan {
  double t0 = 0;
  double t_end = 0;         ///< s
  double dt = 0;            ///< suggested step (s) for the default implicit integrator
  double output_every = 0;  ///< s
  std::vector<double> snapshot_times;
  int snapshot_every = 1;  ///< also a snapshot at every K-th output (0: only snapshot_times)
  /// Suggested RunControl::grow_max_iters (0: every accepted step counts towards growing back).
  int grow_max_iters = 0;
};

/// A node whose position and velocity are recorded at every output ("payload", "node_A").
struct Probe {
  std::string name;
  int node = 0;
};

/// A known answer: `value` of `quantity`, to be met within relative `tolerance` on the default
/// mesh. `source` names the closed form or reference.
struct Reference {
  std::string quantity;
  double value = 0;
  double tolerance = 0;
  std::string unit;
  std::string source;
};

/// An integrator and parameters a problem is meant to be run with when the user names none.
struct IntegratorChoice {
  std::string name;
  ParamSet params;  ///< key → value text, as on the command line
  std::string why;  ///< printed with the run
  /// RunControl::grow_hold_max measured for this choice (its Newton guess decides how long the
  /// cut steps are held); like `params`, it does not apply when the run names its integrator.
  int grow_hold_max = 0;
};

class Problem {
 public:
  virtual ~Problem() = default;
  virtual std::string_view name() const = 0;
  /// The model (a StructuralModel for scenes; a LinearModel for the SDOF).
  virtual std::unique_ptr<Model> make_model() const = 0;
  /// Initial state on the model's free DOFs (t, u, v; a is made consistent by the integrator).
  virtual State initial_state(const Model& model) const = 0;
  virtual TimeSpan time_span() const = 0;
  virtual std::vector<Probe> probes() const { return {}; }
  virtual std::vector<Reference> references() const { return {}; }
  /// The integrator used when --integrator is not given (empty name: the global default).
  virtual IntegratorChoice default_integrator() const { return {}; }
  /// The problem's quantities of interest (para/qoi.hpp), measured from the output states of a
  /// run of `model` (the one make_model() returned); null when it defines none.
  virtual std::unique_ptr<QoiTracker> make_qoi_tracker(const Model& model) const {
    (void)model;
    return nullptr;
  }
  /// Resolved parameters (for /run and the log).
  virtual ParamSet describe() const = 0;
};

}  // namespace para
