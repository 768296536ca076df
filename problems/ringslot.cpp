#include "ringslot.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "membrane_law.hpp"
#include "para/fe/structural_model.hpp"
#include "parachute_qoi.hpp"

namespace para {

namespace {

using std::numbers::pi;

// Common material (docs/problems.md; paper Sec. V).
constexpr double kE = 0.207e9;  // Pa
constexpr double kNu = 0.3;
constexpr double kThickness = 3.048e-5;  // m
constexpr double kDensity = 309.3;       // kg/m³, fabric and cables
constexpr double kCableArea = 9.29e-6;   // m²
constexpr double kAirDensity = 1.222;    // kg/m³
constexpr double kG = 9.81;              // m/s²

// Canopy (docs/problems.md C): flat circular, nominal diameter D0, 28 gores, 7 rings and 6 slots with
// ring width / slot width = 4, so 7 w + 6 w/4 = R − r_vent.
constexpr double kDiameter = 3.0;
constexpr int kGores = 28;
constexpr int kRings = 7;
constexpr double kRingSlotRatio = 4.0;

// Smoke variant: 1 element across each ring, 2 around each gore, a quarter second.
constexpr double kSmokeMeshSize = 0.16;  // m
constexpr double kSmokeEnd = 0.25;       // s

// Cable drag (see structure()): cords and the 1 in radial tapes.
constexpr double kCordDrag = 1.0;
constexpr double kRadialTapeWidth = 0.0254;  // m
constexpr double kFlatStripDrag = 2.0;

/// Half angle α_s of the seam cone for α_c = κ α_s such that neighbouring generators (a seam at
/// colatitude α_s and a centreline at α_c, azimuths φ apart) enclose the flat half-gore angle φ:
///   cos φ = cos α_s cos α_c + sin α_s sin α_c cos φ.
/// Their angle grows with α_s (from 0 at α_s = 0); bisection.
double seam_cone_angle(double kappa, double phi) {
  auto excess = [&](double as) {
    const double ac = kappa * as;
    const double c = std::cos(as) * std::cos(ac) + std::sin(as) * std::sin(ac) * std::cos(phi);
    return std::acos(std::clamp(c, -1.0, 1.0)) - phi;
  };
  double lo = 0, hi = 0.5 * pi;
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) < 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

class RingSlot final : public Problem {
 public:
  explicit RingSlot(const ResolvedParams& p)
      : params_(p.as_param_set()),
        mesh_size_(p.real("mesh_size")),
        line_segments_(p.integer("line_segments")),
        t_end_(p.real("t_end")),
        eta_(p.real("eta")),
        eta_hold_(p.real("eta_hold")),
        eta_ramp_(p.real("eta_ramp")),
        lambda_(p.real("lambda")),
        payload_mass_(p.real("payload_mass")),
        payload_drag_area_(p.real("payload_drag_area")),
        speed_(p.real("speed")),
        vent_diameter_(p.real("vent_diameter")),
        line_length_(p.real("line_length")),
        riser_length_(p.real("riser_length")),
        pressure_coefficient_(p.real("pressure_coefficient")),
        drag_coefficient_(p.real("drag_coefficient")),
        fill_time_(p.real("fill_time")),
        fold_ratio_(p.real("fold_ratio")),
        edge_tapes_(p.boolean("edge_tapes")),
        membrane_law_(membrane_law_choice(p)) {
    // Mesh: n_r elements across each ring (width w), n_g around each gore, even so that the gore
    // centreline (the fold) is a mesh line: n_r = round(w/h), n_g = 2 round(π D0/(56 h)), h the
    // mesh size; the default 0.08 m gives 2 × 4, the smoke 0.16 m 1 × 2.
    ring_width_ = 0.5 * (kDiameter - vent_diameter_) / (kRings + (kRings - 1) / kRingSlotRatio);
    slot_width_ = ring_width_ / kRingSlotRatio;
    n_r_ = std::max(1, static_cast<int>(std::lround(ring_width_ / mesh_size_)));
    n_g_ = 2 * std::max(1, static_cast<int>(std::lround(pi * kDiameter / (2 * kGores * mesh_size_))));
    phi_ = pi / kGores;  // flat half-gore angle 2π/56
    alpha_s_ = seam_cone_angle(fold_ratio_, phi_);
    alpha_c_ = fold_ratio_ * alpha_s_;
    const double skirt_radius = 0.5 * kDiameter * std::sin(alpha_s_);
    if (!(line_length_ > skirt_radius))
      throw InputError("problem 'ringslot': line_length (" + format_param(line_length_) +
                       " m) must exceed the radius of the folded skirt (" + format_param(skirt_radius) +
                       " m)");
    total_mass_ = mass_of(structure());
    make_pressure_schedule();
  }

