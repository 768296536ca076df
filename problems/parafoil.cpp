#include "parafoil.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "membrane_law.hpp"
#include "para/fe/structural_model.hpp"
#include "para/status.hpp"
#include "parachute_qoi.hpp"

// Half model of a ram-air parafoil (docs/problems.md B, paper Sec. V.B). Coordinates: x forward (flight
// direction), y span (the symmetry plane is y = 0), z up. The reference configuration is the cut
// pattern: the ribs are the airfoil, the skins follow them, the span is flat (no arc); u0 = 0.
//
// Why the wing glides. The pressures are prescribed and constant in time (paper), so their resultant
// F_p is fixed in the wing. The line fan hangs from the confluence C, a pin; the payload hangs below
// it on the riser. In a steady state F_p + W + D = 0 (W weight, D drag of lines and payload along −v):
// the velocity points along F_p + W, forward and down when F_p leans forward and |F_p| < W. The
// moment of F_p about C does not depend on the attitude (F_p turns with the wing), so the rigging
// sets it: its line of action passes a distance e (pitch_arm) ahead of C, and that forward-pitching
// moment is balanced only by the drag of the lines (about half of D, acting about H/2 above C):
//   |F_p| e ≈ ½ D_lines H.
// The rigid-section design (design_confluence) is only the starting point of the rigging: the
// inflated membrane wing (arc, billowed cells) flies steeper.
//
// Why these defaults (all measured; the start is sensitive, so they are stated, not hidden):
//  - Δt = 0.005 s. On the smoke run Δt = 0.01, 0.005, 0.0025, 0.001 s give ledger energy errors
//    1.04, 0.24, 0.15, 0.064 and the last three the same final velocities; at 0.01 s the steps are
//    cut 42 times and the full run ends in another state altogether (a forward glide that at
//    0.005 and 0.0025 s is a backward loop and a backward drift). 0.005 s is also faster than
//    0.01 s (fewer cuts, 2 Newton iterations a step instead of 14 during the inflation).
//  - start_arm = 0.3 m: at rest nothing but the damping resists a pitching moment (the pitch is
//    neutral: in the falling frame the effective gravity −F_p/M turns with the wing), so the
//    rigging during the inflation must put the inflated wing's resultant close to C. Measured
//    (Δt = 0.005 s, first 8 s): start_arm 0.2 m and less loop backwards, 0.5 m forwards; 0.25,
//    0.3 and 0.35 m swing (−14° to +67° of the leading edge from above the payload) but do not loop.
//  - pitch_arm = 0.8 m: the rigging angle at the quarter chord is then 7.8° (docs/problems.md: 6–8°);
//    0.6 m and 1.0 m give glide ratios 1.29 and 1.88 (measured), 0.8 m gives 1.72.
// Measured on the default run: steady from ~25 s at 13.6 m/s forward, 7.9 m/s down; the flare
// slows it to 9.8 m/s forward.

