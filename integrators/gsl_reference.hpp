#pragma once
/// Tight-tolerance reference solutions of small problems with GSL's odeiv2 (explicit embedded
/// Runge–Kutta, rk8pd by default) on the first-order form of docs/formulation.md §8:
///   u̇ = v,   v̇ = a(t, u, v) with M a = −r(t, u, v, 0)
/// (r is linear in a with the constant M, factored once by KLU). Meant for studies and tests of
/// small, non-stiff models: it is explicit, so stiff cables make it slow, never wrong.
/// Ref: Prince & Dormand (1981), J. Comp. Appl. Math. 7(1) 67–75; GSL manual §"ODE initial value problems".
#include <memory>

#include "para/integrator.hpp"
#include "para/solve/linear_solver.hpp"

namespace para {

class GslReference final : public Integrator {
 public:
  struct Params {
    double rtol = 1e-10;
    double atol = 1e-12;  ///< on u (m) and v (m/s) alike
    double init_step = 1e-6;
    enum class Method { Rk8pd, Rkf45, Rkck } method = Method::Rk8pd;
  };
  /// Throws InputError on an out-of-range parameter.
  explicit GslReference(Params p);
  ~GslReference() override;
  GslReference(const GslReference&) = delete;
  GslReference& operator=(const GslReference&) = delete;

  std::string_view name() const override { return "gsl"; }
  Status init(const Model& model, State& s) override;
  std::string init_note() const override { return init_note_; }
  /// Advances to s.t + dt with GSL's adaptive driver; a failed right-hand side or driver error is
  /// Fatal with the reason.
  StepResult step(State& s, double dt) override;
  ParamSet describe() const override;

  /// ẏ = f(t, y), the GSL callback (public for the C trampoline).
  int rhs(double t, const double* y, double* dydt);

 private:
  std::string init_note_;  ///< why the last init() failed
  Params p_;
  const Model* model_ = nullptr;
  int n_ = 0;
  struct Driver;
  std::unique_ptr<Driver> driver_;
  std::unique_ptr<LinearSolver> mass_solver_;
  Vec u_, v_, zero_, r_, a_, rhs_, ydot_;
  long rhs_evals_ = 0;
  Status rhs_status_ = Status::Ok;
};

}  // namespace para