  std::string_view name() const override { return "ringslot"; }

  std::unique_ptr<Model> make_model() const override {
    Scene s = structure();
    PressureGroup g;
    g.name = "canopy";
    for (int e = 0; e < static_cast<int>(s.membranes.size()); ++e) g.membranes.push_back(e);
    g.pressure = 1.0;  // Pa; the factor is p(t) itself
    g.factor = pressure_;
    s.pressure_groups.push_back(std::move(g));
    return std::make_unique<StructuralModel>(std::move(s));
  }

  /// The folded bundle (u0 = folded − flat), every node moving at `speed` along −x.
  State initial_state(const Model& model) const override {
    const auto& m = dynamic_cast<const StructuralModel&>(model);
    const Layout L = layout();
    Eigen::Matrix3Xd D(3, m.n_nodes()), V(3, m.n_nodes());
    for (int N = 0; N < m.n_nodes(); ++N) {
      D.col(N) = L.folded[N] - L.flat[N];
      V.col(N) = Vec3(-speed_, 0, 0);
    }
    State s;
    m.dofs().gather(D, s.u);
    m.dofs().gather(V, s.v);
    return s;
  }

  TimeSpan time_span() const override {
    TimeSpan s;
    s.t_end = t_end_;
    s.dt = kDt;
    s.output_every = 0.01;
    // After a cut in the snaps of the inflation, double the step back only once the steps converge
    // in at most 5 Newton iterations: without this rule the run grows back after 4 slow steps, fails
    // at the doubled step (25 iterations spent) and cuts again, 32 times in the first 0.2 s
    // (docs/performance.md §3).
    s.grow_max_iters = 5;
    // Figs. 11–12: every 0.03 s over the first second; then every 0.25 s (descent, Fig. 14).
    for (int k = 0; k <= 33 && 0.03 * k <= t_end_; ++k) s.snapshot_times.push_back(0.03 * k);
    for (int k = 5; 0.25 * k <= t_end_ + 1e-9; ++k) s.snapshot_times.push_back(0.25 * k);
    // and at every output (0.01 s) over the first 0.3 s, when the lines take load (which first).
    for (int k = 1; k < 30 && 0.01 * k <= t_end_; ++k) s.snapshot_times.push_back(0.01 * k);
    s.snapshot_every = 0;  // only these (every output would make the file ~140 MB)
    return s;
  }

  std::vector<Probe> probes() const override {
    const Layout L = layout();
    return {{"payload", L.payload}, {"node_A", L.node_a}};
  }
  std::unique_ptr<QoiTracker> make_qoi_tracker(const Model& model) const override {
    const Layout L = layout();
    return make_ringslot_qoi(model, L.payload, L.node_a);
  }

