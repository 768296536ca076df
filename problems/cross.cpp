/// Problem 'cross' (docs/problems.md A; paper Sec. V.A, Figs. 1-5). Values docs/problems.md and the paper
/// leave open, and why they are what they are (measured on the default mesh, 0.1 m):
///
/// Fold. Each arm is turned 180° about its shared edge onto the INNER face of the centre square
/// (the side of the lines and of the pressure source), arm k (+x, +y, −x, −y) at depth k · fold_gap.
/// The turned arm's normal points down, away from the centre square, so the follower pressure
/// (docs/formulation.md §3, along g₁ × g₂) swings each arm down and out: it opens the fold. Folded onto
/// the outer face instead, the same pressure would drive every arm through the centre square (no
/// contact in the model). While folded, the four arm layers outweigh the centre: the net pressure
/// force points down (projected area −4.0 m²) until the arms pass the vertical.
///
/// Pressure p = 24.3 Pa, constant (paper). The open canopy projects A_z ≈ 3.72 m² of its 7.2 m²,
/// so p A_z ≈ 90 N of the 100 N weight; drag of payload, tapes and lines carries the rest at the
/// terminal speed, ≈ 7 m/s (q = ½ρv² ≈ 30 Pa: p ≈ 0.8 q, a plausible net pressure coefficient).
/// The pressure does not depend on the velocity, so the descent speed follows from the small
/// remainder W − p A_z = D(v): about 1 m/s less per Pa more (23 Pa gave 8.1 m/s at 20 s).
///
/// Drag (docs/formulation.md §5). Payload C_D S = 0.2 m² (a bluff 10 kg box of about 0.4 m × 0.4 m,
/// C_D ≈ 1.2). Lines: round, d = √(4A/π) = 3.44 mm, C_D,n = 1.0 (cylinder, Re ≈ 1500). Tapes: the
/// cable area 9.29e-6 m² is a 25 mm × 0.37 mm tape, and its 25 mm width is its drag diameter. The
/// prescribed pressure neither resists nor rights a sideways motion of the canopy; the tapes are
/// the velocity-dependent load at the canopy, and their drag sets how fast a control operation
/// moves the system sideways and how quickly it rights itself afterwards (with the 3.44 mm round
/// diameter and 23 Pa, the smoke mesh glided at 9.6 m/s and the four legs did not form a box).
///
/// Damping η(t) (docs/formulation.md §6): 300 1/s for 1 s, then linearly to 0 at 3 s. The fabric
/// (9.4 g/m²) under 24 Pa would accelerate at 2600 m/s²; η = 300 limits the free fabric speed to
/// p/(η ρ h) ≈ 9 m/s, so the arms swing open over about 0.8 s, while the payload sinks at most
/// g/η ≈ 3 cm/s. Afterwards it is removed: η M v acts on the absolute velocity, a drag the air
/// does not exert (η = 0.02 1/s would already be 1.4 N of the ≈ 10 N drag at terminal speed).
/// λ = 0.
///
/// Lines: 8 elements (0.45 m) per suspension line, 2 (0.3 m) per control line: enough for the
/// slack lines to drape during the opening and to bow under their normal drag, few enough that
/// the ~100 line nodes stay small next to the canopy's. All start straight at 95 % of their cut
/// length (slack) below the folded canopy.
///
/// Integrator, step: see kWhyIntegrator. dt = 0.05 s: 100 s runs of the smoke mesh at dt = 0.005,
/// 0.01, 0.02 and 0.05 s agree in the payload velocities to 0.01 m/s and in its track to 0.5 m up
/// to the third control operation; the last legs differ by up to 5 m (of a 75 m box) with no trend
/// in dt, as the heading of the canopy is neutrally stable and drifts with small differences.
/// During the opening the run loop cuts the step (to 0.4 ms at the least) by itself.
#include "cross.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "membrane_law.hpp"
#include "para/fe/structural_model.hpp"
#include "parachute_qoi.hpp"

