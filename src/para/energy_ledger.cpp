#include "para/energy_ledger.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace para {

void EnergyLedger::start(const Model& model, const State& s) {
  model.energy_parts(s.t, s.u, s.v, now_);
  prev_ = now_;  // sizes every vector once
  u_prev_ = s.u;
  e0_ = now_.kinetic + now_.strain();
  w_ext_ = w_drag_ = w_damp_ = w_act_ = scale_ = 0;
  update_scale();
  started_ = true;
}

void EnergyLedger::resume(const Model& model, const State& s, const Sums& sums) {
  model.energy_parts(s.t, s.u, s.v, now_);
  prev_ = now_;
  u_prev_ = s.u;
  e0_ = sums.e0;
  w_ext_ = sums.w_ext;
  w_drag_ = sums.w_drag;
  w_damp_ = sums.w_damp;
  w_act_ = sums.w_act;
  scale_ = sums.scale;
  started_ = true;
}

void EnergyLedger::update(const Model& model, const State& s, const StepWorks* exact,
                          const EnergyParts* configuration, bool whole) {
  std::swap(prev_, now_);
  if (configuration) {
    now_ = *configuration;  // same sizes: no allocation
    if (!whole) model.velocity_energy_parts(s.t, s.u, s.v, now_);
  } else {
    model.energy_parts(s.t, s.u, s.v, now_);
  }
  if (exact) {
    w_ext_ += exact->ext;
    w_drag_ += exact->drag;
    w_damp_ += exact->damp;
    w_act_ += exact->act;
    u_prev_ = s.u;
    update_scale();
    return;
  }
  const auto du = s.u - u_prev_;
  w_ext_ += 0.5 * (prev_.f_ext + now_.f_ext).dot(du);
  w_drag_ += 0.5 * (prev_.f_drag + now_.f_drag).dot(du);
  w_damp_ += 0.5 * (prev_.f_damp + now_.f_damp).dot(du);
  if (now_.cut_length.size() > 0 && now_.cut_length.size() == prev_.cut_length.size())
    w_act_ += 0.5 * (prev_.dPi_dL0 + now_.dPi_dL0).dot(now_.cut_length - prev_.cut_length);
  if (now_.support_displacement.size() > 0 &&
      now_.support_displacement.size() == prev_.support_displacement.size())
    w_act_ += 0.5 * (prev_.support_force + now_.support_force)
                        .dot(now_.support_displacement - prev_.support_displacement);
  u_prev_ = s.u;
  update_scale();
}

void EnergyLedger::update_scale() {
  scale_ = std::max(
      {scale_, now_.kinetic + now_.strain(), std::abs(w_ext_), std::abs(w_drag_), w_damp_, std::abs(w_act_)});
}

double EnergyLedger::balance() const {
  return now_.kinetic + now_.strain() - e0_ - w_ext_ - w_drag_ + w_damp_ - w_act_;
}

double EnergyLedger::energy_error() const {
  return scale_ > 0 ? std::abs(balance()) / scale_ : 0.0;
}

}  // namespace para
