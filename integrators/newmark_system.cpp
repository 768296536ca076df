#include "newmark_system.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace para {

std::string_view NewmarkSystem::predictor_name(Predictor p) {
  switch (p) {
    case Predictor::Displacement:
      return "displacement";
    case Predictor::Velocity:
      return "velocity";
    case Predictor::Acceleration:
      return "acceleration";
  }
  return "?";
}

NewmarkSystem::Predictor NewmarkSystem::predictor_from_name(std::string_view name) {
  for (Predictor p : {Predictor::Displacement, Predictor::Velocity, Predictor::Acceleration})
    if (predictor_name(p) == name) return p;
  throw InputError("Newmark system: unknown predictor '" + std::string(name) +
                   "' (displacement, velocity, acceleration)");
}

void NewmarkSystem::bind(const Model& model, const State& s, Coefficients c, Options o) {
  if (!(std::isfinite(o.length_floor) && o.length_floor > 0))
    throw InputError("Newmark system: length_floor must be > 0");
  model_ = &model;
  c_ = c;
  o_ = o;
  jc_ = {};
  jc_.load_stiffness = o.load_stiffness;
  const int n = model.n_dofs();
  model.lumped_mass(m_);
  m_max_ = m_.size() ? m_.maxCoeff() : 0.0;
  EnergyParts e;
  model.energy_parts(s.t, s.u, s.v, e);
  f_ref_ = e.f_ext.size() ? e.f_ext.lpNorm<Eigen::Infinity>() : 0.0;
  for (Vec* w : {&u_n_, &v_n_, &a_n_, &u_tilde_, &v_tilde_, &u_al_, &v_al_, &a_al_, &x0_, &g0_})
    w->setZero(n);
  g0_fresh_ = false;
}

Status NewmarkSystem::begin_step(const State& s, double h) {
  const double g = c_.gamma, b = c_.beta;
  h_ = h;
  t_eval_ = s.t + (1 - c_.alpha_f) * h;
  u_n_ = s.u;
  v_n_ = s.v;
  a_n_ = s.a;
  u_tilde_ = s.u + h * s.v + (h * h * (0.5 - b)) * s.a;
  v_tilde_ = s.v + (h * (1 - g)) * s.a;
  jc_.c_u = 1 - c_.alpha_f;
  jc_.c_v = (1 - c_.alpha_f) * g / (b * h);
  jc_.c_a = (1 - c_.alpha_m) / (b * h * h);
  x_scale_ = newton_start(o_.predictor, o_.length_floor, s, h, x0_);
  forget_energy_parts();
  g0_fresh_ = false;
  scale_pending_ = true;
  return Status::Ok;
}

void NewmarkSystem::set_force_scale(Status g0_status, const Vec& g0) {
  g_scale_ = newton_force_scale(g0_status, g0, jc_.c_a * m_max_ * x_scale_, f_ref_);
  scale_pending_ = false;
}

void NewmarkSystem::prepare_scales() {
  if (!scale_pending_) return;
  g0_status_ = eval(x0_, g0_);  // g(x₀), and the force scale from it
  g0_fresh_ = true;
}

void NewmarkSystem::levels(const Vec& x) {
  const double g = c_.gamma, b = c_.beta, af = c_.alpha_f, am = c_.alpha_m;
  const double ia = 1.0 / (b * h_ * h_);
  // a(x) into a_al_, v(x) into v_al_, then blend with the start of the step.
  a_al_ = ia * (x - u_tilde_);
  v_al_ = v_tilde_ + (g * h_) * a_al_;
  if (af != 0) {
    u_al_ = (1 - af) * x + af * u_n_;
    v_al_ = (1 - af) * v_al_ + af * v_n_;
  } else {
    u_al_ = x;
  }
  if (am != 0) a_al_ = (1 - am) * a_al_ + am * a_n_;
}

Status NewmarkSystem::eval(const Vec& x, Vec& g) {
  if (g0_fresh_) {
    g0_fresh_ = false;
    if (x.size() == x0_.size() && x == x0_) {
      g = g0_;
      return g0_status_;
    }
  }
  if (scale_pending_ && !(x == x0_)) prepare_scales();  // the scale is g(x₀)'s, wherever the solver starts
  levels(x);
  const bool fill = want_parts_ && c_.alpha_f == 0 && model_->residual_fills_energy();
  parts_filled_ = false;
  const Status st = fill ? model_->residual_with_energy(t_eval_, u_al_, v_al_, a_al_, g, parts_)
                         : model_->residual(t_eval_, u_al_, v_al_, a_al_, g);
  if (fill && st == Status::Ok) {
    parts_x_ = x;
    parts_filled_ = true;
  }
  if (scale_pending_) set_force_scale(st, g);
  return st;
}

