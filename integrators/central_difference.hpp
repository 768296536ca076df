#pragma once
#include <limits>

#include "para/integrator.hpp"

namespace para {

/// Central difference (leapfrog, Störmer–Verlet) with the lumped mass M_L and the velocity
/// terms lagged half a step (docs/formulation.md §8):
///   v_{n+½} = v_n + ½Δt a_n,   u_{n+1} = u_n + Δt v_{n+½},
///   a_{n+1} = −M_L⁻¹ r(t_{n+1}, u_{n+1}, v_{n+½}, 0)
///           = M_L⁻¹ (F(t_{n+1}, u_{n+1}, v_{n+½}) − R(u_{n+1}) − C v_{n+½}),
///   v_{n+1} = v_{n+½} + ½Δt a_{n+1},
/// i.e. v_{n+½} = v_{n−½} + Δt a_n with v_½ = v_0 + ½Δt a_0. The state carries full-step
/// velocities, so a step needs nothing but (u, v, a) and the step size may change freely.
/// Explicit, second order, no Jacobian and no linear solver in a step.
/// Stable for Δt < Δt_crit = (2/ω_max)(√(1 + ξ²) − ξ), ξ the damping ratio of the highest mode
/// (the lagged damping lowers the undamped limit 2/ω_max).
/// Critical-step estimate: `power_iters` power iterations on S = M_L^{-½} K M_L^{-½} with
/// K = ∂r/∂u (Model::jacobian with {1, 0, 0}) at the initial state, ω_max² ≈ ‖S x‖ for the
/// final unit iterate x (a lower bound of λ_max for symmetric K ≥ 0), ξ = xᵀ M_L^{-½} C M_L^{-½} x / (2ω_max)
/// with C = ∂r/∂v ({0, 1, 0}); the Gershgorin bound ω_max² ≤ max_i Σ_j |S_ij| is reported too.
/// The estimate is repeated every `estimate_every` steps (0: at init() only) with a warm start.
/// The step against the limit, by `dt_policy` (safety ∈ (0, 1], default 0.9):
///   error: a step above safety·Δt_crit fails (Fatal, the limit in the note); stable_step()
///          is safety·Δt_crit, so the driver's default step is that and a larger --dt is refused;
///   cap:   equal sub-steps of at most safety·Δt_crit over each requested step (the studies' Δt levels);
///   free:  the requested Δt (stability experiments); a step above Δt_crit carries a warning in
///          StepResult::note (once per step size).
/// Ref: T. Belytschko, W. K. Liu & B. Moran (2000), Nonlinear Finite Elements, §6.2–6.3.
class CentralDifference final : public Integrator {
 public:
  enum class DtPolicy { error, cap, free };
  struct Params {
    double safety = 0.9;  ///< (0, 1]: the step limit is safety·Δt_crit
    DtPolicy dt_policy = DtPolicy::error;
    int power_iters = 50;    ///< power iterations per estimate (≥ 1)
    int estimate_every = 0;  ///< steps between estimates (0: only at init)
  };
  /// Throws InputError on safety outside (0, 1], power_iters < 1 or estimate_every < 0.
  explicit CentralDifference(Params p);
  std::string_view name() const override { return "central_difference"; }
  /// a₀ = −M_L⁻¹ r(t0, u0, v0, 0) and the first critical-step estimate. Throws InputError if a
  /// lumped mass is not > 0.
  Status init(const Model& model, State& s) override;
  std::string init_note() const override { return init_note_; }
  StepResult step(State& s, double dt) override;
  ParamSet describe() const override;
  /// safety·Δt_crit with dt_policy error; +∞ with cap (the step is capped here) and free.
  double stable_step() const override;
  /// The latest critical-step estimate (dt_crit, omega_max, omega_max_bound, xi_max), the
  /// power-iteration vector (the warm start of the next estimate), the step count (when the next
  /// estimate is due) and the step size last warned about: a continuation from a later state
  /// keeps the estimate made at t0 instead of making a new one there.
  IntegratorState save_state() const override;
  void load_state(const IntegratorState& saved) override;
  /// The step's residual at u_{n+1} is the ledger's configuration pass (one element pass a step).
  void want_energy_parts(bool on) override { want_parts_ = on; }
  const EnergyParts* step_energy_parts(double t) const override {
    return parts_valid_ && t == parts_t_ ? &parts_ : nullptr;
  }

  /// Δt_crit of the latest estimate (s); +∞ without stiffness.
  double dt_crit() const { return dt_crit_; }
  /// ω_max of the latest estimate (power iteration, rad/s).
  double omega_max() const { return omega_max_; }
  /// Gershgorin upper bound of ω_max (rad/s).
  double omega_max_bound() const { return omega_bound_; }
  /// Damping ratio of the highest mode estimated with ω_max.
  double xi_max() const { return xi_max_; }

 private:
  std::string init_note_;  ///< why the last init() failed
  Status estimate(const State& s, int iters);

  Params p_;
  const Model* model_ = nullptr;
  Vec inv_m_, sqrt_inv_m_;         ///< M_L⁻¹ and M_L^{-½}
  Vec v_half_, u_new_, r_, zero_;  ///< step work vectors
  Vec x_, y_;                      ///< power-iteration vectors
  PatternMatrix K_, C_;
  double dt_crit_ = std::numeric_limits<double>::infinity();
  double omega_max_ = 0, omega_bound_ = 0, xi_max_ = 0, warned_dt_ = 0;
  long steps_ = 0;
  bool bound_ = false;
  EnergyParts parts_;  ///< configuration energy parts at (parts_t_, u_{n+1}) of the last step
  double parts_t_ = 0;
  bool want_parts_ = false, parts_valid_ = false;
};

}  // namespace para