namespace para {

namespace {

// Common material (paper Sec. V, docs/problems.md).
constexpr double kE = 0.207e9, kNu = 0.3, kThickness = 3.048e-5, kDensity = 309.3;
constexpr double kCableArea = 9.29e-6, kAirDensity = 1.222, kG = 9.81;
// Planform (docs/problems.md B): full span 7.2 m, chord 2 m, 12 cells; the half model has 6 cells, 7 ribs.
constexpr double kChord = 2.0, kHalfSpan = 3.6;
constexpr int kCells = 6;
// Suspension-line rows (chord fractions). The bottom skin starts at the first row: the open inlet is
// the lower nose, from the leading edge to 5 % chord.
constexpr double kRows[4] = {0.05, 0.30, 0.55, 0.80};
constexpr double kInlet = kRows[0];
constexpr double kDeg = std::numbers::pi / 180;

/// NACA 2415-like section (NACA 4-digit camber m = 2 %, p = 40 %; thickness 15 %, closed trailing edge
/// coefficient −0.1036), the thickness added vertically to the camber line so that upper and lower
/// surfaces share chord stations. ξ ∈ [0, 1] is the chord fraction from the leading edge.
struct Airfoil {
  double m = 0.02, p = 0.4, t = 0.15;
  double camber(double xi) const {
    return xi < p ? m / (p * p) * (2 * p * xi - xi * xi)
                  : m / ((1 - p) * (1 - p)) * (1 - 2 * p + 2 * p * xi - xi * xi);
  }
  double half_thickness(double xi) const {
    return 5 * t *
           (0.2969 * std::sqrt(xi) - 0.1260 * xi - 0.3516 * xi * xi + 0.2843 * xi * xi * xi -
            0.1036 * xi * xi * xi * xi);
  }
  /// Foil-frame points (x, z) in metres: leading edge at the origin, trailing edge at x = −c.
  double x(double xi) const { return -xi * kChord; }
  double upper(double xi) const { return kChord * (camber(xi) + half_thickness(xi)); }
  double lower(double xi) const { return kChord * (camber(xi) - half_thickness(xi)); }
};

struct Config {
  double mesh_size = 0.1;
  bool smoke = false;
  MembraneLawChoice membrane_law;
  double eta = 0, eta_end = 0, eta_ramp = 0, lambda = 0;
  double payload_mass = 0, payload_drag_area = 0;
  double glide_speed = 0, cp_internal = 0, cp_top_le = 0, cp_top_te = 0, cp_bottom = 0, cp_side = 0;
  double line_length = 0, pitch_arm = 0, start_arm = 0, riser_length = 0, riser_stiffness = 0, line_drag = 0;
  int line_segments = 0;
  double trim_start = 0, trim_end = 0, initial_speed = 0, initial_glide_ratio = 0;
  double initial_slack = 0, brake_slack = 0, brake_pull = 0, flare_start = 0, flare_duration = 0;
  double t_end = 0, dt = 0, output_every = 0;
};

/// The resultant of the design pressures on the rigid section, per metre of span (foil frame), and
/// where the confluence goes (see design_confluence).
struct Design {
  double q = 0;                   ///< dynamic pressure ½ ρ V² (Pa)
  double fx = 0, fz = 0;          ///< resultant per span (N/m), foil frame
  double moment_le = 0;           ///< its moment about the leading edge, τ_y = z F_x − x F_z (N)
  double arc_factor = 0;          ///< κ = mean cos φ over the span of the arc about C
  double cx = 0, cz = 0;          ///< confluence C, foil frame (m)
  double lift = 0;                ///< |F_p| of the half wing, arc included (N)
  double rigging_angle = 0;       ///< chord vs the normal to C → centre of pressure (deg)
  double rigging_quarter = 0;     ///< chord vs the normal to C → quarter chord (deg)
  double centre_of_pressure = 0;  ///< chord fraction where the resultant crosses the chord line
};

/// Top-skin external pressure coefficient, linear in chord fraction.
double cp_top(const Config& c, double xi) {
  return c.cp_top_le + (c.cp_top_te - c.cp_top_le) * xi;
}

/// Net (internal − external) pressures, positive outward: p = q (Cp_in − Cp_ext).
double p_top(const Config& c, double q, double xi) {
  return q * (c.cp_internal - cp_top(c, xi));
}
double p_bottom(const Config& c, double q) {
  return q * (c.cp_internal - c.cp_bottom);
}
double p_side(const Config& c, double q) {
  return q * (c.cp_internal - c.cp_side);
}

/// Places the confluence from the pressure resultant on the rigid section (the inflated shape differs
/// little from it): C at distance H (line_length) from the centre of pressure, on the side of the
/// resultant's line of action that makes the moment of the half wing's resultant about C equal to
/// |F_p| e (e = pitch_arm, forward pitching). With the wing arc a circle about C (all lines of a row
/// equally long), a strip at arc angle φ = y / H keeps F_x and turns F_z and the moment arm r_z by
/// cos φ, so the lift and the moment both carry κ = sin(b/H) / (b/H).
Design design_confluence(const Config& c, const Airfoil& foil, double pitch_arm) {
  Design d;
  d.q = 0.5 * kAirDensity * c.glide_speed * c.glide_speed;
  const int n = 4000;
  auto add_surface = [&](double xi0, bool top) {
    const double s = top ? 1.0 : -1.0;  // outward normal up (top) or down (bottom)
    for (int k = 0; k < n; ++k) {
      const double a = xi0 + (1 - xi0) * k / n, b = xi0 + (1 - xi0) * (k + 1) / n, mid = 0.5 * (a + b);
      const double xa = foil.x(a), xb = foil.x(b);
      const double za = top ? foil.upper(a) : foil.lower(a), zb = top ? foil.upper(b) : foil.lower(b);
      const double p = top ? p_top(c, d.q, mid) : p_bottom(c, d.q);
      // Going aft (dx < 0): (dz, −dx) is the upward normal times the segment length.
      const double fx = s * p * (zb - za), fz = -s * p * (xb - xa);
      d.fx += fx, d.fz += fz;
      d.moment_le += 0.5 * (za + zb) * fx - 0.5 * (xa + xb) * fz;
    }
  };
  add_surface(0.0, true);
  add_surface(kInlet, false);
  const double b = kHalfSpan, H = c.line_length;
  d.arc_factor = std::sin(b / H) / (b / H);
  const double fx3 = d.fx * b, fz3 = d.fz * b * d.arc_factor;
  d.lift = std::hypot(fx3, fz3);
  // τ_C = κ b (M_LE − (C_z F_x − C_x F_z)) = e |F_p|, solved for C_x at a given C_z; C_z then from
  // |C − CP| = H (CP on the chord line, z = 0). A few fixed-point passes converge (e ≪ H).
  const double x_cp = -d.moment_le / d.fz;
  d.centre_of_pressure = -x_cp / kChord;
  double cz = -H, cx = x_cp;
  for (int it = 0; it < 50; ++it) {
    cx = (pitch_arm * d.lift / (b * d.arc_factor) - d.moment_le + cz * d.fx) / d.fz;
    cz = -std::sqrt(std::max(H * H - (cx - x_cp) * (cx - x_cp), 0.25 * H * H));
  }
  d.cx = cx, d.cz = cz;
  d.rigging_angle = std::atan2(cx - x_cp, -cz) / kDeg;
  d.rigging_quarter = std::atan2(cx - foil.x(0.25), -cz) / kDeg;
  return d;
}

/// Chord stations ξ_i: the breakpoints {0, rows..., 1} are stations (lines attach at nodes, the
/// inlet ends at one); between them the upper-surface arc length is divided into equal parts of
/// about mesh_size, which clusters stations round the nose.
std::vector<double> chord_stations(const Airfoil& foil, double h) {
  const double breaks[6] = {0.0, kRows[0], kRows[1], kRows[2], kRows[3], 1.0};
  std::vector<double> xi{0.0};
  const int fine = 400;
  for (int z = 0; z < 5; ++z) {
    std::vector<double> s(fine + 1, 0.0), x(fine + 1);
    for (int k = 0; k <= fine; ++k) {
      x[k] = breaks[z] + (breaks[z + 1] - breaks[z]) * k / fine;
      if (k > 0)
        s[k] =
            s[k - 1] + std::hypot(foil.x(x[k]) - foil.x(x[k - 1]), foil.upper(x[k]) - foil.upper(x[k - 1]));
    }
    const int parts = std::max(1, static_cast<int>(std::lround(s[fine] / h)));
    for (int j = 1; j < parts; ++j) {
      const double target = s[fine] * j / parts;
      const auto it = std::lower_bound(s.begin(), s.end(), target);
      const auto k = static_cast<std::size_t>(it - s.begin());
      const double w = (target - s[k - 1]) / (s[k] - s[k - 1]);
      xi.push_back(x[k - 1] + w * (x[k] - x[k - 1]));
    }
    xi.push_back(breaks[z + 1]);
  }
  return xi;
}

/// Everything the problem builds: the scene and the indices the probes and tests need.
struct Layout {
  Scene scene;
  Design start, design;  ///< rigging at the start (e = start_arm) and for the glide (e = pitch_arm)
  int node_a = 0, payload = 0, confluence = 0;
  int n_ribs = kCells + 1, n_lines = 0, n_brakes = 0;
  std::vector<int> line_cables;     ///< first cable element of each suspension line, then of each brake
  std::vector<double> line_length;  ///< cut length of each line (suspension lines, then brakes), m
  double brake_factor = 1;          ///< cut-length factor of the brake lines after the flare
};

/// Adds a membrane with its nodes ordered counter-clockwise about `normal` (the pressure direction).
int add_membrane(Scene& s, std::vector<int> nodes, int property, const Vec3& normal) {
  const auto& X = s.nodes;
  const Vec3 n = nodes.size() == 3 ? Vec3((X[nodes[1]] - X[nodes[0]]).cross(X[nodes[2]] - X[nodes[0]]))
                                   : Vec3((X[nodes[2]] - X[nodes[0]]).cross(X[nodes[3]] - X[nodes[1]]));
  if (n.dot(normal) < 0) std::reverse(nodes.begin() + 1, nodes.end());
  s.membranes.push_back({std::move(nodes), property});
  return static_cast<int>(s.membranes.size()) - 1;
}

Layout build(const Config& c) {
  const Airfoil foil;
  Layout L;
  L.start = design_confluence(c, foil, c.start_arm);
  L.design = design_confluence(c, foil, c.pitch_arm);
  const Design& d = L.start;
  Scene& s = L.scene;
  // Properties. The symmetry rib and the lines in the plane y = 0 belong half to each half model:
  // half thickness, half EA, half mass and half drag (diameter) there.
  const double EA = kE * kCableArea, rhoA = kDensity * kCableArea;
  const double diameter = std::sqrt(4 * kCableArea / std::numbers::pi);  // 3.44 mm
  s.membrane_properties.push_back({"fabric", kE, kNu, kThickness, kDensity, nullptr});
  s.membrane_properties.push_back({"symmetry_rib", kE, kNu, 0.5 * kThickness, kDensity, nullptr});
  apply_membrane_law(c.membrane_law, s);
  s.cable_properties.push_back({"line", EA, rhoA, diameter, c.line_drag});
  s.cable_properties.push_back({"symmetry_line", 0.5 * EA, 0.5 * rhoA, 0.5 * diameter, c.line_drag});
  // The riser carries the whole half payload (~400 N): a webbing strap, not a line (stated EA).
  s.cable_properties.push_back({"riser", c.riser_stiffness, 10 * rhoA, 0.0, 0.0});

  const std::vector<double> xi = chord_stations(foil, c.mesh_size);
  const int N = static_cast<int>(xi.size()) - 1;  // trailing edge station
  auto station = [&](double v) {
    return static_cast<int>(
        std::min_element(xi.begin(), xi.end(),
                         [v](double a, double b) { return std::abs(a - v) < std::abs(b - v); }) -
        xi.begin());
  };
  const int i_in = station(kInlet);
  const int per_cell = std::max(1, static_cast<int>(std::lround(kHalfSpan / kCells / c.mesh_size)));
  const int K = kCells * per_cell;
  auto y_of = [&](int k) { return kHalfSpan * k / K; };
  auto add_node = [&](const Vec3& x) {
    s.nodes.push_back(x);
    return static_cast<int>(s.nodes.size()) - 1;
  };
  // Skins: top T(i, k) for every station, bottom B(i, k) from the inlet to the trailing edge, where
  // it is the top node (closed trailing edge).
  std::vector<std::vector<int>> T(N + 1, std::vector<int>(K + 1)), B(N + 1, std::vector<int>(K + 1, -1));
  for (int i = 0; i <= N; ++i)
    for (int k = 0; k <= K; ++k) {
      T[i][k] = add_node({foil.x(xi[i]), y_of(k), foil.upper(xi[i])});
      if (i == N) B[i][k] = T[i][k];
    }
  for (int i = i_in; i < N; ++i)
    for (int k = 0; k <= K; ++k) B[i][k] = add_node({foil.x(xi[i]), y_of(k), foil.lower(xi[i])});
  L.node_a = T[0][0];

  PressureGroup bottom{"bottom", {}, p_bottom(c, d.q), TimeFunction(1.0)};
  for (int i = 0; i < N; ++i) {
    PressureGroup top{
        "top_" + std::to_string(i), {}, p_top(c, d.q, 0.5 * (xi[i] + xi[i + 1])), TimeFunction(1.0)};
    for (int k = 0; k < K; ++k) {
      top.membranes.push_back(
          add_membrane(s, {T[i][k], T[i + 1][k], T[i + 1][k + 1], T[i][k + 1]}, 0, Vec3::UnitZ()));
      if (i >= i_in)
        bottom.membranes.push_back(
            add_membrane(s, {B[i][k], B[i + 1][k], B[i + 1][k + 1], B[i][k + 1]}, 0, -Vec3::UnitZ()));
    }
    s.pressure_groups.push_back(std::move(top));
  }
  s.pressure_groups.push_back(std::move(bottom));

  // Ribs: columns of nodes at each station from the lower boundary (bottom skin, or the straight
  // free edge of the inlet from the leading edge to the bottom lip) to the top skin, about mesh_size
  // apart; neighbouring columns are zipped into triangles.
  PressureGroup side{"side", {}, p_side(c, d.q), TimeFunction(1.0)};
  for (int j = 0; j <= kCells; ++j) {
    const int k = j * per_cell;
    const double y = y_of(k);
    std::vector<std::vector<int>> col(N + 1);
    for (int i = 0; i <= N; ++i) {
      if (i == 0 || i == N) {
        col[i] = {T[i][k]};
        continue;
      }
      const double zt = foil.upper(xi[i]);
      int bottom_node = B[i][k];
      double zb = 0;
      if (bottom_node >= 0) {
        zb = foil.lower(xi[i]);
      } else {
        zb = foil.lower(kInlet) * xi[i] / kInlet;
        bottom_node = add_node({foil.x(xi[i]), y, zb});
      }
      const int m = std::max(1, static_cast<int>(std::lround((zt - zb) / c.mesh_size)));
      col[i].push_back(bottom_node);
      for (int r = 1; r < m; ++r) col[i].push_back(add_node({foil.x(xi[i]), y, zb + (zt - zb) * r / m}));
      col[i].push_back(T[i][k]);
    }
    const int prop = j == 0 ? 1 : 0;
    for (int i = 0; i < N; ++i) {
      const auto &A = col[i], &Bc = col[i + 1];
      const int na = static_cast<int>(A.size()) - 1, nb = static_cast<int>(Bc.size()) - 1;
      int a = 0, b = 0;
      while (a < na || b < nb) {
        int e = 0;
        if (b == nb || (a < na && (a + 1.0) / na <= (b + 1.0) / nb)) {
          e = add_membrane(s, {A[a], A[a + 1], Bc[b]}, prop, Vec3::UnitY());
          ++a;
        } else {
          e = add_membrane(s, {A[a], Bc[b], Bc[b + 1]}, prop, Vec3::UnitY());
          ++b;
        }
        if (j == kCells) side.membranes.push_back(e);
      }
    }
  }
  s.pressure_groups.push_back(std::move(side));

  // Reinforcing tapes (cables cut at the node distance) along the free spanwise edges, the top skin's
  // leading edge and the bottom skin's lip, and along the trailing edge: a free membrane edge under
  // follower pressure has no stiffness to hold it (it flaps); the tape carries it as an arc.
  const int tape = static_cast<int>(s.cable_properties.size());
  CableGroup tapes{"tapes", {}, false}, suspension{"suspension_lines", {}, true},
      brakes{"brake_lines", {}, true}, riser{"riser", {}, true};
  s.cable_properties.push_back({"tape", EA, rhoA, diameter, 0.0});
  for (const auto* edge : {&T[0], &B[i_in], &T[N]})
    for (int k = 0; k < K; ++k) {
      const int a = (*edge)[k], b = (*edge)[k + 1];
      tapes.cables.push_back(static_cast<int>(s.cables.size()));
      s.cables.push_back({{a, b}, tape, (s.nodes[b] - s.nodes[a]).norm(), -1});
    }

  // Lines. Cut lengths: the distance from C to the attachment in the foil frame, so that once taut
  // the attachments of a row lie on a circle about C (the arc, radius ≈ H) and the section keeps its
  // attitude relative to C (the rigging angle). The line stretch (~0.7 % at ~15 N) is left out.
  // Trim: the rigging starts with the rigid section's resultant start_arm ahead of C (e = start_arm,
  // chosen so that the inflated wing's resultant passes close to C: no pitching moment while the
  // system is slow, when nothing but drag could balance one; see the top of this file) and the
  // rows' cut lengths then change linearly over [trim_start, trim_end] to the glide rigging
  // (e = pitch_arm), while the speed and with it the balancing line drag build up. One schedule per row (all
  // ribs of a row share lengths). Brake lines are brake_slack longer than the trailing edge's larger distance
  // from either C.
  const Vec3 C0(L.start.cx, 0.0, L.start.cz), C1(L.design.cx, 0.0, L.design.cz);
  auto foil_point = [&](int node) { return Vec3(s.nodes[node].x(), 0.0, s.nodes[node].z()); };
  struct LineSpec {
    int from;
    double length;
    int property;
    int schedule;
  };
  s.schedules.assign(5, TimeFunction(1.0));  // 0: brakes, 1–4: rows
  for (int r = 0; r < 4; ++r) {
    const Vec3 X = foil_point(B[station(kRows[r])][0]);
    s.schedules[r + 1] =
        TimeFunction({c.trim_start, c.trim_end}, {1.0, (X - C1).norm() / (X - C0).norm()}, "trim schedule");
  }
  std::vector<LineSpec> lines;
  for (int j = 0; j <= kCells; ++j)
    for (int r = 0; r < 4; ++r) {
      const int node = B[station(kRows[r])][j * per_cell];
      lines.push_back({node, (foil_point(node) - C0).norm(), j == 0 ? 1 : 0, r + 1});
    }
  L.n_lines = static_cast<int>(lines.size());
  for (int j = 1; j <= kCells; ++j) {
    const int node = T[N][j * per_cell];
    const Vec3 X = foil_point(node);
    lines.push_back({node, (1 + c.brake_slack) * std::max((X - C0).norm(), (X - C1).norm()), 0, 0});
  }
  L.n_brakes = kCells;
  // Start: C below the flat wing, as high as leaves every line (1 − initial_slack) of its cut length
  // from C or less: the outboard lines nearly taut, the inner ones slack by up to ~1.5 m.
  double depth = std::numeric_limits<double>::infinity();
  for (const auto& l : lines) {
    const Vec3& X = s.nodes[l.from];
    const double reach = (1 - c.initial_slack) * l.length;
    const double dx = X.x() - d.cx, dy = X.y();
    depth = std::min(depth, X.z() + std::sqrt(std::max(reach * reach - dx * dx - dy * dy, 0.0)));
  }
  L.confluence = add_node({d.cx, 0.0, -depth});
  L.payload = add_node({d.cx, 0.0, -depth - c.riser_length});
  // Flare: the brake lines (all of one length) shorten by brake_pull over flare_duration. In the glide
  // they hang ~0.14 m slack (brake_slack and the arc), so 0.2 m pulls the trailing edge down ~0.06 m:
  // measured, forward speed 10.5 → 5.3 m/s, sink 11.8 → 12.5 m/s. The pitch response is steep (the
  // pressures stay fixed in the wing, so the pulled-down trailing edge tilts F_p back): 0.25 m
  // leaves 1.3 m/s forward, 0.5 m makes the system fly backwards.
  const double brake_length = lines.back().length;
  L.brake_factor = 1 - c.brake_pull / brake_length;
  if (!(L.brake_factor > 0.1))
    throw InputError("problem 'parafoil': brake_pull (" + format_param(c.brake_pull) +
                     " m) must stay below 90 % of the brake-line length (" + format_param(brake_length) +
                     " m)");
  s.schedules[0] = TimeFunction({c.flare_start, c.flare_start + c.flare_duration}, {1.0, L.brake_factor},
                                "brake cut-length schedule");
  const int segs = c.line_segments;
  for (const auto& l : lines) {
    auto& group = static_cast<int>(L.line_cables.size()) < L.n_lines ? suspension : brakes;
    L.line_cables.push_back(static_cast<int>(s.cables.size()));
    L.line_length.push_back(l.length);
    const Vec3 x0 = s.nodes[l.from], x1 = s.nodes[L.confluence];
    int prev = l.from;
    for (int k = 1; k <= segs; ++k) {
      const int next = k < segs ? add_node(x0 + (x1 - x0) * (static_cast<double>(k) / segs)) : L.confluence;
      group.cables.push_back(static_cast<int>(s.cables.size()));
      s.cables.push_back({{prev, next}, l.property, l.length / segs, l.schedule});
      prev = next;
    }
  }
  riser.cables.push_back(static_cast<int>(s.cables.size()));
  s.cables.push_back({{L.confluence, L.payload}, 2, c.riser_length, -1});
  s.cable_groups = {std::move(tapes), std::move(suspension), std::move(brakes), std::move(riser)};
  s.point_masses.push_back({L.payload, c.payload_mass, c.payload_drag_area});

  // Symmetry plane: u_y = 0 on every node with y = 0.
  s.fixed.assign(s.nodes.size(), {false, false, false});
  for (std::size_t n = 0; n < s.nodes.size(); ++n)
    if (s.nodes[n].y() == 0.0) s.fixed[n][1] = true;
  s.gravity = Vec3(0, 0, -kG);
  s.air.density = kAirDensity;
  // Mass damping η(t): geometric from eta to eta_end over [0, eta_ramp] (piecewise linear through
  // 21 points): the wing (9.4 g/m², ~3000 m/s² of net pressure acceleration while the lines are
  // slack) rises at only ~2900/η m/s and the payload sinks at g/η while the lines take up their
  // slack; η then falls by equal ratios so that each stage of the ooze gets its share of the ramp.
  std::vector<double> tt, ee;
  const int pts = 20;
  for (int k = 0; k <= pts; ++k) {
    tt.push_back(c.eta_ramp * k / pts);
    ee.push_back(c.eta * std::pow(c.eta_end / c.eta, static_cast<double>(k) / pts));
  }
  s.damping.eta = TimeFunction(tt, ee, "mass damping ramp");
  s.damping.lambda = c.lambda;
  return L;
}

class Parafoil final : public Problem {
 public:
  Parafoil(const Config& c, const ResolvedParams& p) : c_(c), layout_(build(c)), params_(p.as_param_set()) {}
  std::string_view name() const override { return "parafoil"; }
  std::unique_ptr<Model> make_model() const override {
    return std::make_unique<StructuralModel>(layout_.scene);
  }
  State initial_state(const Model& model) const override {
    // The cut pattern (u0 = 0), every node moving at initial_speed along the design glide path
    // (glide ratio initial_glide_ratio). Default 0: the mass damping η(0) = eta of the ramp removes
    // any initial velocity within ~1/η (the velocity is absolute), so it only matters with a low eta.
    const auto& m = dynamic_cast<const StructuralModel&>(model);
    State s;
    s.u = Vec::Zero(m.n_dofs());
    const double gamma = std::atan(1 / c_.initial_glide_ratio);
    Eigen::Matrix3Xd v(3, m.n_nodes());
    v.colwise() = Vec3(c_.initial_speed * std::cos(gamma), 0.0, -c_.initial_speed * std::sin(gamma));
    m.dofs().gather(v, s.v);
    return s;
  }
  TimeSpan time_span() const override {
    TimeSpan t{0.0, c_.t_end, c_.dt, c_.output_every, {}};
    // Fig. 7 (inflation), then every 5 s (glide, Fig. 8), and through the flare.
    for (double x : {0.0, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 47.5, 50.0,
                     55.0, 60.0})
      if (x <= c_.t_end) t.snapshot_times.push_back(x);
    t.snapshot_every =
        std::max(1, static_cast<int>(std::lround(1.0 / c_.output_every)));  // and one per second
    return t;
  }
  std::vector<Probe> probes() const override {
    return {{"payload", layout_.payload}, {"node_A", layout_.node_a}};
  }
  std::unique_ptr<QoiTracker> make_qoi_tracker(const Model& model) const override {
    return make_parafoil_qoi(model, layout_.payload);
  }
  IntegratorChoice default_integrator() const override {
    // The paper's choice: Newmark with α (= γ) > ½. Slack↔taut kinks of the lines gain energy under
    // the trapezoidal rule, and the light line nodes ring after each snap; γ = 0.6 damps both.
    // The glide is smooth between the snaps: a factorization serves many steps (docs/performance.md §3).
    return {"newmark",
            {{"gamma", "0.6"}, {"jacobian_lag", "20"}},
            "lines go slack and taut: Newmark gamma = 0.6 damps the snaps (paper); a factorization is kept "
            "for up to 20 steps (jacobian_lag = 20: the 60 s run factors 3 385 times instead of 13 246 and "
            "takes 6.3 s instead of 16.6 s, its QoIs equal to 5 digits; docs/performance.md 3)"};
  }
  ParamSet describe() const override {
    ParamSet d = params_;
    d["problem"] = "parafoil";
    d["mesh_size"] = format_param(c_.mesh_size);
    d["line_segments"] = std::to_string(c_.line_segments);
    d["t_end"] = format_param(c_.t_end);
    const Design& g = layout_.design;
    d["design.dynamic_pressure"] = format_param(g.q);
    d["design.pressure_resultant"] = format_param(g.lift);
    d["design.centre_of_pressure"] = format_param(g.centre_of_pressure);
    d["design.confluence_x"] = format_param(g.cx);
    d["design.confluence_z"] = format_param(g.cz);
    d["design.rigging_angle"] = format_param(g.rigging_angle);
    d["design.rigging_angle_start"] = format_param(layout_.start.rigging_angle);
    d["design.rigging_angle_quarter_chord"] = format_param(g.rigging_quarter);
    d["design.brake_factor"] = format_param(layout_.brake_factor);
    d["nodes"] = std::to_string(layout_.scene.nodes.size());
    d["membranes"] = std::to_string(layout_.scene.membranes.size());
    d["cables"] = std::to_string(layout_.scene.cables.size());
    return d;
  }
  const Layout& layout() const { return layout_; }