  IntegratorChoice default_integrator() const override {
    // Newmark with α (= γ) > ½ (paper Sec. III). After the inflation every step converges in one
    // Newton iteration, whose factorization is most of its cost: the factors of an earlier step
    // precondition GMRES on the current Jacobian instead (docs/performance.md §3). KLU without
    // row scaling: every row is dominated by its own mass and stiffness, and the refactors that
    // are most of the inflation's cost run 11 % faster (docs/performance.md §2). Newton from
    // u + Δt v: the acceleration's Taylor term is a worse guess where the line nodes' accelerations
    // jump at the snaps (docs/performance.md §3).
    return {"newmark",
            {{"gamma", "0.6"},
             {"jacobian_lag", "20"},
             {"lag_gmres", "true"},
             {"klu_scaling", "none"},
             {"predictor", "velocity"}},
            "paper Sec. III: Newmark alpha > 1/2 damps the slack/taut line kinks; the factors of up to 20 "
            "steps before precondition GMRES on each iteration's Jacobian (lag_gmres: the full run factors "
            "5 145 times instead of 12 496, 76 s instead of 116 s, its QoIs equal to 10 digits); KLU "
            "without row scaling (its refactors 11 % faster, the run's QoIs equal to 10 digits); Newton "
            "from u + dt v (predictor velocity: the full run 10 577 iterations and 2 920 factorizations "
            "instead of 11 451 and 4 126, 54.7-55.0 s instead of 66.2-73.6 s in pinned pairs; "
            "docs/performance.md 2, 3)",
            // With that guess the cut steps are held (grow_max_iters) for at most 48 steps at one
            // size: the full mesh's holds last at most 41 steps, while the smoke mesh's steps take
            // 7-10 iterations at dt/8, which would hold it there from 0.17 s to its end (31 s
            // instead of 7.3 s; docs/performance.md §3). Not for a named integrator: with the
            // extrapolated guess the bound costs the studies' windows rejected steps.
            48};
  }

  ParamSet describe() const override {
    ParamSet d = params_;
    d["problem"] = "ringslot";
    d["nominal_diameter"] = format_param(kDiameter);
    d["gores"] = std::to_string(kGores);
    d["rings"] = std::to_string(kRings);
    d["ring_width"] = format_param(ring_width_);
    d["slot_width"] = format_param(slot_width_);
    d["elements_across_ring"] = std::to_string(n_r_);
    d["elements_around_gore"] = std::to_string(n_g_);
    d["seam_cone_half_angle_deg"] = format_param(alpha_s_ * 180 / pi);
    d["centreline_cone_half_angle_deg"] = format_param(alpha_c_ * 180 / pi);
    d["total_mass"] = format_param(total_mass_);
    d["reference_descent_speed"] = format_param(reference_descent_speed_);
    d["peak_pressure"] = format_param(pressure_.max_value());
    d["descent_pressure"] = format_param(pressure_(1e9));
    return d;
  }

 private:
  static constexpr double kDt = 1e-3;  // s

  /// Node positions (flat reference and folded start) and the special nodes. Canopy nodes come
  /// first, row by row (flat radius) and around (flat angle 2πk/around); then the payload, the
  /// confluence, the interior line nodes, the riser's middle node. Node A: the vent band at the
  /// top seam (seam 7, flat angle π/2; the vent centre is no material point).
  struct Layout {
    std::vector<Vec3> flat, folded;
    std::vector<double> row_radius;
    int around = 0;
    int node_a = 0, payload = 0, confluence = 0, riser_mid = 0;
    int node(int row, int k) const { return row * around + (k % around); }
    /// Interior node e (1 … segments − 1) of the suspension line of gore g.
    int line_node(int g, int e, int segments) const { return confluence + 1 + g * (segments - 1) + (e - 1); }
  };

