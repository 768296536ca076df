#include "para/model.hpp"

namespace para {

Status Model::discrete_step(const DiscreteStep& step, const Vec& u_b, const Vec& v, const Vec& a,
                            JacobianCoeffs c, Vec* r, PatternMatrix* J, StepWorks* works) const {
  const double t_m = step.t_a + 0.5 * step.h;
  const Vec u_m = 0.5 * (*step.u_a + u_b);
  Status s = Status::Ok;
  if (r) s = residual(t_m, u_m, v, a, *r);
  if (s == Status::Ok && J) {
    JacobianCoeffs cm = c;
    cm.c_u *= 0.5;  // ∂u_m/∂u_b
    s = jacobian(t_m, u_m, v, a, cm, *J);
  }
  if (s == Status::Ok && step.dissipation != 0 && (r || J)) {
    // α (r(t_m, u_b, 0, 0) − r(t_m, u_a, 0, 0)), and α c_u ∂r/∂u at u_b.
    const Vec zero = Vec::Zero(u_b.size());
    Vec rb, ra;
    if (r) {
      s = worst(residual(t_m, u_b, zero, zero, rb), residual(t_m, *step.u_a, zero, zero, ra));
      *r += step.dissipation * (rb - ra);
    }
    if (s == Status::Ok && J) {
      PatternMatrix Jb(pattern());
      s = jacobian(t_m, u_b, zero, zero, {step.dissipation * c.c_u, 0, 0, c.load_stiffness}, Jb);
      auto Jv = J->values();
      const auto Bv = Jb.values();
      for (std::size_t k = 0; k < Jv.size(); ++k) Jv[k] += Bv[k];
    }
  }
  if (works) {
    // Forces at the midpoint times Δu; the actuator work from ∂Π/∂L0 and ∂Π/∂u_p there and the
    // changes of L0 and u_p over the step (midpoint quadrature).
    const Vec du = u_b - *step.u_a;
    EnergyParts m, ea, eb;
    energy_parts(t_m, u_m, v, m);
    energy_parts(step.t_a, *step.u_a, v, ea);
    energy_parts(step.t_a + step.h, u_b, v, eb);
    works->ext = m.f_ext.dot(du);
    works->drag = m.f_drag.size() ? m.f_drag.dot(du) : 0.0;
    works->damp = m.f_damp.size() ? m.f_damp.dot(du) : 0.0;
    works->act = 0;
    if (m.cut_length.size() && eb.cut_length.size() == m.cut_length.size())
      works->act += m.dPi_dL0.dot(eb.cut_length - ea.cut_length);
    if (m.support_force.size() && eb.support_displacement.size() == m.support_force.size())
      works->act += m.support_force.dot(eb.support_displacement - ea.support_displacement);
  }
  return s;
}

}  // namespace para
