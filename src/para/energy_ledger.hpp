#pragma once
/// Energy bookkeeping of docs/formulation.md §9, trapezoidal in time between accepted states:
///   KE = ½ vᵀ M v,   SE = Σ Π_membrane + Σ Π_cable,
///   W_ext  += ½ (F_ext,n + F_ext,n+1) · (u_{n+1} − u_n)        (pressure + gravity + nodal loads)
///   W_drag += ½ (F_drag,n + F_drag,n+1) · (u_{n+1} − u_n)      (≤ 0)
///   W_damp += ½ ((C v)_n + (C v)_{n+1}) · (u_{n+1} − u_n)      (≥ 0)
///   W_act  += Σ_cables ½ (∂Π/∂L0_n + ∂Π/∂L0_{n+1}) (L0_{n+1} − L0_n)
///           + Σ_supports ½ (∂Π/∂u_p,n + ∂Π/∂u_p,n+1) (u_p,n+1 − u_p,n)   (prescribed motions)
///   balance = KE + SE − (KE + SE)_0 − W_ext − W_drag + W_damp − W_act,
///   energy error = |balance| / E_scale,
///   E_scale = max over the accepted states so far of max(KE + SE, |W_ext|, |W_drag|, W_damp, |W_act|)
///   (0 while all are 0). The scale is the largest energy or work the run has seen, so it never
///   vanishes once the motion has started: divided by the instantaneous values instead, a correct
///   pendulum run reported 0.83 at its turning points, where KE and W_ext pass through zero.
/// A scheme with works of its own (Integrator::step_works: the energy–momentum scheme's forces at
/// the step's midpoint times Δu) has them summed instead, so that its exact balance shows.
/// The balance measures what an integrator adds (> 0) or removes (< 0) that the physics does
/// not: zero to round-off for the trapezoidal rule on a linear undamped model. The energy
/// parts come from Model::energy_parts at each accepted (t, u, v).
#include "para/model.hpp"
#include "para/state.hpp"

namespace para {

class EnergyLedger {
 public:
  /// Starts the ledger at the initial state (all works zero). Sizes the work vectors.
  void start(const Model& model, const State& s);
  /// Adds the works of the step from the previous accepted state to `s`: the trapezoidal rule
  /// above, or, if `exact` is given, the scheme's own works of the step (Integrator::step_works;
  /// a discrete-gradient scheme). `configuration`, if given, holds energy parts from the step's
  /// own force pass (Integrator::step_energy_parts): those that depend on the configuration alone
  /// at (s.t, s.u), to which the ledger adds the velocity parts (Model::velocity_energy_parts),
  /// or, if `whole`, all of them, evaluated at s.v too (Integrator::step_energy_parts_whole).
  /// The same result as without. No allocation.
  void update(const Model& model, const State& s, const StepWorks* exact = nullptr,
              const EnergyParts* configuration = nullptr, bool whole = false);

  double kinetic() const { return now_.kinetic; }  ///< KE (J)
  double strain() const { return now_.strain(); }  ///< SE (J)
  double initial_total() const { return e0_; }     ///< (KE + SE)_0 (J)
  double w_ext() const { return w_ext_; }          ///< work of external loads (J)
  double w_drag() const { return w_drag_; }        ///< work of drag (J, ≤ 0)
  double w_damp() const { return w_damp_; }        ///< energy dissipated by C v (J, ≥ 0)
  double w_act() const { return w_act_; }          ///< energy put in by cut lengths and moving supports (J)
  /// KE + SE − (KE + SE)_0 − W_ext − W_drag + W_damp − W_act (J).
  double balance() const;
  /// |balance| / energy_scale(); 0 when the scale is 0.
  double energy_error() const;
  /// The largest of KE + SE, |W_ext|, |W_drag|, W_damp, |W_act| over the accepted states so far (J).
  double energy_scale() const { return scale_; }
  /// Energy parts at the latest accepted state.
  const EnergyParts& parts() const { return now_; }
  bool started() const { return started_; }

  /// The running sums: with the state, everything the ledger carries from step to step.
  struct Sums {
    double e0 = 0, w_ext = 0, w_drag = 0, w_damp = 0, w_act = 0, scale = 0;
  };
  Sums sums() const { return {e0_, w_ext_, w_drag_, w_damp_, w_act_, scale_}; }
  /// Continues a ledger from a checkpoint: the energy parts at `s` (the state the sums were
  /// taken at) are recomputed, the sums restored; the next update() then adds the same works as
  /// the ledger that wrote the sums.
  void resume(const Model& model, const State& s, const Sums& sums);

 private:
  EnergyParts prev_, now_;
  Vec u_prev_;
  double e0_ = 0, w_ext_ = 0, w_drag_ = 0, w_damp_ = 0, w_act_ = 0, scale_ = 0;
  void update_scale();
  bool started_ = false;
};

}  // namespace para