  Layout layout() const {
    Layout L;
    const double R = 0.5 * kDiameter, rv = 0.5 * vent_diameter_;
    for (int j = 0; j < kRings; ++j)
      for (int i = 0; i <= n_r_; ++i)
        L.row_radius.push_back(rv + j * (ring_width_ + slot_width_) + i * ring_width_ / n_r_);
    L.row_radius.back() = R;
    L.around = kGores * n_g_;
    const int half = n_g_ / 2;  // elements per half gore
    // Bundle axis along +x, the flight path, at height riser_length: the payload at the origin
    // hangs below the confluence on the vertical riser; the lines run along +x to the skirt, the
    // common apex O of both cones (the vent centre) is furthest downstream. Generator m (flat
    // angle mφ; a seam for even m, a centreline for odd m) folds onto the unit vector
    // D_m = (−cos α_m, sin α_m cos mφ, sin α_m sin mφ): seam 7 (flat angle π/2) is on top.
    const double skirt_axial = R * std::cos(alpha_s_);
    const double line_axial = std::sqrt(line_length_ * line_length_ - std::pow(R * std::sin(alpha_s_), 2));
    const Vec3 O(line_axial + skirt_axial, 0, riser_length_);
    auto generator = [&](int m) {
      const double a = m % 2 == 0 ? alpha_s_ : alpha_c_;
      return Vec3(-std::cos(a), std::sin(a) * std::cos(m * phi_), std::sin(a) * std::sin(m * phi_));
    };
    // The cut pattern lies in the plane x = x_O, normal +x (away from the payload: the outward
    // pressure direction). Half gore m (flat angles [mφ, (m+1)φ]) moves rigidly onto the plane of
    // D_m and D_{m+1}: the flat point r (cos β t_m + sin β t_m⊥) goes to O + r (cos β D_m + sin β
    // P_m), P_m = (D_{m+1} − cos φ D_m)/sin φ, a unit vector ⊥ D_m since D_m·D_{m+1} = cos φ. A
    // proper rotation (t_m × t_m⊥ = +x ↦ D_m × P_m), so every distance within the half gore is
    // kept: the fold is strain-free, and neighbouring pieces agree on their shared generator.
    for (const double r : L.row_radius)
      for (int k = 0; k < L.around; ++k) {
        const double theta = 2 * pi * k / L.around;
        L.flat.push_back(O + r * Vec3(0, std::cos(theta), std::sin(theta)));
        const int m = std::min(k / half, 2 * kGores - 1);
        const double beta = 2 * pi * (k - m * half) / L.around;
        const Vec3 Dm = generator(m), Pm = (generator(m + 1) - std::cos(phi_) * Dm) / std::sin(phi_);
        L.folded.push_back(O + r * (std::cos(beta) * Dm + std::sin(beta) * Pm));
      }
    auto add = [&](const Vec3& x) {
      L.flat.push_back(x);
      L.folded.push_back(x);
      return static_cast<int>(L.flat.size()) - 1;
    };
    L.node_a = L.node(0, 7 * n_g_);
    L.payload = add(Vec3::Zero());
    L.confluence = add(Vec3(0, 0, riser_length_));
    // Suspension lines straight from the skirt end of each radial to the confluence, the riser
    // down to the payload (their reference is this position: they start at their cut length).
    const int skirt = static_cast<int>(L.row_radius.size()) - 1;
    for (int g = 0; g < kGores; ++g) {
      const Vec3 a = L.folded[L.node(skirt, g * n_g_)], b = L.folded[L.confluence];
      for (int e = 1; e < line_segments_; ++e) add(a + (b - a) * (static_cast<double>(e) / line_segments_));
    }
    L.riser_mid = add(0.5 * (L.folded[L.confluence] + L.folded[L.payload]));
    return L;
  }

