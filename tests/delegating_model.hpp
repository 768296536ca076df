#pragma once
// A Model that forwards everything to another one: test doubles override only what they change.
#include "para/model.hpp"

namespace para::test {

class DelegatingModel : public Model {
 public:
  explicit DelegatingModel(const Model& inner) : inner_(inner) {}
  int n_dofs() const override { return inner_.n_dofs(); }
  const SparsityPattern& pattern() const override { return inner_.pattern(); }
  void mass(PatternMatrix& M) const override { inner_.mass(M); }
  void lumped_mass(Vec& m) const override { inner_.lumped_mass(m); }
  Status residual(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r) const override {
    return inner_.residual(t, u, v, a, r);
  }
  Status jacobian(double t, const Vec& u, const Vec& v, const Vec& a, JacobianCoeffs c,
                  PatternMatrix& J) const override {
    return inner_.jacobian(t, u, v, a, c, J);
  }
  void energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const override {
    inner_.energy_parts(t, u, v, e);
  }
  std::vector<double> schedule_breakpoints() const override { return inner_.schedule_breakpoints(); }

 protected:
  const Model& inner_;
};

}  // namespace para::test
