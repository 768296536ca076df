#pragma once
#include <memory>

#include "newmark_system.hpp"
#include "para/integrator.hpp"

namespace para {

/// Generalized-α (Chung & Hulbert 1993) in the CH convention of docs/formulation.md §8, with
/// x_{n+1−α} = (1 − α) x_{n+1} + α x_n and the Newmark updates for u, v:
///   M a_{n+1−α_m} + (rest of r)(t_{n+1−α_f}, u_{n+1−α_f}, v_{n+1−α_f}) = 0,
///   α_m = (2ρ∞ − 1)/(ρ∞ + 1),  α_f = ρ∞/(ρ∞ + 1),  γ = ½ − α_m + α_f,  β = ¼(1 − α_m + α_f)²,
///   J = (1 − α_f) K + (1 − α_f) γ/(βΔt) C + (1 − α_m)/(βΔt²) M,
/// second order, unconditionally stable (linear), spectral radius ρ∞ ∈ [0, 1] at Ω → ∞.
/// The residual is evaluated at the α-averaged configuration (not as an average of forces);
/// on linear problems the two are the same.
/// HHT-α (Hilber, Hughes & Taylor 1977) is the preset α_m = 0, parameterised here by its own
/// spectral radius ρ∞ ∈ [½, 1]: α_f = (1 − ρ∞)/(1 + ρ∞) ∈ [0, ⅓] (= −α_HHT),
/// γ = ½ + α_f, β = ¼(1 + α_f)².
/// The acceleration a_n approximates ü at a shifted time (Arnold & Brüls 2007); the start is
/// consistent, a₀ from r(t0, u0, v0, a₀) = 0.
/// Ref: J. Chung & G. M. Hulbert (1993), J. Appl. Mech. 60, 371–375;
///      H. M. Hilber, T. J. R. Hughes & R. L. Taylor (1977), Earthq. Eng. Struct. Dyn. 5, 283–292.
class GeneralizedAlpha final : public Integrator {
 public:
  enum class Variant { ChungHulbert, Hht };
  struct Params {
    double rho_inf = 0.8;
    Variant variant = Variant::ChungHulbert;
    bool load_stiffness = true;  ///< false: follower-pressure load stiffness left out of J
    double length_floor = 1e-3;  ///< NewmarkSystem::Options::length_floor (m)
    NewmarkSystem::Predictor predictor = NewmarkSystem::Predictor::Acceleration;  ///< Newton's initial guess
  };
  /// The coefficients of a variant and ρ∞. Throws InputError if ρ∞ is outside [0, 1]
  /// (Chung–Hulbert) or [½, 1] (HHT).
  static NewmarkSystem::Coefficients coefficients(Variant v, double rho_inf);

  /// `settings` are echoed by describe() (linear solver, Newton options).
  GeneralizedAlpha(Params p, std::unique_ptr<NonlinearSolver> solver, ParamSet settings = {});
  std::string_view name() const override { return p_.variant == Variant::Hht ? "hht" : "generalized_alpha"; }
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
  const NewmarkSystem::Coefficients& coefficients() const { return c_; }
  NewmarkStepper& stepper() { return stepper_; }

 private:
  Params p_;
  NewmarkSystem::Coefficients c_;
  NewmarkStepper stepper_;
  ParamSet settings_;
};

}  // namespace para