  /// Everything but the pressure: nodes, membranes, cables, payload, gravity, air, damping.
  Scene structure() const {
    const Layout L = layout();
    Scene s;
    s.nodes = L.flat;
    s.membrane_properties.push_back({"fabric", kE, kNu, kThickness, kDensity, nullptr});
    apply_membrane_law(membrane_law_, s);
    // Every cable has the common area A. Lines, riser and the hoop tapes (vent and skirt bands,
    // ring edges) take drag as round cords, d = √(4A/π) = 3.44 mm, C_D,n = 1 (circular cylinder,
    // Re ~ 10³–10⁴). The radial tapes are 1 in (25.4 mm) wide tapes lying on the fabric, broadside
    // to the flow where the canopy faces it: d = 25.4 mm, C_D,n = 2 (flat strip normal to the
    // flow). In the fold they lie along the flow and see almost none; opened, they carry the part
    // of the canopy's drag that grows with |w|² (docs/formulation.md §5). The hoops lie across the flow
    // in the fold too, so a tape width there would put ~1 kN of drag on the packed bundle.
    // The riser carries the load of all 28 lines: the lines continued as one bundle, area 28 A.
    const double cord = std::sqrt(4 * kCableArea / pi);
    const double EA = kE * kCableArea, rhoA = kDensity * kCableArea;
    enum { kRadial, kBand, kLine, kRiser };
    s.cable_properties.push_back({"radial", EA, rhoA, kRadialTapeWidth, kFlatStripDrag});
    s.cable_properties.push_back({"band", EA, rhoA, cord, kCordDrag});
    s.cable_properties.push_back({"line", EA, rhoA, cord, kCordDrag});
    s.cable_properties.push_back(
        {"riser", kGores * EA, kGores * rhoA, std::sqrt(double{kGores}) * cord, kCordDrag});
    const int rows = static_cast<int>(L.row_radius.size());
    auto tape = [&](int a, int b, int prop) {
      s.cables.push_back({{a, b}, prop, (L.flat[b] - L.flat[a]).norm(), -1});
    };
    // Fabric: quadrilaterals (radial, around), counter-clockwise about +x.
    for (int j = 0; j < kRings; ++j)
      for (int i = 0; i < n_r_; ++i) {
        const int row = j * (n_r_ + 1) + i;
        for (int k = 0; k < L.around; ++k)
          s.membranes.push_back(
              {{L.node(row, k), L.node(row + 1, k), L.node(row + 1, k + 1), L.node(row, k + 1)}, 0});
      }
    // Radial tapes along the 28 seams, vent to skirt, crossing the slots.
    for (int g = 0; g < kGores; ++g)
      for (int row = 0; row + 1 < rows; ++row)
        tape(L.node(row, g * n_g_), L.node(row + 1, g * n_g_), kRadial);
    // Vent band (inner edge of ring 1), skirt band (outer edge of ring 7) and, with edge_tapes,
    // the tapes along the ten ring edges that face a slot.
    for (int row = 0; row < rows; ++row) {
      const int i = row % (n_r_ + 1);
      const bool band = row == 0 || row == rows - 1, edge = i == 0 || i == n_r_;
      if (band || (edge && edge_tapes_))
        for (int k = 0; k < L.around; ++k) tape(L.node(row, k), L.node(row, k + 1), kBand);
    }
    // Suspension lines (line_segments elements each) and the riser (two).
    const int n_tapes = static_cast<int>(s.cables.size());
    for (int g = 0; g < kGores; ++g) {
      int prev = L.node(rows - 1, g * n_g_);
      for (int e = 1; e <= line_segments_; ++e) {
        const int next = e < line_segments_ ? L.line_node(g, e, line_segments_) : L.confluence;
        s.cables.push_back({{prev, next}, kLine, line_length_ / line_segments_, -1});
        prev = next;
      }
    }
    s.cables.push_back({{L.confluence, L.riser_mid}, kRiser, 0.5 * riser_length_, -1});
    s.cables.push_back({{L.riser_mid, L.payload}, kRiser, 0.5 * riser_length_, -1});
    // Named cable groups for the run file: radial tapes and hoop bands, lines, riser.
    const int n_cables = static_cast<int>(s.cables.size());
    auto group = [&](const char* name, int first, int last, bool is_line) {
      CableGroup cg{name, {}, is_line};
      for (int e = first; e < last; ++e) cg.cables.push_back(e);
      s.cable_groups.push_back(std::move(cg));
    };
    group("tapes", 0, n_tapes, false);
    group("suspension_lines", n_tapes, n_cables - 2, true);
    group("riser", n_cables - 2, n_cables, true);
    s.point_masses.push_back({L.payload, payload_mass_, payload_drag_area_});
    s.gravity = Vec3(0, 0, -kG);
    s.air.density = kAirDensity;
    // Mass damping (paper Sec. V.C: "minimally present over the first 4 s"): η held for eta_hold
    // (3 s), then ramped linearly to 0 over eta_ramp (1 s).
    s.damping.eta = eta_hold_ > 0 ? TimeFunction({0.0, eta_hold_, eta_hold_ + eta_ramp_}, {eta_, eta_, 0.0},
                                                 "ringslot eta")
                                  : TimeFunction({0.0, eta_ramp_}, {eta_, 0.0}, "ringslot eta");
    s.damping.lambda = lambda_;
    return s;
  }