namespace para {

namespace {

// Common material (docs/problems.md; paper Sec. V).
constexpr double kYoungs = 0.207e9;      // E (Pa)
constexpr double kPoisson = 0.3;         // ν
constexpr double kThickness = 3.048e-5;  // h (m)
constexpr double kDensity = 309.3;       // fabric and cable (kg/m³)
constexpr double kCableArea = 9.29e-6;   // A_c (m²): EA = 1923 N
constexpr double kAirDensity = 1.222;    // kg/m³
constexpr double kG = 9.81;              // m/s², along −z

constexpr double kSide = 1.2;  // side of each of the five squares (m), docs/problems.md A
constexpr double kHalf = 0.5 * kSide;
constexpr double kPi = std::numbers::pi;

// The fold of each arm: kFoldRows element rows bent into a polygonal half tube, each row a flat
// strip moved rigidly (creases on element edges), so the folded state is exactly strain-free.
// Two rows (creases of 45°, 90°, 45°) make a rounder fold than one vertical row (two 90° creases).
constexpr int kFoldRows = 2;
// Initial (straight) length of every line as a fraction of its cut length: slack from the
// start, as docs/problems.md asks, yet close to taut, so the lines take load soon after the opening.
constexpr double kLineFraction = 0.95;
// Round line diameter from the cable area, d = √(4A/π) = 3.44 mm.
const double kLineDiameter = std::sqrt(4 * kCableArea / kPi);

/// Resolved parameters of the problem.
struct Options {
  double mesh_size = 0;
  bool smoke = false;
  double eta = 0, eta_final = 0, eta_hold = 0, eta_ramp = 0, lambda = 0;
  double pressure = 0;
  double payload_mass = 0, payload_drag_area = 0, cable_drag_coefficient = 0, tape_width = 0;
  double suspension_line_length = 0, control_line_length = 0;
  int line_segments = 0;
  double control_extension = 0, control_start = 0, control_duration = 0;
  double initial_speed = 0, fold_gap = 0;
  MembraneLawChoice membrane_law;
};

/// Generated model data: the scene (reference = flat cut pattern) and the folded initial positions.
struct Layout {
  Scene scene;
  std::vector<Vec3> folded;
  int apex = 0, payload = 0;
};

/// Line nodes for one configuration: the payload P and the confluences C_k, placed so that every
/// line is straight at kLineFraction of its cut length or shorter. C_k lies on the ray from P
/// towards the midpoint of arm k's two outer corners, at kLineFraction · L_c from P; P lies on
/// the vertical through the mean of the corners, as high as the longest suspension line allows.
struct LinePlacement {
  Vec3 payload;
  std::array<Vec3, 4> confluence;
};

LinePlacement place_lines(const std::array<std::array<Vec3, 2>, 4>& corners, double Ls, double Lc) {
  Vec3 centre = Vec3::Zero();
  double z_low = std::numeric_limits<double>::infinity();
  for (const auto& arm : corners)
    for (const Vec3& c : arm) centre += c / 8, z_low = std::min(z_low, c.z());
  auto place = [&](double depth) {
    LinePlacement p;
    p.payload = Vec3(centre.x(), centre.y(), z_low - depth);
    for (int k = 0; k < 4; ++k) {
      const Vec3 mid = 0.5 * (corners[k][0] + corners[k][1]);
      p.confluence[k] = p.payload + kLineFraction * Lc * (mid - p.payload).normalized();
    }
    return p;
  };
  auto longest = [&](const LinePlacement& p) {
    double l = 0;
    for (int k = 0; k < 4; ++k)
      for (const Vec3& c : corners[k]) l = std::max(l, (c - p.confluence[k]).norm());
    return l;
  };
  if (!(longest(place(0.0)) < kLineFraction * Ls))
    throw InputError("problem 'cross': suspension_line_length (" + format_param(Ls) +
                     " m) is too short to reach from the canopy corners to the confluences");
  // The longest suspension line grows with the depth of P: bisect for kLineFraction · L_s.
  double lo = 0, hi = Ls + Lc;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (longest(place(mid)) < kLineFraction * Ls ? lo : hi) = mid;
  }
  return place(lo);
}

Layout build_layout(const Options& o) {
  Layout L;
  Scene& s = L.scene;
  s.membrane_properties.push_back({"fabric", kYoungs, kPoisson, kThickness, kDensity, nullptr});
  apply_membrane_law(o.membrane_law, s);
  // Edge tapes and lines: same cable (paper Sec. V); drag on both (docs/formulation.md §5).
  const double EA = kYoungs * kCableArea, rhoA = kDensity * kCableArea;
  s.cable_properties.push_back({"tape", EA, rhoA, o.tape_width, o.cable_drag_coefficient});
  s.cable_properties.push_back({"line", EA, rhoA, kLineDiameter, o.cable_drag_coefficient});

  // Centre square: n × n cells, n even so that the apex (node A) is a node.
  const int n = 2 * std::max(1, static_cast<int>(std::lround(kHalf / o.mesh_size)));
  const double d = kSide / n;
  auto centre_node = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) s.nodes.emplace_back(-kHalf + i * d, -kHalf + j * d, 0.0);
  L.folded = s.nodes;
  L.apex = centre_node(n / 2, n / 2);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      s.membranes.push_back(
          {{centre_node(i, j), centre_node(i + 1, j), centre_node(i + 1, j + 1), centre_node(i, j + 1)}, 0});

