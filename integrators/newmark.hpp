#pragma once
#include <memory>

#include "newmark_system.hpp"
#include "para/integrator.hpp"

namespace para {

/// Newmark family for r(t, u, v, a) = 0 (docs/formulation.md §7–8), Newton on u_{n+1}:
///   ũ = u + Δt v + Δt²(½ − β) a,   ṽ = v + Δt(1 − γ) a,
///   a₊ = (u₊ − ũ)/(βΔt²),          v₊ = ṽ + γΔt a₊,     J = K + γ/(βΔt) C + 1/(βΔt²) M.
/// Second order iff γ = ½; unconditionally stable (linear) iff 2β ≥ γ ≥ ½, otherwise stable for
/// Ω = ωΔt < 1/√(γ/2 − β). β = ¼(½ + γ)² (the default for a given γ) gives the largest
/// high-frequency damping, ρ∞ = (3 − 2γ)/(1 + 2γ). The paper's α is Newmark's γ.
/// Ref: N. M. Newmark (1959), J. Eng. Mech. Div. ASCE 85(EM3) 67–94.
class Newmark final : public Integrator {
 public:
  struct Params {
    double gamma = 0.5;
    double beta = 0.25;
    bool load_stiffness = true;  ///< false: follower-pressure load stiffness left out of J
    double length_floor = 1e-3;  ///< NewmarkSystem::Options::length_floor (m)
    NewmarkSystem::Predictor predictor = NewmarkSystem::Predictor::Acceleration;  ///< Newton's initial guess
  };
  /// `settings` are echoed by describe() (linear solver, Newton options, where β came from).
  /// Throws InputError if γ < ½ or β ≤ 0.
  Newmark(Params p, std::unique_ptr<NonlinearSolver> solver, ParamSet settings = {});
  std::string_view name() const override { return "newmark"; }
  Status init(const Model& model, State& s) override;
  std::string init_note() const override { return stepper_.init_note(); }
  void set_cancel(CancelCheck check) override { stepper_.solver().set_cancel(std::move(check)); }
  StepResult step(State& s, double dt) override;
  ParamSet describe() const override;
  IntegratorState save_state() const override { return stepper_.save_state(); }
  void load_state(const IntegratorState& saved) override { stepper_.load_state(saved, name()); }
  bool has_local_error() const override { return true; }
  bool step_is_one_solve() const override { return true; }
  void want_energy_parts(bool on) override { stepper_.system().want_energy_parts(on); }
  const EnergyParts* step_energy_parts(double t) const override {
    return stepper_.system().step_energy_parts(t);
  }
  bool step_energy_parts_whole() const override { return stepper_.system().step_energy_parts_whole(); }
  void local_error(const State& before, const State& after, LocalError& e) const override {
    stepper_.local_error(before, after, e);
  }
  const Params& params() const { return p_; }
  /// The shared implicit step (its NewmarkSystem and solver), for tests and benchmarks.
  NewmarkStepper& stepper() { return stepper_; }

 private:
  Params p_;
  NewmarkStepper stepper_;
  ParamSet settings_;
};

/// Spectral radius at Ω → ∞ of the Newmark family: the larger root modulus of
/// βλ² + (γ + ½ − 2β)λ + (½ − γ + β) = 0 (the limit of the undamped amplification matrix).
double newmark_rho_infinity(double gamma, double beta);

}  // namespace para
