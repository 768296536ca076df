// Membrane prestress by an isotropic prestretch per membrane property (MembraneGeometry::make,
// scene key "prestretch"): the uniform stress and strain it gives at u = 0 against the closed form
// (a patch test: no residual at the interior nodes), the mass from the stress-free area, the
// Jacobian against finite differences, and the prestressed square membrane under pressure against
// the series solution of T ∇²w = −q, converging at second order under mesh refinement.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "para/fe/jacobian_check.hpp"
#include "para/fe/structural_model.hpp"
#include "para/io/hdf5_reader.hpp"
#include "run_parabench.hpp"

namespace para {
namespace {

namespace fs = std::filesystem;
using test_support::Result;
using test_support::run_parabench;

constexpr double kE = 2e8, kNu = 0.3, kH = 1e-4, kRho = 500;

/// An n × n grid of quadrilaterals on the square [0, a]², edges clamped, one membrane property
/// with prestretch s.
Scene prestressed_square(int n, double a, double s) {
  Scene sc;
  sc.membrane_properties.push_back({"fabric", kE, kNu, kH, kRho, nullptr, s});
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) sc.nodes.emplace_back(a * i / n, a * j / n, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      sc.membranes.push_back({{id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)}, 0});
  sc.fixed.assign(sc.nodes.size(), {false, false, false});
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      if (i == 0 || j == 0 || i == n || j == n) sc.fixed[id(i, j)] = {true, true, true};
  return sc;
}

TEST(Prestress, UniformIsotropicStressAndStrainAtRest) {
  // Green strain E = ½(s² − 1) in every direction of the stress-free fabric; St Venant–Kirchhoff
  // gives S = h E_Y E/(1 − ν), and the Cauchy resultant per current length is the same (F = s I,
  // J = s²: σ = J⁻¹ F S Fᵀ = S). The interior nodes are in equilibrium.
  const double s = 1.01, a = 1.0;
  const StructuralModel m(prestressed_square(6, a, s));
  const Vec zero = Vec::Zero(m.n_dofs());
  std::vector<MembraneStressState> st;
  m.membrane_stress_states(0.0, zero, st);
  const double E = 0.5 * (s * s - 1), T = kH * kE / (1 - kNu) * E;
  for (const MembraneStressState& e : st) {
    EXPECT_NEAR(e.stress[0], T, 1e-10 * T);
    EXPECT_NEAR(e.stress[1], T, 1e-10 * T);
    EXPECT_NEAR(e.strain[0], E, 1e-12);
    EXPECT_NEAR(e.strain[1], E, 1e-12);
  }
  Vec r(m.n_dofs());
  ASSERT_EQ(m.residual(0, zero, zero, zero, r), Status::Ok);
  EXPECT_LE(r.cwiseAbs().maxCoeff(), 1e-9 * T * a / 6);  // against an element edge force
  // The fabric's mass is that of its stress-free area: ρ h a²/s².
  EXPECT_NEAR(m.total_mass(), kRho * kH * a * a / (s * s), 1e-12 * kRho * kH);
  // s = 1: stress-free.
  const StructuralModel free(prestressed_square(6, a, 1.0));
  free.membrane_stress_states(0.0, zero, st);
  EXPECT_EQ(st[0].stress[0], 0.0);
}

TEST(Prestress, JacobianOfAPrestretchedMembraneMatchesFiniteDifferences) {
  Scene sc = prestressed_square(3, 1.0, 1.02);
  sc.pressure_groups.push_back({"p", {0, 1, 2, 3, 4, 5, 6, 7, 8}, 5.0});
  const StructuralModel m(std::move(sc));
  Vec u = Vec::Zero(m.n_dofs());
  for (int k = 0; k < u.size(); ++k) u[k] = 0.003 * std::sin(1.7 * k + 0.3);
  const Vec z = Vec::Zero(m.n_dofs());
  const auto rep = verify::check_jacobian(m, 0, u, z, z, verify::Wrt::U);
  EXPECT_LE(rep.rel_error, 1e-6) << rep.worst;
  EXPECT_EQ(rep.missing_slots, 0);
}

/// The scene file of prestressed_square(n) with pressure q on every element and a centre probe.
std::string square_scene_json(int n, double a, double s, double q) {
  std::ostringstream o;
  o.precision(17);
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  o << "{\"nodes\": [";
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) o << (i || j ? ", " : "") << "[" << a * i / n << ", " << a * j / n << ", 0]";
  o << "],\n \"membrane_properties\": {\"fabric\": {\"E\": " << kE << ", \"nu\": " << kNu
    << ", \"thickness\": " << kH << ", \"density\": " << kRho << ", \"prestretch\": " << s
    << "}},\n \"membranes\": [";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      o << (i || j ? ", " : "") << "{\"nodes\": [" << id(i, j) << ", " << id(i + 1, j) << ", "
        << id(i + 1, j + 1) << ", " << id(i, j + 1) << "], \"property\": \"fabric\"}";
  o << "],\n \"pressure_groups\": [{\"elements\": [";
  for (int e = 0; e < n * n; ++e) o << (e ? ", " : "") << e;
  o << "], \"pressure\": " << q << "}],\n \"fixed\": [";
  bool first = true;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      if (i == 0 || j == 0 || i == n || j == n) {
        o << (first ? "" : ", ") << "{\"node\": " << id(i, j) << "}";
        first = false;
      }
  o << "],\n \"probes\": {\"centre\": " << id(n / 2, n / 2)
    << "},\n \"time\": {\"t_end\": 1, \"dt\": 0.25}}\n";
  return o.str();
}