  auto tape = [&](int p, int q) { s.cables.push_back({{p, q}, 0, (s.nodes[q] - s.nodes[p]).norm(), -1}); };
  const Vec3 up(0, 0, 1);
  std::array<std::array<int, 2>, 4> corner_nodes{};
  for (int k = 0; k < 4; ++k) {
    // Arm k points along e (+x, +y, −x, −y: counter-clockwise); f = ẑ × e runs along its shared
    // edge, so (e, f, ẑ) is right-handed and the cells below are counter-clockwise about +z like
    // the centre's: one normal for the whole open canopy, the pressure direction.
    const double angle = k * 0.5 * kPi;
    const Vec3 e(std::round(std::cos(angle)), std::round(std::sin(angle)), 0.0), f = up.cross(e);
    // Fold (docs/problems.md A): the arm turned 180° about the shared edge (s = 0) to lie under the
    // centre square, on its inner (line, pressure) side, at depth D = (k + 1) · fold_gap. The
    // turn is a polygonal half tube of diameter D inscribed in a circle of radius R = D/2: each
    // fold row is a chord of width w = D sin(π / (2 kFoldRows)).
    const double D = (k + 1) * o.fold_gap, R = 0.5 * D;
    const double w = D * std::sin(0.5 * kPi / kFoldRows), fold_length = kFoldRows * w;
    const int m = std::max(1, static_cast<int>(std::lround((kSide - fold_length) / o.mesh_size)));
    std::vector<double> srow;
    for (int r = 0; r <= kFoldRows; ++r) srow.push_back(r * w);
    for (int r = 1; r <= m; ++r) srow.push_back(fold_length + r * (kSide - fold_length) / m);
    const int rows = static_cast<int>(srow.size()) - 1;
    std::vector<std::vector<int>> id(rows + 1, std::vector<int>(n + 1));
    for (int j = 0; j <= n; ++j) {
      const double t = -kHalf + j * d;
      const Vec3 edge = kHalf * e + t * f;  // on the shared edge: a node of the centre square
      id[0][j] = centre_node(static_cast<int>(std::lround((edge.x() + kHalf) / d)),
                             static_cast<int>(std::lround((edge.y() + kHalf) / d)));
      for (int r = 1; r <= rows; ++r) {
        id[r][j] = static_cast<int>(s.nodes.size());
        s.nodes.push_back(edge + srow[r] * e);
        if (r <= kFoldRows) {
          const double th = r * kPi / kFoldRows;
          L.folded.push_back(edge + R * std::sin(th) * e - R * (1 - std::cos(th)) * up);
        } else {
          L.folded.push_back(edge - (srow[r] - fold_length) * e - D * up);
        }
      }
    }
    for (int r = 0; r < rows; ++r)
      for (int j = 0; j < n; ++j)
        s.membranes.push_back({{id[r][j], id[r + 1][j], id[r + 1][j + 1], id[r][j + 1]}, 0});
    // Tapes along the arm's three free edges (the centre square has none).
    for (int r = 0; r < rows; ++r) tape(id[r][0], id[r + 1][0]), tape(id[r][n], id[r + 1][n]);
    for (int j = 0; j < n; ++j) tape(id[rows][j], id[rows][j + 1]);
    corner_nodes[k] = {id[rows][0], id[rows][n]};
  }

