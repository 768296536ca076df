// para_demo: assembles the demo canopy (every term of the FE core), prints its size, mass and
// energy parts at a deformed state, verifies J against central differences on sampled columns,
// and times residual and Jacobian assembly.
//   usage: para_demo [--cells N] [--columns K]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>
#include "para/version.hpp"

#include "demo_scene.hpp"
#include "para/fe/structural_model.hpp"

namespace {

int parse_int(const std::string& opt, const char* value, int lo, int hi) {
  if (!value) throw para::InputError(opt + ": missing value");
  char* end = nullptr;
  const long v = std::strtol(value, &end, 10);
  if (*value == '\0' || *end != '\0') throw para::InputError(opt + ": '" + value + "' is not an integer");
  if (v < lo || v > hi)
    throw para::InputError(opt + ": " + value + " is outside [" + std::to_string(lo) + ", " +
                           std::to_string(hi) + "]");
  return static_cast<int>(v);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace para;
  int cells = 12, columns = 60;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--cells") {
        cells = parse_int(a, i + 1 < argc ? argv[++i] : nullptr, 2, 400);
      } else if (a == "--columns") {
        columns = parse_int(a, i + 1 < argc ? argv[++i] : nullptr, 1, 1000000);
      } else if (a == "--help" || a == "-h") {
        std::printf("usage: para_demo [--cells N (2..400, default 12)] [--columns K (default 60)]\n");
        return 0;
      } else {
        throw InputError("unknown option '" + a + "' (try --help)");
      }
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "para_demo: %s\n", e.what());
    return 2;
  }

  const DemoSceneOptions opts{.cells = cells};  // λ = 0: J is then exact (structural_model.hpp)
  const StructuralModel model(demo_scene(opts));
  const int n = model.n_dofs();
  std::printf("parabench %s (%s) — demo canopy\n", para::kVersion, para::kGitRevision);
  std::printf("  nodes %d, membranes %zu, cables %zu, DOFs %d, J nonzeros %d, total mass %.6g kg\n",
              model.n_nodes(), model.scene().membranes.size(), model.scene().cables.size(), n,
              model.pattern().nnz(), model.total_mass());

  // A deformed, moving state: canopy stretched 1 % and bulged upward (tapes taut, well away from
  // the slack/taut kink that central differences must not straddle), random velocities.
  std::mt19937 gen(1);
  std::normal_distribution<double> nd;
  Eigen::Matrix3Xd x;
  model.positions(0.0, Vec::Zero(n), x);
  for (int N = 0; N < model.n_nodes(); ++N) {
    const double r2 = x.col(N).head<2>().squaredNorm();
    if (x(2, N) > -1e-9) x.col(N) << 1.01 * x(0, N), 1.01 * x(1, N), 0.02 * (1.0 - r2);
  }
  Eigen::Matrix3Xd D(3, model.n_nodes());
  for (int N = 0; N < model.n_nodes(); ++N) D.col(N) = x.col(N) - model.scene().nodes[N];
  Vec u, v(n), a = Vec::Zero(n), r(n);
  model.dofs().gather(D, u);
  for (int i = 0; i < n; ++i) v[i] = 0.5 * nd(gen);
  const double t = 0.8;

  EnergyParts e;
  model.energy_parts(t, u, v, e);
  std::printf("  energy at t = %.2f s: KE %.6g J, SE membrane %.6g J, SE cable %.6g J\n", t, e.kinetic,
              e.strain_membrane, e.strain_cable);
  std::printf("  power: external %.6g W, drag %.6g W, damping %.6g W\n", e.f_ext.dot(v), e.f_drag.dot(v),
              -e.f_damp.dot(v));
  std::printf("  largest Green strain %.3e\n", model.max_green_strain(0.0, u));

  // J for c = (1, γ/(βΔt), 1/(βΔt²)) with Δt = 1e-3, checked column by column.
  const JacobianCoeffs c{1.0, 2000.0, 4e6};
  PatternMatrix J(model.pattern());
  if (model.residual_and_jacobian(t, u, v, a, c, r, J) != Status::Ok) {
    std::fprintf(stderr, "para_demo: assembly failed at the demo state\n");
    return 1;
  }
  std::uniform_int_distribution<int> pick(0, n - 1);
  double worst = 0, scale = 0;
  Vec up = u, vp = v, ap = a, rp(n), rm(n), col(n), jcol(n), ej = Vec::Zero(n);
  for (int k = 0; k < columns; ++k) {
    const int j = pick(gen);
    const double h = 1e-6;
    up[j] += h * c.c_u;
    vp[j] += h * c.c_v;
    ap[j] += h * c.c_a;
    model.residual(t, up, vp, ap, rp);
    up[j] -= 2 * h * c.c_u;
    vp[j] -= 2 * h * c.c_v;
    ap[j] -= 2 * h * c.c_a;
    model.residual(t, up, vp, ap, rm);
    up[j] = u[j];
    vp[j] = v[j];
    ap[j] = a[j];
    col = (rp - rm) / (2 * h);
    ej.setZero();
    ej[j] = 1;
    J.multiply(ej, jcol);
    worst = std::max(worst, (col - jcol).cwiseAbs().maxCoeff());
    scale = std::max(scale, col.cwiseAbs().maxCoeff());
  }
  std::printf("  Jacobian check on %d columns (central differences along c, h = 1e-6): max rel. error %.2e\n",
              columns, worst / scale);

  using clock = std::chrono::steady_clock;
  auto time_it = [&](auto&& f) {
    const int reps = 20;
    const auto t0 = clock::now();
    for (int i = 0; i < reps; ++i) f();
    return std::chrono::duration<double, std::micro>(clock::now() - t0).count() / reps;
  };
  const double tr = time_it([&] { model.residual(t, u, v, a, r); });
  const double tj = time_it([&] { model.jacobian(t, u, v, a, c, J); });
  std::printf("  assembly: residual %.1f us, Jacobian %.1f us (%zu elements)\n", tr, tj,
              model.scene().membranes.size() + model.scene().cables.size());
  return worst / scale <= 1e-6 ? 0 : 1;
}
