#include "energy_momentum.hpp"

#include <algorithm>
#include <cmath>

#include "para/params.hpp"

namespace para {

void EnergyMomentumSystem::bind(const Model& model, const State& s, NewmarkSystem::Options o,
                                double dissipation) {
  if (!(std::isfinite(o.length_floor) && o.length_floor > 0))
    throw InputError("energy-momentum system: length_floor must be > 0");
  model_ = &model;
  o_ = o;
  alpha_ = dissipation;
  jc_ = {};
  jc_.load_stiffness = o.load_stiffness;
  Vec m;
  model.lumped_mass(m);
  m_max_ = m.size() ? m.maxCoeff() : 0.0;
  EnergyParts e;
  model.energy_parts(s.t, s.u, s.v, e);
  f_ref_ = e.f_ext.size() ? e.f_ext.lpNorm<Eigen::Infinity>() : 0.0;
  const int n = model.n_dofs();
  for (Vec* w : {&u_n_, &v_n_, &a_n_, &x0_, &g0_, &v_m_, &a_m_, &work_v_, &work_a_}) w->setZero(n);
  g0_fresh_ = false;
}

Status EnergyMomentumSystem::begin_step(const State& s, double h) {
  h_ = h;
  u_n_ = s.u;
  v_n_ = s.v;
  a_n_ = s.a;
  step_ = {s.t, h, &u_n_, alpha_};
  jc_.c_u = 1;
  jc_.c_v = 1 / h;
  jc_.c_a = 1 / ((0.5 + alpha_) * h * h);
  x_scale_ = newton_start(o_.predictor, o_.length_floor, s, h, x0_);
  g0_fresh_ = false;
  g0_status_ = eval(x0_, g0_);
  g_scale_ = newton_force_scale(g0_status_, g0_, jc_.c_a * m_max_ * x_scale_, f_ref_);
  g0_fresh_ = true;
  return g0_status_;
}

void EnergyMomentumSystem::rates(const Vec& x) {
  v_m_ = (x - u_n_) / h_;
  a_m_ = (v_m_ - v_n_) / ((0.5 + alpha_) * h_);  // (v_{n+1} − v_n)/h
}

Status EnergyMomentumSystem::eval(const Vec& x, Vec& g) {
  if (g0_fresh_) {
    g0_fresh_ = false;
    if (x.size() == x0_.size() && x == x0_) {
      g = g0_;
      return g0_status_;
    }
  }
  rates(x);
  return model_->discrete_step(step_, x, v_m_, a_m_, jc_, &g, nullptr, nullptr);
}

Status EnergyMomentumSystem::eval_jacobian(const Vec& x, PatternMatrix& J) {
  g0_fresh_ = false;
  rates(x);
  return model_->discrete_step(step_, x, v_m_, a_m_, jc_, nullptr, &J, nullptr);
}

void EnergyMomentumSystem::finish(const Vec& x, State& s) const {
  s.v = ((x - u_n_) / h_ - (0.5 - alpha_) * v_n_) / (0.5 + alpha_);
  s.a = (s.v - v_n_) / h_;
  s.u = x;
  s.t = s.t + h_;
}

void EnergyMomentumSystem::works(const State& before, const State& after, StepWorks& w) const {
  const double h = after.t - before.t;
  const DiscreteStep step{before.t, h, &before.u, alpha_};
  work_v_ = (after.u - before.u) / h;
  work_a_ = (after.v - before.v) / h;
  if (model_->discrete_step(step, after.u, work_v_, work_a_, jc_, nullptr, nullptr, &w) != Status::Ok)
    w = {std::nan(""), std::nan(""), std::nan(""), std::nan("")};
}

EnergyMomentum::EnergyMomentum(Params p, std::unique_ptr<NonlinearSolver> solver, ParamSet settings)
    : p_(p), solver_(std::move(solver)), settings_(std::move(settings)) {
  if (!(std::isfinite(p.rho_inf) && p.rho_inf >= 0 && p.rho_inf <= 1))
    throw InputError("integrator 'energy_momentum': rho_inf must be in [0, 1] (got " +
                     format_param(p.rho_inf) + ")");
  alpha_ = (1 - p.rho_inf) / (2 * (1 + p.rho_inf));
  if (!p.load_stiffness)
    throw InputError(
        "integrator 'energy_momentum': the discrete gradient's Jacobian is not symmetric; "
        "linear_solver=symmetric cannot be used with it (auto, klu, umfpack, mumps or iterative)");
  if (!solver_) throw InputError("integrator 'energy_momentum': no nonlinear solver");
}

Status EnergyMomentum::init(const Model& model, State& s) {
  check_initial_state(model, s);
  system_.bind(model, s, {p_.load_stiffness, p_.length_floor, p_.predictor}, alpha_);
  x_.setZero(model.n_dofs());
  init_note_.clear();
  StepStats stats;
  const Status st = consistent_acceleration(model, *solver_, s, stats, init_note_);
  bound_ = st == Status::Ok;
  return st;
}

StepResult EnergyMomentum::step(State& s, double h) {
  return solve_implicit_step(system_, *solver_, bound_, s, h, x_);
}

ParamSet EnergyMomentum::describe() const {
  ParamSet d = settings_;
  d["integrator"] = std::string(name());
  d["scheme"] =
      "midpoint rule, elastic force as a discrete gradient (the stress averaged along the strain "
      "segment: Simo-Tarnow for St Venant-Kirchhoff), loads and damping at the midpoint";
  d["rho_inf"] = format_param(p_.rho_inf);
  d["dissipation"] = format_param(alpha_);
  d["kinematics"] = "(u1 - u0)/dt = (1/2 - dissipation) v0 + (1/2 + dissipation) v1";
  d["order"] = std::to_string(alpha_ == 0 ? 2 : 1);
  d["stability"] = alpha_ == 0
                       ? "unconditional: energy conserved (undamped linear: rho = 1)"
                       : "unconditional: energy decays (both eigenvalues -> -rho_inf as omega dt -> inf)";
  d["length_floor"] = format_param(p_.length_floor);
  d["predictor"] = std::string(NewmarkSystem::predictor_name(p_.predictor));
  d["newton_scales"] =
      "x: max(|u|, dt|v|, dt^2|a|, length_floor) m; g: max(m_max x_scale/((1/2 + dissipation) dt^2), "
      "|g(x0)|, |F_ext(t0)|) N";
  if (!init_note_.empty()) d["init_note"] = init_note_;
  describe_linear_solver(*solver_, d);
  return d;
}

}  // namespace para