  // Lines: two suspension lines per arm (outer corners → the arm's confluence), one control line
  // per arm (confluence → payload), each split into elements of about L_s / line_segments so they
  // sag and drape (slack at the start) and take normal drag along their length.
  std::array<std::array<Vec3, 2>, 4> ref_corners, fold_corners;
  for (int k = 0; k < 4; ++k)
    for (int c = 0; c < 2; ++c)
      ref_corners[k][c] = s.nodes[corner_nodes[k][c]], fold_corners[k][c] = L.folded[corner_nodes[k][c]];
  const double Ls = o.suspension_line_length, Lc = o.control_line_length;
  const LinePlacement ref = place_lines(ref_corners, Ls, Lc), fold = place_lines(fold_corners, Ls, Lc);
  const int ns = o.line_segments;
  const int nc = std::max(1, static_cast<int>(std::ceil(Lc / (Ls / ns) - 1e-9)));
  auto add_node = [&](const Vec3& y, const Vec3& x) {
    s.nodes.push_back(y);
    L.folded.push_back(x);
    return static_cast<int>(s.nodes.size()) - 1;
  };
  L.payload = add_node(ref.payload, fold.payload);
  std::array<int, 4> confluence{};
  for (int k = 0; k < 4; ++k) confluence[k] = add_node(ref.confluence[k], fold.confluence[k]);
  // A straight chain of `segments` cable elements (cut L0/segments each) from node p to node q.
  auto line = [&](int p, int q, int segments, double L0, int schedule) {
    int prev = p;
    for (int i = 1; i <= segments; ++i) {
      const double a = static_cast<double>(i) / segments;
      const int next = i < segments ? add_node((1 - a) * s.nodes[p] + a * s.nodes[q],
                                               (1 - a) * L.folded[p] + a * L.folded[q])
                                    : q;
      s.cables.push_back({{prev, next}, 1, L0 / segments, schedule});
      prev = next;
    }
  };
  const int n_tapes = static_cast<int>(s.cables.size());
  for (int k = 0; k < 4; ++k)
    for (int c = 0; c < 2; ++c) line(corner_nodes[k][c], confluence[k], ns, Ls, -1);
  const int n_before_control = static_cast<int>(s.cables.size());
  // Box pattern (docs/problems.md A): from control_start, arm k's control line is lengthened by
  // control_extension over control_duration, then retracted over control_duration; one arm after
  // the other (+x, +y, −x, −y). L0(t) = L_c · s_k(t) on every element of that control line.
  for (int k = 0; k < 4; ++k) {
    const double t0 = o.control_start + 2 * k * o.control_duration, T = o.control_duration;
    s.schedules.emplace_back(std::vector<double>{t0, t0 + T, t0 + 2 * T},
                             std::vector<double>{1.0, 1.0 + o.control_extension / Lc, 1.0},
                             "control line " + std::to_string(k + 1));
    line(confluence[k], L.payload, nc, Lc, k);
  }
  // Named cable groups for the run file: edge tapes, suspension lines, control lines.
  auto group = [&](const char* name, int first, int last, bool is_line) {
    CableGroup g{name, {}, is_line};
    for (int e = first; e < last; ++e) g.cables.push_back(e);
    s.cable_groups.push_back(std::move(g));
  };
  group("tapes", 0, n_tapes, false);
  group("suspension_lines", n_tapes, n_before_control, true);
  group("control_lines", n_before_control, static_cast<int>(s.cables.size()), true);
  s.point_masses.push_back({L.payload, o.payload_mass, o.payload_drag_area});

  PressureGroup g;
  g.name = "canopy";
  for (int e = 0; e < static_cast<int>(s.membranes.size()); ++e) g.membranes.push_back(e);
  g.pressure = o.pressure;
  s.pressure_groups.push_back(std::move(g));
  s.gravity = Vec3(0, 0, -kG);
  s.air.density = kAirDensity;
  // η(t): eta up to eta_hold, then linearly to eta_final over eta_ramp (docs/formulation.md §6).
  if (o.eta_hold > 0)
    s.damping.eta =
        TimeFunction({0.0, o.eta_hold, o.eta_hold + o.eta_ramp}, {o.eta, o.eta, o.eta_final}, "eta(t)");
  else
    s.damping.eta = TimeFunction({0.0, o.eta_ramp}, {o.eta, o.eta_final}, "eta(t)");
  s.damping.lambda = o.lambda;
  return L;
}