Status NewmarkSystem::eval_jacobian(const Vec& x, PatternMatrix& J) {
  g0_fresh_ = false;
  levels(x);
  return model_->jacobian(t_eval_, u_al_, v_al_, a_al_, jc_, J);
}

NonlinearSystem::EvalStatus NewmarkSystem::eval_with_jacobian(const Vec& x, Vec& g, PatternMatrix& J) {
  if (g0_fresh_ || (scale_pending_ && !(x == x0_))) return NonlinearSystem::eval_with_jacobian(x, g, J);
  levels(x);
  const Status both = model_->residual_and_jacobian(t_eval_, u_al_, v_al_, a_al_, jc_, g, J);
  EvalStatus st{both, both};
  if (both != Status::Ok) {  // which one failed (rare: only then a second pass)
    st.g = model_->residual(t_eval_, u_al_, v_al_, a_al_, g);
    if (st.g != Status::Ok) st.J = Status::Ok;  // not evaluated beyond the failing g
  }
  if (scale_pending_) set_force_scale(st.g, g);
  return st;
}

void NewmarkSystem::finish(const Vec& x, State& s) {
  const double ia = 1.0 / (c_.beta * h_ * h_);
  s.a = ia * (x - u_tilde_);
  s.v = v_tilde_ + (c_.gamma * h_) * s.a;
  s.u = x;
  s.t = s.t + h_;
  // The parts were filled at (t_eval_, u_al_ = x): the new state's own if x is the accepted one.
  parts_valid_ = parts_filled_ && t_eval_ == s.t && parts_x_ == x;
  parts_t_ = s.t;
}

}  // namespace para

namespace para {

namespace {

class ConsistentAcceleration final : public NonlinearSystem {
 public:
  ConsistentAcceleration(const Model& m, const State& s) : model_(m), M_(m.pattern()) {
    Vec m_l, zero = Vec::Zero(m.n_dofs());
    m.lumped_mass(m_l);
    m.mass(M_);
    status_ = m.residual(s.t, s.u, s.v, zero, r0_);
    constexpr double tiny = std::numeric_limits<double>::min();
    g_scale_ = std::max(r0_.lpNorm<Eigen::Infinity>(), tiny);
    x_scale_ = std::max(r0_.cwiseQuotient(m_l).lpNorm<Eigen::Infinity>(), tiny);
  }
  const SparsityPattern& pattern() const override { return model_.pattern(); }
  /// g(a) = M a + r₀ = r(t0, u0, v0, a).
  Status eval(const Vec& x, Vec& g) override {
    M_.multiply(x, g);
    g += r0_;
    return g.allFinite() ? Status::Ok : Status::Recoverable;
  }
  /// ∂g/∂a = M.
  Status eval_jacobian(const Vec&, PatternMatrix& J) override {
    std::copy(M_.values().begin(), M_.values().end(), J.values().begin());
    return Status::Ok;
  }
  double x_scale() const override { return x_scale_; }
  double g_scale() const override { return g_scale_; }
  Status initial_status() const { return status_; }