 private:
  Config c_;
  Layout layout_;
  ParamSet params_;
};

}  // namespace

void register_parafoil_problem(Registry<Problem>& r) {
  using S = ParamSpec;
  const double inf = std::numeric_limits<double>::infinity();
  r.add(
      "parafoil",
      with_membrane_law({
          S::real("mesh_size", 0.3, 0.02, 1.0, "element size (m)"),
          S::boolean("smoke", false, "short variant (t_end = 1 s unless given) for tests"),
          S::real("eta", 500.0, 0, 1e5, "peak mass damping eta at t = 0 (1/s)").open_min(),
          S::real("eta_end", 0.01, 0, 1e5, "mass damping after the ramp (1/s)").open_min(),
          S::real("eta_ramp", 5.0, 0, 1e4, "duration of the geometric damping ramp (s)").open_min(),
          S::real("lambda", 0.0, 0, 1, "stiffness-proportional damping (s)"),
          S::real("payload_mass", 40.0, 0, inf, "payload in the half model (kg)").open_min(),
          S::real("payload_drag_area", 0.6, 0, inf, "payload C_D S in the half model (m^2)"),
          S::real("glide_speed", 12.0, 0, 100, "design speed of the pressures, q = rho V^2 / 2 (m/s)")
              .open_min(),
          S::real("cp_internal", 0.9, -5, 5, "ram-air internal pressure coefficient"),
          S::real("cp_top_le", -0.2, -10, 10,
                  "external Cp of the top skin at the leading edge (linear to TE)"),
          S::real("cp_top_te", -0.6, -10, 10, "external Cp of the top skin at the trailing edge"),
          S::real("cp_bottom", 0.2, -10, 10, "external Cp of the bottom skin"),
          S::real("cp_side", -0.3, -10, 10, "external Cp of the outer rib (side face)"),
          S::real("line_length", 5.0, 1, 50, "distance from the confluence to the centre of pressure (m)"),
          S::real("pitch_arm", 0.8, -2, 2,
                  "forward offset of the pressure resultant ahead of the confluence (m)"),
          S::real("start_arm", 0.3, -2, 2, "pitch_arm of the rigging at the start, before the trim (m)"),
          S::integer("line_segments", 2, 1, 50, "cable elements per line"),
          S::real("riser_length", 0.5, 0.05, 10, "riser from the confluence to the payload (m)"),
          S::real("riser_stiffness", 1e5, 0, inf, "EA of the riser (N)").open_min(),
          S::real("line_drag", 1.0, 0, 10, "normal drag coefficient of the lines"),
          S::real("initial_speed", 0.0, 0, 100,
                  "initial speed of every node along the design glide path (m/s)"),
          S::real("initial_glide_ratio", 3.0, 0, 100, "direction of the initial velocity: forward / down")
              .open_min(),
          S::real("trim_start", 5.0, 0, inf, "start of the rigging change from start_arm to pitch_arm (s)"),
          S::real("trim_end", 20.0, 0, inf, "end of the rigging change (s), > trim_start"),
          S::real("initial_slack", 0.02, 0, 0.5, "slack of the tightest line at the start (fraction)")
              .open_min(),
          S::real("brake_slack", 0.03, 0, 0.5, "brake lines: extra length over the trailing edge's distance"),
          S::real("brake_pull", 0.2, 0, 3, "flare: shortening of each brake line (m)"),
          S::real("flare_start", 45.0, 0, inf, "flare start (s)"),
          S::real("flare_duration", 5.0, 0, 100, "time over which the brakes shorten (s)").open_min(),
          S::real("t_end", 60.0, 0, inf, "end time (s)")
              .open_min()
              .derived_default([](const ResolvedParams& r) { return r.boolean("smoke") ? 1.0 : 60.0; },
                               "1 if smoke, else 60"),
          S::real("dt", 0.005, 0, 1, "suggested step (s)").open_min(),
          S::real("output_every", 0.05, 0, 10, "output interval (s)").open_min(),
      }),
      [](const ResolvedParams& p) -> std::unique_ptr<Problem> {
        Config c;
        c.smoke = p.boolean("smoke");
        c.membrane_law = membrane_law_choice(p);
        c.mesh_size = p.real("mesh_size");
        c.eta = p.real("eta"), c.eta_end = p.real("eta_end"), c.eta_ramp = p.real("eta_ramp");
        c.lambda = p.real("lambda");
        c.payload_mass = p.real("payload_mass"), c.payload_drag_area = p.real("payload_drag_area");
        c.glide_speed = p.real("glide_speed"), c.cp_internal = p.real("cp_internal");
        c.cp_top_le = p.real("cp_top_le"), c.cp_top_te = p.real("cp_top_te");
        c.cp_bottom = p.real("cp_bottom"), c.cp_side = p.real("cp_side");
        c.line_length = p.real("line_length"), c.pitch_arm = p.real("pitch_arm");
        c.start_arm = p.real("start_arm");
        c.line_segments = p.integer("line_segments");
        c.riser_length = p.real("riser_length"), c.riser_stiffness = p.real("riser_stiffness");
        c.line_drag = p.real("line_drag");
        c.trim_start = p.real("trim_start"), c.trim_end = p.real("trim_end");
        c.initial_speed = p.real("initial_speed"), c.initial_glide_ratio = p.real("initial_glide_ratio");
        if (!(c.trim_end > c.trim_start))
          throw InputError("problem 'parafoil': trim_end (" + format_param(c.trim_end) +
                           " s) must exceed trim_start (" + format_param(c.trim_start) + " s)");
        c.initial_slack = p.real("initial_slack"), c.brake_slack = p.real("brake_slack");
        c.brake_pull = p.real("brake_pull"), c.flare_start = p.real("flare_start");
        c.flare_duration = p.real("flare_duration");
        c.t_end = p.real("t_end");
        c.dt = p.real("dt"), c.output_every = p.real("output_every");
        return std::make_unique<Parafoil>(c, p);
      },
      "ram-air parafoil, half model: inflation from the flat cut pattern, glide, flare at 45 s "
      "(docs/problems.md B)");
}

}  // namespace para