class CrossProblem final : public Problem {
 public:
  explicit CrossProblem(const ResolvedParams& p) : params_(p.as_param_set()) {
    o_.smoke = p.boolean("smoke");
    o_.mesh_size = p.real("mesh_size");  // the smoke variant's 0.3 m unless given (derived default)
    o_.eta = p.real("eta");
    o_.eta_final = p.real("eta_final");
    o_.eta_hold = p.real("eta_hold");
    o_.eta_ramp = p.real("eta_ramp");
    o_.lambda = p.real("lambda");
    o_.membrane_law = membrane_law_choice(p);
    o_.pressure = p.real("pressure");
    o_.payload_mass = p.real("payload_mass");
    o_.payload_drag_area = p.real("payload_drag_area");
    o_.cable_drag_coefficient = p.real("cable_drag_coefficient");
    o_.tape_width = p.real("tape_width");
    o_.suspension_line_length = p.real("suspension_line_length");
    o_.control_line_length = p.real("control_line_length");
    o_.line_segments = p.integer("line_segments");
    o_.control_extension = p.real("control_extension");
    o_.control_start = p.real("control_start");
    o_.control_duration = p.real("control_duration");
    o_.initial_speed = p.real("initial_speed");
    o_.fold_gap = p.real("fold_gap");
    layout_ = build_layout(o_);
    params_["mesh_size"] = format_param(o_.mesh_size);
  }

  std::string_view name() const override { return "cross"; }
  std::unique_ptr<Model> make_model() const override {
    return std::make_unique<StructuralModel>(layout_.scene);
  }

  State initial_state(const Model& model) const override {
    const auto& m = dynamic_cast<const StructuralModel&>(model);
    Eigen::Matrix3Xd D(3, m.n_nodes()), V(3, m.n_nodes());
    for (int N = 0; N < m.n_nodes(); ++N) {
      D.col(N) = layout_.folded[N] - layout_.scene.nodes[N];
      V.col(N) = Vec3(0, 0, -o_.initial_speed);
    }
    State s;
    s.t = 0;
    m.dofs().gather(D, s.u);
    m.dofs().gather(V, s.v);
    return s;
  }

  TimeSpan time_span() const override {
    TimeSpan span;
    if (o_.smoke) {
      span.t_end = kSmokeEnd;
      span.dt = kDt;
      span.output_every = 0.05;
      span.snapshot_times = {0.0, 0.5, 1.0, 2.0};
      return span;
    }
    // End: the fourth control operation over (100 s by default).
    span.t_end = o_.control_start + 8 * o_.control_duration;
    span.dt = kDt;
    span.output_every = 0.1;
    // Fig. 2: initial and three opening configurations; Fig. 5: the first control operation at
    // its largest extension (and half way there).
    span.snapshot_times = {0.0,
                           0.3,
                           0.5,
                           0.7,
                           o_.control_start + 0.5 * o_.control_duration,
                           o_.control_start + o_.control_duration};
    span.snapshot_every = 10;  // and one per second (outputs every 0.1 s) for the animation
    return span;
  }

  std::vector<Probe> probes() const override {
    return {{"payload", layout_.payload}, {"node_A", layout_.apex}};
  }
  std::unique_ptr<QoiTracker> make_qoi_tracker(const Model& model) const override {
    return make_cross_qoi(model, layout_.payload);
  }

  IntegratorChoice default_integrator() const override {
    return {"generalized_alpha", {{"rho_inf", "0"}, {"predictor", "velocity"}}, kWhyIntegrator};
  }

  ParamSet describe() const override {
    ParamSet d = params_;
    d["problem"] = "cross";
    return d;
  }