 private:
  const Model& model_;
  PatternMatrix M_;
  Vec r0_;
  Status status_ = Status::Ok;
  double x_scale_ = 1, g_scale_ = 1;
};

}  // namespace

double newton_start(NewmarkSystem::Predictor p, double length_floor, const State& s, double h, Vec& x0) {
  switch (p) {
    case NewmarkSystem::Predictor::Displacement:
      x0 = s.u;
      break;
    case NewmarkSystem::Predictor::Velocity:
      x0 = s.u + h * s.v;
      break;
    case NewmarkSystem::Predictor::Acceleration:
      x0 = s.u + h * s.v + (0.5 * h * h) * s.a;
      break;
  }
  return std::max({s.u.lpNorm<Eigen::Infinity>(), h * s.v.lpNorm<Eigen::Infinity>(),
                   h * h * s.a.lpNorm<Eigen::Infinity>(), length_floor});
}

double newton_force_scale(Status g0_status, const Vec& g0, double inertial, double f_ref) {
  const double g0_norm = g0_status == Status::Ok && g0.allFinite() ? g0.lpNorm<Eigen::Infinity>() : 0.0;
  return std::max({inertial, g0_norm, f_ref});
}

IntegratorState implicit_state(double force_reference, const NonlinearSolver& solver) {
  IntegratorState st{{"force_reference", {force_reference}}};
  if (auto carried = solver.save_state(); !carried.empty()) st["nonlinear_solver"] = std::move(carried);
  return st;
}

double load_implicit_state(const IntegratorState& saved, std::string_view integrator,
                           NonlinearSolver& solver) {
  const double f_ref = saved_entry(saved, integrator, "force_reference", 1)[0];
  if (const auto it = saved.find("nonlinear_solver"); it != saved.end()) solver.load_state(it->second);
  return f_ref;
}

void describe_linear_solver(const NonlinearSolver& solver, ParamSet& d) {
  const auto it = d.find("linear_solver");
  const std::string used = solver.linear_solver_name();
  if (it != d.end() && it->second == "auto" && !used.empty() && used != "auto")
    d["linear_solver_used"] = used;
}

void check_initial_state(const Model& model, State& s) {
  const int n = model.n_dofs();
  if (s.u.size() != n || s.v.size() != n)
    throw InputError("initial state has " + std::to_string(s.u.size()) + " displacements and " +
                     std::to_string(s.v.size()) + " velocities; the model has " + std::to_string(n) +
                     " DOFs");
  if (s.a.size() != n) s.a = Vec::Zero(n);
}

Status consistent_acceleration(const Model& model, NonlinearSolver& solver, State& s, StepStats& stats,
                               std::string& note) {
  ConsistentAcceleration sys(model, s);
  if (sys.initial_status() != Status::Ok) {
    note = "r(t0, u0, v0, 0) could not be evaluated";
    return sys.initial_status();
  }
  Vec a = Vec::Zero(model.n_dofs());
  const SolveReport rep = solver.solve(sys, a);
  add_solve_report(stats, rep);
  if (rep.status != Status::Ok) {
    note = "consistent initial acceleration: " + rep.note;
    return rep.status;
  }
  s.a = a;
  return Status::Ok;
}

}  // namespace para

namespace para {

Status NewmarkStepper::init(const Model& model, State& s, NewmarkSystem::Coefficients c,
                            NewmarkSystem::Options o) {
  const int n = model.n_dofs();
  check_initial_state(model, s);
  if (!solver_) throw InputError("implicit integrator constructed without a nonlinear solver");
  system_.bind(model, s, c, o);
  model_ = &model;
  start_t_ = s.t;
  model.lumped_mass(lumped_mass_);
  for (auto& slot : physical_) slot.t = std::numeric_limits<double>::quiet_NaN();
  x_.setZero(n);
  init_note_.clear();
  StepStats stats;
  const Status st = consistent_acceleration(model, *solver_, s, stats, init_note_);
  bound_ = st == Status::Ok;
  return st;
}

StepResult NewmarkStepper::step(State& s, double h) {
  system_.forget_energy_parts();
  return solve_implicit_step(system_, *solver_, bound_, s, h, x_);
}

const Vec& NewmarkStepper::physical_acceleration(const State& x) const {
  for (int k = 0; k < 2; ++k) {
    const PhysicalAcceleration& slot = physical_[k];
    if (slot.t == x.t && slot.u.size() == x.u.size() && slot.u == x.u) {
      next_slot_ = 1 - k;  // a new state replaces the other slot, not the one just returned
      return slot.a;
    }
  }
  PhysicalAcceleration& slot = physical_[next_slot_];
  next_slot_ = 1 - next_slot_;
  slot.t = x.t;
  slot.u = x.u;
  zero_.setZero(x.u.size());
  // ā = −r(t, u, v, 0)/m_l; where the model cannot evaluate r, or a DOF has no mass, the scheme's a.
  if (model_->residual(x.t, x.u, x.v, zero_, slot.a) != Status::Ok || !slot.a.allFinite()) {
    slot.a = x.a;
    return slot.a;
  }
  for (Eigen::Index i = 0; i < slot.a.size(); ++i)
    slot.a[i] = lumped_mass_[i] > 0 ? -slot.a[i] / lumped_mass_[i] : x.a[i];
  return slot.a;
}

void NewmarkStepper::local_error(const State& before, const State& after, LocalError& e) const {
  const NewmarkSystem::Coefficients& c = system_.coefficients();
  const double h = after.t - before.t, delta = c.alpha_m - c.alpha_f;
  // From init()'s consistent a₀ (unshifted) to a shifted a₁, or between two shifted ones.
  const bool first = before.t == start_t_;
  const double cu = first ? c.beta * (1 + delta) - 1.0 / 6.0 : c.beta + 0.5 * delta - 1.0 / 6.0;
  const double cv = first ? c.gamma * (1 + delta) - 0.5 : c.gamma + delta - 0.5;
  const Vec& a0 = physical_acceleration(before);
  const Vec& a1 = physical_acceleration(after);
  e.u = (cu * h * h) * (a1 - a0);
  e.v = (cv * h) * (a1 - a0);
  e.order = std::abs(cv) > 1e-12 ? 2 : 3;
}

}  // namespace para
