#pragma once
/// SUNDIALS IDA (variable-order, variable-step BDF) on the first-order form of docs/formulation.md §8,
/// y = (u, v):
///   F(t, y, ẏ) = ( u̇ − v ,  r(t, u, v, v̇) ) = 0,
///   ∂F/∂y + c_j ∂F/∂ẏ = [ c_j I , −I ;  ∂r/∂u , ∂r/∂v + c_j M ],
/// a 2n × 2n CSC SUNSparseMatrix whose pattern is built once from Model::pattern(), solved by
/// SUNLinSol_KLU. Consistent start a₀ = −M⁻¹ r(t₀, u₀, v₀, 0). IDA runs modified Newton: its
/// factorizations (linear-solver set-ups) are counted separately from its Newton iterations.
/// Output times are reached by IDA's interpolation (IDA_NORMAL), which leaves its own step control
/// alone; schedule corners of the model (Model::schedule_breakpoints) are stop times.
/// Ref: Hindmarsh et al. (2005), ACM TOMS 31(3) 363–396; SUNDIALS 6.4 IDA guide.
#include <exception>
#include <memory>
#include <vector>

#include "para/integrator.hpp"
#include "para/solve/linear_solver.hpp"
#include "sundials/sundials_util.hpp"

namespace para {

class IdaIntegrator final : public Integrator {
 public:
  struct Params {
    double rtol = 1e-6;
    double atol_u = 1e-8;      ///< m
    double atol_v = 1e-6;      ///< m/s
    int max_order = 5;         ///< 1..5; BDF3–4 add energy to undamped modes (docs/integrators.md §1.11)
    double max_step = 0;       ///< s, 0 = no limit
    double init_step = 0;      ///< s, 0 = IDA's choice
    long max_steps = 1000000;  ///< internal steps per step() call
  };
  /// Throws InputError on an out-of-range parameter (never clamps).
  explicit IdaIntegrator(Params p);
  ~IdaIntegrator() override;
  IdaIntegrator(const IdaIntegrator&) = delete;
  IdaIntegrator& operator=(const IdaIntegrator&) = delete;

  std::string_view name() const override { return "ida"; }
  Status init(const Model& model, State& s) override;
  std::string init_note() const override { return init_note_; }
  /// Advances to s.t + dt (interpolated output); an IDA failure is Fatal with its flag name.
  StepResult step(State& s, double dt) override;
  ParamSet describe() const override;
  /// Asked at every residual evaluation: a request ends the step (IDA stops with a residual
  /// failure, the run loop then ends the run at its last accepted state), so that a signal or a
  /// wall-time limit does not wait for an output interval that may take minutes at tight rtol.
  void set_cancel(CancelCheck check) override { cancel_ = std::move(check); }

  /// IDA's own counters since init().
  struct Counters {
    long steps = 0, residual_evals = 0, jacobian_evals = 0, setups = 0, nonlinear_iters = 0,
         nonlinear_fails = 0, error_test_fails = 0;
    int last_order = 0;
    double last_step = 0;
  };
  Counters counters() const;

  /// F(t, y, ẏ) and the dense 2n × 2n iteration matrix ∂F/∂y + c_j ∂F/∂ẏ exactly as handed to
  /// IDA (verification of the adapter; after init()).
  Vec residual_of(double t, const Vec& y, const Vec& yp);
  MatX iteration_matrix(double t, double cj, const Vec& y, const Vec& yp);

  // Callbacks (public for the C trampolines; not part of the interface).
  int residual_cb(double t, const double* y, const double* yp, double* F);
  int jacobian_cb(double t, double cj, const double* y, const double* yp, SUNMatrix J);

 private:
  std::string init_note_;  ///< why the last init() failed
  Params p_;
  const Model* model_ = nullptr;
  int n_ = 0;
  sundials::Context ctx_;
  sundials::Vector y_, yp_, atol_;
  sundials::Matrix J_;
  sundials::LinearSolverPtr ls_;
  void* mem_ = nullptr;
  std::exception_ptr parked_;
  CancelCheck cancel_;
  std::string message_;  ///< last SUNDIALS error message
  std::vector<double> stop_times_;
  std::vector<sunindextype> colptr_, rowval_;  ///< the fixed 2n × 2n CSC pattern
  Counters last_;
  // Work (sized in init()).
  Vec u_, v_, a_, r_;
  PatternMatrix Ju_, Jv_;
};

}  // namespace para