  static constexpr double kSmokeMeshSize = 0.3;
  static constexpr double kSmokeEnd = 2.0;
  static constexpr double kDt = 0.05;
  // Smoke variant, 2 s (opening), SVK fabric: Newmark gamma = 0.5 and 0.6 and generalized-alpha rho_inf = 0.5
  // cut the step thousands of times and end with node speeds of 15 to 2000 m/s (energy error 2 to
  // 3) or not within 300 s; rho_inf = 0 takes about 90 steps, energy error 0.05; Newmark gamma = 0.9
  // and rho_inf = 0.2 also run, with 3 to 4 times that error.
  static constexpr const char* kWhyIntegrator =
      "generalized-alpha with rho_inf = 0 (second order, high frequencies annihilated): with the "
      "default tension-field fabric Newmark gamma >= 0.6 and rho_inf <= 0.5 also open the canopy, but "
      "rho_inf = 0.25 and 0.5 overshoot the peak line tension 2 to 5 times and gamma = 0.6 costs 1.8 "
      "times the Newton iterations; with St Venant-Kirchhoff fabric, which wrinkles at the mesh scale "
      "where it is compressed, only the strongly damped gamma = 1 and rho_inf <= 0.25 open it, slowly "
      "(docs/studies.md, wrinkling study); "
      "Newton starts from u_n + dt v_n (predictor = velocity): over the full 100 s run it takes a "
      "quarter of the iterations of u_n (7 234 against 30 699: the descending canopy moves 0.3 m a step) "
      "and the constant-acceleration guess, thrown off by the opening's pressure impulse, 3 times "
      "those of u_n in the opening; u_n is cheaper only in the first 2 s (docs/integrators.md 2.9)";

 private:
  ParamSet params_;
  Options o_;
  Layout layout_;
};

}  // namespace

void register_cross_problem(Registry<Problem>& r) {
  using S = ParamSpec;
  r.add(
      "cross",
      with_membrane_law(
          {
              S::boolean("smoke", false,
                         "coarse (mesh_size 0.3 unless given), short (2 s) variant for tests"),
              S::real("mesh_size", 0.1, 0.01, 0.6,
                      "element size (m); cells per square side = 2 round(0.6/mesh_size)")
                  .derived_default(
                      [](const ResolvedParams& r) {
                        return r.boolean("smoke") ? CrossProblem::kSmokeMeshSize : 0.1;
                      },
                      "0.3 if smoke, else 0.1"),
              S::real("eta", 300.0, 0, 1e5,
                      "peak of the mass-proportional damping eta(t), while opening (1/s)"),
              S::real("eta_final", 0.0, 0, 1e5, "eta after the ramp (1/s)"),
              S::real("eta_hold", 1.0, 0, 1e4, "time eta(t) stays at its peak (s)"),
              S::real("eta_ramp", 2.0, 0, 1e4, "duration of the linear ramp of eta(t) to eta_final (s)")
                  .open_min(),
              S::real("lambda", 0.0, 0, 1, "stiffness-proportional damping (s)"),
              S::real("pressure", 24.3, 0, 1e4, "constant net canopy pressure (Pa)").open_min(),
              S::real("payload_mass", 10.0, 0, 1e4, "payload point mass (kg)").open_min(),
              S::real("payload_drag_area", 0.2, 0, 100, "payload drag area C_D S (m^2)"),
              S::real("cable_drag_coefficient", 1.0, 0, 10,
                      "normal-flow drag coefficient of lines and tapes"),
              S::real("tape_width", 0.025, 0, 1, "width of the edge tapes, their drag diameter (m)"),
              S::real("suspension_line_length", 3.6, 0, 100, "cut length of each suspension line (m)")
                  .open_min(),
              S::real("control_line_length", 0.6, 0, 100, "cut length of each control line (m)").open_min(),
              S::integer("line_segments", 8, 1, 1000, "cable elements per suspension line"),
              S::real("control_extension", 0.3, 0, 10, "lengthening of a control line in its operation (m)"),
              S::real("control_start", 20.0, 0, 1e4, "start of the first control operation (s)"),
              S::real("control_duration", 10.0, 0, 1e4,
                      "time to lengthen, then to retract, a control line (s)")
                  .open_min(),
              S::real("initial_speed", 0.0, 0, 100,
                      "initial descent speed of every node (m/s); eta(t) damps it"),
              S::real("fold_gap", 0.02, 0, 0.1,
                      "gap between folded layers (m); arm k is k gaps below the centre")
                  .open_min(),
          },
          // The tension-field fabric: the canopy opens with less numerical damping
          // and in half the CPU time of St Venant–Kirchhoff fabric (docs/studies.md).
          "tension_field"),
      [](const ResolvedParams& p) { return std::make_unique<CrossProblem>(p); },
      "cross canopy (docs/problems.md A): opening from the folded state, descent, box-pattern control");
}

}  // namespace para
