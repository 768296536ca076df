// A downstream program on the installed libraries: it builds a scene in code (a mass on a stiff
// cable, released from rest at 60 degrees), runs it with the trapezoidal rule through the
// integrator registry and the run loop, and checks the period against the rigid pendulum's
// T = 4 sqrt(L/g) K(sin(theta0/2)) (K by the arithmetic-geometric mean). Exit 0 when within
// 1e-3, else 1.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "para/fe/structural_model.hpp"
#include "para/integrators/register.hpp"
#include "para/run.hpp"

namespace {

/// Complete elliptic integral of the first kind, K(k) = pi / (2 AGM(1, sqrt(1 - k^2))).
double elliptic_k(double k) {
  double a = 1, b = std::sqrt(1 - k * k);
  for (int i = 0; i < 30; ++i) {
    const double next = (a + b) / 2;
    b = std::sqrt(a * b);
    a = next;
  }
  return std::numbers::pi / (2 * a);
}

/// The bob's horizontal position at every output.
class Recorder final : public para::RunObserver {
 public:
  explicit Recorder(int dof, double x0) : dof_(dof), x0_(x0) {}
  void output(const para::State& s, const para::StepResult&, const para::StepStats&,
              const para::EnergyLedger&) override {
    t.push_back(s.t);
    x.push_back(x0_ + s.u[dof_]);
  }
  std::vector<double> t, x;

 private:
  int dof_;
  double x0_;
};

}  // namespace

int main() {
  const double L = 1.0, m = 1.0, g = 9.81, EA = 1e6, theta0 = std::numbers::pi / 3;
  const double period = 4 * std::sqrt(L / g) * elliptic_k(std::sin(theta0 / 2));

  para::Scene scene;
  scene.nodes = {para::Vec3::Zero(), para::Vec3(L * std::sin(theta0), 0, -L * std::cos(theta0))};
  scene.fixed = {{true, true, true}, {false, false, false}};
  scene.cable_properties.push_back({"rod", EA, 0.0, 0.0, 0.0});
  // Cut so that at release the cable carries about m g cos(theta0), the rigid pendulum's tension.
  scene.cables.push_back({{0, 1}, 0, L / (1 + m * g * std::cos(theta0) / EA), -1});
  scene.point_masses.push_back({1, m, 0.0});
  scene.gravity = para::Vec3(0, 0, -g);
  const para::StructuralModel model(std::move(scene));

  std::unique_ptr<para::Integrator> newmark = para::integrators().make("newmark", {{"gamma", "0.5"}});
  para::State s;
  s.u = para::Vec::Zero(model.n_dofs());
  s.v = para::Vec::Zero(model.n_dofs());
  if (newmark->init(model, s) != para::Status::Ok) {
    std::fprintf(stderr, "init failed: %s\n", newmark->init_note().c_str());
    return 1;
  }
  para::RunControl control;
  control.t_end = 2.2 * period;
  control.dt = period / 400;
  control.output_every = 0;  // after every step
  Recorder rec(model.dofs().dof(1, 0), L * std::sin(theta0));
  const para::RunSummary summary = para::run(model, *newmark, s, control, &rec);
  if (summary.status != para::Status::Ok) {
    std::fprintf(stderr, "run failed: %s\n", summary.reason.c_str());
    return 1;
  }
  // Upward crossings of x = 0 (linear interpolation between outputs); the period is their spacing.
  std::vector<double> up;
  for (std::size_t k = 1; k < rec.t.size(); ++k)
    if (rec.x[k - 1] < 0 && rec.x[k] >= 0)
      up.push_back(rec.t[k - 1] + (rec.t[k] - rec.t[k - 1]) * -rec.x[k - 1] / (rec.x[k] - rec.x[k - 1]));
  if (up.size() < 2) {
    std::fprintf(stderr, "fewer than two upward crossings in %zu outputs\n", rec.t.size());
    return 1;
  }
  const double measured = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
  const double error = std::abs(measured / period - 1);
  std::printf("pendulum: %ld steps, period %.6f s, closed form %.6f s, relative error %.2e\n", summary.steps,
              measured, period, error);
  return error < 1e-3 ? 0 : 1;
}