  /// Σ fabric ρ h A (flat) + Σ cable ρA L0 + payload (kg).
  static double mass_of(const Scene& s) {
    double m = 0;
    for (const auto& e : s.membranes) {
      const Vec3 &a = s.nodes[e.nodes[0]], &b = s.nodes[e.nodes[1]], &c = s.nodes[e.nodes[2]],
                 &d = s.nodes[e.nodes[3]];
      m += kDensity * kThickness * 0.5 * (c - a).cross(d - b).norm();  // planar quadrilateral
    }
    for (const auto& c : s.cables) m += s.cable_properties[c.property].linear_density * c.cut_length;
    for (const auto& pm : s.point_masses) m += pm.mass;
    return m;
  }

  /// The canopy pressure p(t) (Pa). A prescribed pressure cannot follow the flight, so it follows
  /// the dynamic pressure of a reference flight: the whole mass m as a point under gravity and the
  /// canopy's drag, filling over t_fill,
  ///   dv/dt = g − ψ(t) ρ C_D0 S0 |v| v / (2 m),   ψ(t) = min(1, t/t_fill),   v(0) = (−speed, 0, 0),
  ///   p(t) = c_p ψ(t) ½ ρ |v(t)|²,
  /// S0 = π D0²/4. The model's own drag (pressure on its inflated shape, tape, line and payload
  /// drag) then decides the trajectory. RK4 at 1e-4 s, sampled every 0.01 s to 3 s, then 0.1 s.
  /// c_p = 1.2: the net pressure across an inflated round canopy is about q (stagnation inside)
  /// plus 0.2–0.5 q (wake suction outside). On the inflated shape (projected area ≈ 2.3 m², a third
  /// of S0 with the slots and the vent) the pressure then carries about 70 % of the weight in the
  /// steady descent, the payload (C_D S = 0.25 m², a 20 kg store about 0.5 m across) and the lines
  /// the rest: measured 8.5 m/s, against 9.2 m/s for C_D0 = 0.55 on S0 (c_p = 0.5 gave 21 m/s).
  void make_pressure_schedule() {
    const double S0 = 0.25 * pi * kDiameter * kDiameter;
    const double k = kAirDensity * drag_coefficient_ * S0 / (2 * total_mass_);
    reference_descent_speed_ = std::sqrt(kG / k);
    auto psi = [&](double t) { return std::min(1.0, t / fill_time_); };
    auto accel = [&](double t, const Eigen::Vector2d& v) -> Eigen::Vector2d {
      return Eigen::Vector2d(0, -kG) - psi(t) * k * v.norm() * v;
    };
    const double h = 1e-4;
    std::vector<double> times, values;
    Eigen::Vector2d v(-speed_, 0);
    double t = 0;
    for (int n = 0;; ++n) {
      const double ts = n <= 300 ? 0.01 * n : 3.0 + 0.1 * (n - 300);
      while (t < ts - 0.5 * h) {
        const Eigen::Vector2d k1 = accel(t, v), k2 = accel(t + h / 2, v + h / 2 * k1);
        const Eigen::Vector2d k3 = accel(t + h / 2, v + h / 2 * k2), k4 = accel(t + h, v + h * k3);
        v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        t += h;
      }
      times.push_back(ts);
      values.push_back(pressure_coefficient_ * psi(ts) * 0.5 * kAirDensity * v.squaredNorm());
      if (ts >= t_end_) break;
    }
    pressure_ = TimeFunction(times, values, "ringslot pressure");
  }