TEST(Prestress, SquareMembraneUnderPressureMatchesTheSeriesAtSecondOrder) {
  // Small deflection of a membrane under uniform tension T: T ∇²w = −q on the square of side a,
  // w = 0 on the edges; at the centre w = (16 q a²/(π⁴ T)) Σ_{m,n odd} (−1)^((m+n)/2 − 1) / (m n (m² + n²))
  // (≈ 0.0737 q a²/T). q is small enough that the deflection's own strain (≈ (w/a)² ≈ 1e-6) is far
  // below the prestrain (1e-2). The static solve needs no regularisation: the prestress stiffens the
  // flat membrane from the start.
  const double a = 1.0, s = 1.01, q = 4.0;
  const double T = kH * kE / (1 - kNu) * 0.5 * (s * s - 1);
  double series = 0;
  for (int m = 1; m < 400; m += 2)
    for (int n = 1; n < 400; n += 2)
      series += (((m + n) / 2 - 1) % 2 ? -1.0 : 1.0) / (double(m) * n * (double(m) * m + double(n) * n));
  const double w_exact = 16 * q * a * a / (std::pow(std::numbers::pi, 4) * T) * series;
  EXPECT_NEAR(w_exact * T / (q * a * a), 0.0737, 1e-4);  // the tabulated coefficient
  const fs::path dir = fs::temp_directory_path() / ("para_test_prestress-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<double> err;
  for (const int n : {8, 16}) {
    const fs::path scene = dir / ("square" + std::to_string(n) + ".json");
    std::ofstream(scene) << square_scene_json(n, a, s, q);
    const fs::path out = dir / ("square" + std::to_string(n) + ".h5");
    const Result r =
        run_parabench({"--scene", scene.string(), "--static", "--quiet", "--force", "--out", out.string()});
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    const std::vector<double> x = Hdf5Reader(out).read("/probes/centre/x");
    const double w = x.back();  // pressure on the +z side of counter-clockwise quads: +z
    err.push_back(std::abs(std::abs(w) - w_exact) / w_exact);
  }
  fs::remove_all(dir);
  EXPECT_LT(err[1], 1e-2) << "16 x 16: " << err[1];
  EXPECT_GT(err[0] / err[1], 3.0) << "8 x 8: " << err[0] << ", 16 x 16: " << err[1];  // ≈ 4: second order
}

TEST(Prestress, ABadPrestretchNamesTheKey) {
  const fs::path dir = fs::temp_directory_path() / ("para_test_prestress_bad-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string text = square_scene_json(2, 1.0, 1.01, 1.0);
  const auto at = text.find("\"prestretch\": ") + std::string("\"prestretch\": ").size();
  text.replace(at, text.find('}', at) - at, "-1");
  std::ofstream(dir / "bad.json") << text;
  const Result r = run_parabench({"--scene", (dir / "bad.json").string(), "--quiet"});
  fs::remove_all(dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("membrane_properties.fabric.prestretch"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace para