  ParamSet params_;
  double mesh_size_;
  int line_segments_;
  double t_end_, eta_, eta_hold_, eta_ramp_, lambda_, payload_mass_, payload_drag_area_, speed_,
      vent_diameter_, line_length_, riser_length_, pressure_coefficient_, drag_coefficient_, fill_time_,
      fold_ratio_;
  bool edge_tapes_;
  MembraneLawChoice membrane_law_;
  double ring_width_ = 0, slot_width_ = 0, phi_ = 0, alpha_s_ = 0, alpha_c_ = 0;
  int n_r_ = 0, n_g_ = 0;
  double total_mass_ = 0, reference_descent_speed_ = 0;
  TimeFunction pressure_;
};

}  // namespace

void register_ringslot_problem(Registry<Problem>& r) {
  using S = ParamSpec;
  r.add(
      "ringslot",
      with_membrane_law(
          {S::boolean("smoke", false,
                      "coarse, short variant: mesh_size and t_end default to 0.16 m and 0.25 s"),
           S::real("mesh_size", 0.08, 0.01, 0.5,
                   "element size h (m): round(w/h) elements across each ring (w = 0.159 m), 2 round(pi "
                   "D0/(56 h)) "
                   "around each gore; 0.08 gives 2 x 4, 0.16 gives 1 x 2")
               .derived_default(
                   [](const ResolvedParams& r) { return r.boolean("smoke") ? kSmokeMeshSize : 0.08; },
                   "0.16 if smoke, else 0.08"),
           S::real("eta", 0.05, 0, 100,
                   "peak mass-proportional damping (1/s), held for eta_hold, then ramped to 0"),
           S::real("eta_hold", 3.0, 0, 1e4, "time eta(t) stays at its peak (s)"),
           S::real("eta_ramp", 1.0, 0, 1e4, "duration of the linear ramp of eta(t) to 0 (s)").open_min(),
           S::real("lambda", 0.0, 0, 1, "stiffness-proportional damping (s)"),
           S::real("payload_mass", 20.0, 0, 1e4, "payload mass (kg)").open_min(),
           S::real("payload_drag_area", 0.25, 0, 100, "payload C_D S (m^2)"),
           S::real("speed", 30.0, 0, 200, "initial speed of every node along -x (m/s)"),
           S::real("vent_diameter", 0.3, 0, 1.0, "vent diameter (m)").open_min(),
           S::real("line_length", 3.0, 0, 100, "cut length of each suspension line (m)").open_min(),
           S::real("riser_length", 1.0, 0, 100, "cut length of the riser, confluence to payload (m)")
               .open_min(),
           S::integer("line_segments", 4, 1, 100, "cable elements per suspension line"),
           S::real("pressure_coefficient", 1.2, 0, 10,
                   "c_p: canopy pressure = c_p x fill fraction x dynamic pressure of the reference flight"),
           S::real("drag_coefficient", 0.55, 0, 10, "C_D0 on S0 = pi D0^2/4 of the reference flight")
               .open_min(),
           S::real("fill_time", 0.6, 0, 10,
                   "the reference canopy fills (drag area and pressure) over this time (s)")
               .open_min(),
           S::real("fold_ratio", 0.35, 0, 1, "folded bundle: centreline cone angle / seam cone angle")
               .open_min()
               .open_max(),
           S::boolean("edge_tapes", true,
                      "tapes along the ring edges facing the slots (the vent and skirt bands always)"),
           S::real("t_end", 8.0, 0, 1000, "end time (s)")
               .open_min()
               .derived_default([](const ResolvedParams& r) { return r.boolean("smoke") ? kSmokeEnd : 8.0; },
                                "0.25 if smoke, else 8")}),
      [](const ResolvedParams& p) { return std::make_unique<RingSlot>(p); },
      "ring-slot round canopy (28 gores, 7 rings) inflating from a folded bundle at 30 m/s "
      "(docs/problems.md C)");
}

}  // namespace para
