#include "ringslot.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "para/structural_model.hpp"

namespace para {

namespace {

using std::numbers::pi;

// Common material (problems.md; paper Sec. V).
constexpr double kE = 0.207e9;           // Pa
constexpr double kNu = 0.3;
constexpr double kThickness = 3.048e-5;  // m
constexpr double kDensity = 309.3;       // kg/m³, fabric and cables
constexpr double kCableArea = 9.29e-6;   // m²
constexpr double kAirDensity = 1.222;    // kg/m³
constexpr double kG = 9.81;              // m/s²

// Canopy (problems.md C): flat circular, nominal diameter D0, 28 gores, 7 rings and 6 slots with
// ring width / slot width = 4, so 7 w + 6 w/4 = R − r_vent.
constexpr double kDiameter = 3.0;
constexpr int kGores = 28;
constexpr int kRings = 7;
constexpr double kRingSlotRatio = 4.0;

// Drag of the cables (formulation.md §5: F = −½ ρ C_D,n d_c l |w_n| w_n). A round cord of the
// common area 9.29e-6 m² has d = √(4A/π) = 3.44 mm: the suspension lines and the vent lines.
// The canopy tapes (radials, bands, ring edges) are flat tapes of the same area; their drag is
// taken on their width, 25.4 mm (a 1 in tape, 0.37 mm thick), seen broadside once the canopy is
// open. C_D,n = 1 for both (circular cylinder at Re ~ 10³–10⁴; the mean of a ribbon's broadside
// ≈ 2 and edgewise ≈ 0).
constexpr double kTapeWidth = 0.0254;      // m
constexpr double kCableDragCoefficient = 1.0;

/// Half angle α_s of the cone of the gore seams, given α_c/α_s, so that neighbouring generators
/// (a seam at colatitude α_s and a centreline at α_c, azimuths φ apart) are the flat half-gore
/// angle φ apart: cos φ = cos α_s cos α_c + sin α_s sin α_c cos φ. The left side grows with α_s
/// for α_c = κ α_s, κ < 1; bisection.
double seam_cone_angle(double kappa, double phi) {
  auto gap = [&](double as) {
    const double ac = kappa * as;
    return std::acos(std::clamp(std::cos(as) * std::cos(ac) + std::sin(as) * std::sin(ac) * std::cos(phi), -1.0, 1.0)) -
           phi;
  };
  double lo = 0, hi = 0.5 * pi;
  for (int it = 0; it < 200 && hi - lo > 1e-16; ++it) {
    const double mid = 0.5 * (lo + hi);
    (gap(mid) < 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

class RingSlot final : public Problem {
public:
  explicit RingSlot(const ResolvedParams& p)
      : params_(p.as_param_set()), smoke_(p.boolean("smoke")),
        mesh_size_(p.given("mesh_size") || !smoke_ ? p.real("mesh_size") : kSmokeMeshSize),
        eta_(p.real("eta")), lambda_(p.real("lambda")), payload_mass_(p.real("payload_mass")),
        payload_drag_area_(p.real("payload_drag_area")), speed_(p.real("speed")),
        vent_diameter_(p.real("vent_diameter")), line_length_(p.real("line_length")),
        riser_length_(p.real("riser_length")),
        line_segments_(p.given("line_segments") || !smoke_ ? p.integer("line_segments") : 2),
        pressure_(p.real("pressure")), pressure_descent_(p.real("pressure_descent")),
        pressure_ramp_(p.real("pressure_ramp")), pressure_hold_(p.real("pressure_hold")),
        pressure_decay_(p.real("pressure_decay")), fold_ratio_(p.real("fold_ratio")),
        edge_tapes_(p.boolean("edge_tapes")), t_end_(smoke_ && !p.given("t_end") ? kSmokeEnd : p.real("t_end")) {
    const std::string who = "problem 'ringslot': ";
    if (!(pressure_hold_ > pressure_ramp_ && pressure_decay_ > pressure_hold_))
      throw InputError(who + "pressure_ramp < pressure_hold < pressure_decay required (got " +
                       format_param(pressure_ramp_) + ", " + format_param(pressure_hold_) + ", " +
                       format_param(pressure_decay_) + " s)");
    // Mesh: n_r elements across each ring (width w), n_g around each gore (even: the gore
    // centreline is a fold line of the mesh); the default 0.08 m gives 2 × 4.
    ring_width_ = (0.5 * kDiameter - 0.5 * vent_diameter_) / (kRings + (kRings - 1) / kRingSlotRatio);
    slot_width_ = ring_width_ / kRingSlotRatio;
    n_r_ = std::max(1, static_cast<int>(std::lround(ring_width_ / mesh_size_)));
    const double gore_width = pi * kDiameter / kGores;  // at the skirt
    n_g_ = 2 * std::max(1, static_cast<int>(std::lround(gore_width / (2 * mesh_size_))));
    phi_ = pi / kGores;  // flat half-gore angle 2π/56
    alpha_s_ = seam_cone_angle(fold_ratio_, phi_);
    alpha_c_ = fold_ratio_ * alpha_s_;
    const double R = 0.5 * kDiameter, skirt_radius = R * std::sin(alpha_s_);
    if (!(line_length_ > skirt_radius))
      throw InputError(who + "line_length (" + format_param(line_length_) +
                       " m) must exceed the radius of the folded skirt (" + format_param(skirt_radius) + " m)");
  }

  std::string_view name() const override { return "ringslot"; }

  std::unique_ptr<Model> make_model() const override { return std::make_unique<StructuralModel>(scene()); }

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
    s.t0 = 0;
    s.t_end = t_end_;
    s.dt = kDt;
    s.output_every = 0.01;
    // Figs. 11–12: every 0.03 s over the first second; then every 0.25 s (descent, Fig. 14).
    for (int k = 0; k * 0.03 < std::min(1.0, t_end_) + 1e-9; ++k) s.snapshot_times.push_back(k * 0.03);
    for (double t = 1.25; t < t_end_ + 1e-9; t += 0.25) s.snapshot_times.push_back(t);
    return s;
  }

  std::vector<Probe> probes() const override {
    const Layout L = layout();
    return {{"payload", L.payload}, {"node_A", L.apex}};
  }

  IntegratorChoice default_integrator() const override {
    return {"newmark", {{"gamma", "0.6"}}, "paper Sec. III: Newmark alpha > 1/2 damps the slack/taut line kinks"};
  }

  ParamSet describe() const override {
    ParamSet d = params_;
    d["problem"] = "ringslot";
    d["mesh_size"] = format_param(mesh_size_);
    d["line_segments"] = std::to_string(line_segments_);
    d["t_end"] = format_param(t_end_);
    d["elements_across_ring"] = std::to_string(n_r_);
    d["elements_around_gore"] = std::to_string(n_g_);
    d["ring_width"] = format_param(ring_width_);
    d["slot_width"] = format_param(slot_width_);
    d["seam_cone_half_angle_deg"] = format_param(alpha_s_ * 180 / pi);
    d["centreline_cone_half_angle_deg"] = format_param(alpha_c_ * 180 / pi);
    d["nominal_diameter"] = format_param(kDiameter);
    d["gores"] = std::to_string(kGores);
    d["rings"] = std::to_string(kRings);
    d["tape_drag_width"] = format_param(kTapeWidth);
    return d;
  }

private:
  static constexpr double kSmokeMeshSize = 0.16;  // 1 element across each ring, 2 around each gore
  static constexpr double kSmokeEnd = 0.25;        // s
  static constexpr double kDt = 1e-3;              // s

  /// Node positions (flat reference and folded start) and the special nodes.
  struct Layout {
    std::vector<Vec3> flat, folded;
    std::vector<double> row_radius;  ///< flat radius of each canopy node row
    int around = 0;                  ///< canopy nodes around = 28 n_g
    int apex = 0, confluence = 0, payload = 0, riser_mid = 0;
    int node(int row, int k) const { return row * around + (k % around); }
    /// Interior node e (1 … segments−1) of suspension line g.
    int line_node(int g, int e, int segments) const { return payload + 2 + g * (segments - 1) + (e - 1); }
  };

  Layout layout() const {
    Layout L;
    const double R = 0.5 * kDiameter, rv = 0.5 * vent_diameter_;
    for (int j = 0; j < kRings; ++j)
      for (int i = 0; i <= n_r_; ++i) L.row_radius.push_back(rv + j * (ring_width_ + slot_width_) + i * ring_width_ / n_r_);
    L.row_radius.back() = R;
    L.around = kGores * n_g_;
    const int half = n_g_ / 2;  // elements per half gore
    // Axis along +x: payload at the origin, riser and lines along +x, the apex O of both cones
    // (the vent centre) furthest downstream. Generator m (flat angle mφ, a seam for even m, a
    // centreline for odd m) folds onto D_m = (−cos α_m, sin α_m cos mφ, sin α_m sin mφ).
    const double skirt_axial = R * std::cos(alpha_s_);
    const double line_axial = std::sqrt(line_length_ * line_length_ - std::pow(R * std::sin(alpha_s_), 2));
    const Vec3 O(riser_length_ + line_axial + skirt_axial, 0, 0);
    auto generator = [&](int m) {
      const double a = (m % 2 == 0) ? alpha_s_ : alpha_c_;
      return Vec3(-std::cos(a), std::sin(a) * std::cos(m * phi_), std::sin(a) * std::sin(m * phi_));
    };
    // The cut pattern lies in the plane x = x_O (normal +x, away from the payload: the outward
    // pressure direction). Half gore m (flat angles [mφ, (m+1)φ]) is moved rigidly onto the plane
    // of D_m and D_{m+1}: a flat point r (cos β t_m + sin β t_m⊥) goes to O + r (cos β D_m + sin β
    // P_m), P_m = (D_{m+1} − cos φ D_m)/sin φ, a proper rotation (normal t_m × t_m⊥ ↦ D_m × P_m).
    // It preserves every distance within the half gore, so the fold is strain-free; pieces agree
    // on their shared generators.
    for (std::size_t row = 0; row < L.row_radius.size(); ++row) {
      const double r = L.row_radius[row];
      for (int k = 0; k < L.around; ++k) {
        const double theta = 2 * pi * k / L.around;
        L.flat.push_back(O + r * Vec3(0, std::cos(theta), std::sin(theta)));
        const int m = std::min(k / half, 2 * kGores - 1);
        const double beta = 2 * pi * (k - m * half) / L.around;
        const Vec3 Dm = generator(m), Dn = generator(m + 1);
        const Vec3 Pm = (Dn - std::cos(phi_) * Dm) / std::sin(phi_);
        L.folded.push_back(O + r * (std::cos(beta) * Dm + std::sin(beta) * Pm));
      }
    }
    auto add = [&](const Vec3& x) {
      L.flat.push_back(x);
      L.folded.push_back(x);
      return static_cast<int>(L.flat.size()) - 1;
    };
    L.apex = add(O);
    L.payload = add(Vec3::Zero());
    L.confluence = add(Vec3(riser_length_, 0, 0));
    // Suspension lines straight from the skirt end of each radial to the confluence; riser.
    const int skirt_row = static_cast<int>(L.row_radius.size()) - 1;
    for (int g = 0; g < kGores; ++g) {
      const Vec3 a = L.folded[L.node(skirt_row, g * n_g_)], b = L.folded[L.confluence];
      for (int e = 1; e < line_segments_; ++e) add(a + (b - a) * (static_cast<double>(e) / line_segments_));
    }
    L.riser_mid = add(0.5 * (L.folded[L.confluence] + L.folded[L.payload]));
    return L;
  }

  Scene scene() const {
    const Layout L = layout();
    Scene s;
    s.membrane_properties.push_back({"fabric", kE, kNu, kThickness, kDensity, nullptr});
    const double cord = std::sqrt(4 * kCableArea / pi);
    s.cable_properties.push_back({"tape", kE * kCableArea, kDensity * kCableArea, kTapeWidth, kCableDragCoefficient});
    s.cable_properties.push_back({"line", kE * kCableArea, kDensity * kCableArea, cord, kCableDragCoefficient});
    // The riser carries all 28 lines: the lines continued to the payload as one bundle (28 A).
    s.cable_properties.push_back({"riser", kGores * kE * kCableArea, kGores * kDensity * kCableArea,
                                  std::sqrt(kGores) * cord, kCableDragCoefficient});
    enum { kTape = 0, kLine = 1, kRiser = 2 };
    const int rows = static_cast<int>(L.row_radius.size());
    const int n_g = n_g_;

    auto flat_cable = [&](int a, int b, int prop) {
      s.cables.push_back({{a, b}, prop, (L.flat[b] - L.flat[a]).norm(), -1});
    };
    // Membranes: quadrilaterals (radial, around) ordered counter-clockwise about +x.
    for (int j = 0; j < kRings; ++j)
      for (int i = 0; i < n_r_; ++i) {
        const int row = j * (n_r_ + 1) + i;
        for (int k = 0; k < L.around; ++k)
          s.membranes.push_back({{L.node(row, k), L.node(row + 1, k), L.node(row + 1, k + 1), L.node(row, k + 1)}, 0});
      }
    // Radial tapes along the 28 seams, vent to skirt, crossing the slots.
    for (int g = 0; g < kGores; ++g)
      for (int row = 0; row + 1 < rows; ++row) flat_cable(L.node(row, g * n_g), L.node(row + 1, g * n_g), kTape);
    // Vent band, skirt band and (optionally) the tapes along the other ring edges.
    for (int row = 0; row < rows; ++row) {
      const bool band = row == 0 || row == rows - 1;
      const bool edge = row % (n_r_ + 1) == 0 || row % (n_r_ + 1) == n_r_;
      if (!(band || (edge && edge_tapes_))) continue;
      for (int k = 0; k < L.around; ++k) flat_cable(L.node(row, k), L.node(row, k + 1), kTape);
    }
    // Vent lines: each radial continued across the vent to the apex node (cut r_vent; in the
    // fold the apex is the cone apex, on every seam generator, so they are strain-free too).
    for (int g = 0; g < kGores; ++g) s.cables.push_back({{L.node(0, g * n_g), L.apex}, kLine, 0.5 * vent_diameter_, -1});
    // Suspension lines at their cut length, line_segments elements each; the riser, two.
    for (int g = 0; g < kGores; ++g) {
      int prev = L.node(rows - 1, g * n_g);
      for (int e = 1; e <= line_segments_; ++e) {
        const int next = e < line_segments_ ? L.line_node(g, e, line_segments_) : L.confluence;
        s.cables.push_back({{prev, next}, kLine, line_length_ / line_segments_, -1});
        prev = next;
      }
    }
    s.cables.push_back({{L.confluence, L.riser_mid}, kRiser, 0.5 * riser_length_, -1});
    s.cables.push_back({{L.riser_mid, L.payload}, kRiser, 0.5 * riser_length_, -1});
    s.nodes = L.flat;
    s.point_masses.push_back({L.payload, payload_mass_, payload_drag_area_});
    PressureGroup g;
    g.name = "canopy";
    for (int e = 0; e < static_cast<int>(s.membranes.size()); ++e) g.membranes.push_back(e);
    g.pressure = pressure_;
    g.factor = TimeFunction({0.0, pressure_ramp_, pressure_hold_, pressure_decay_},
                            {0.0, 1.0, 1.0, pressure_descent_ / pressure_}, "ringslot pressure");
    s.pressure_groups.push_back(std::move(g));
    s.gravity = Vec3(0, 0, -kG);
    s.air.density = kAirDensity;
    s.damping.eta = TimeFunction({0.0, 3.0, 4.0}, {eta_, eta_, 0.0}, "ringslot eta");
    s.damping.lambda = lambda_;
    return s;
  }

  ParamSet params_;
  bool smoke_;
  double mesh_size_, eta_, lambda_, payload_mass_, payload_drag_area_, speed_, vent_diameter_, line_length_,
      riser_length_;
  int line_segments_;
  double pressure_, pressure_descent_, pressure_ramp_, pressure_hold_, pressure_decay_, fold_ratio_;
  bool edge_tapes_;
  double t_end_;
  double ring_width_ = 0, slot_width_ = 0, phi_ = 0, alpha_s_ = 0, alpha_c_ = 0;
  int n_r_ = 0, n_g_ = 0;
};

}  // namespace

void register_ringslot_problem(Registry<Problem>& r) {
  using S = ParamSpec;
  r.add("ringslot",
        {S::real("mesh_size", 0.08, 0.01, 0.5, "element size (m): round(w/h) across each ring, 2 round(pi D0/(56 h)) "
                                             "around each gore; 0.08 gives 2 x 4")
             .open_min(),
         S::boolean("smoke", false, "coarse, short variant: mesh_size 0.16 (1 x 2), 2 elements per line, t_end 0.25 s"),
         S::real("eta", 0.2, 0, 100, "mass-proportional damping (1/s), held to 3 s, zero by 4 s"),
         S::real("lambda", 0.0, 0, 1, "stiffness-proportional damping (s)"),
         S::real("payload_mass", 20.0, 0, 1e4, "payload mass (kg)").open_min(),
         S::real("payload_drag_area", 0.5, 0, 100, "payload C_D S (m^2)"),
         S::real("speed", 30.0, 0, 200, "initial speed of every node along -x (m/s)"),
         S::real("vent_diameter", 0.3, 0, 1.0, "vent diameter (m)").open_min(),
         S::real("line_length", 3.0, 0, 100, "cut length of each suspension line (m)").open_min(),
         S::real("riser_length", 1.0, 0, 100, "cut length of the riser, confluence to payload (m)").open_min(),
         S::integer("line_segments", 4, 1, 100, "cable elements per suspension line"),
         S::real("pressure", 300.0, 0, 1e5, "opening pressure (Pa)").open_min(),
         S::real("pressure_descent", 60.0, 0, 1e5, "pressure in descent (Pa)"),
         S::real("pressure_ramp", 0.05, 0, 10, "pressure rises 0 -> pressure over [0, pressure_ramp] (s)").open_min(),
         S::real("pressure_hold", 0.5, 0, 100, "pressure held until this time (s)").open_min(),
         S::real("pressure_decay", 1.5, 0, 100, "pressure_descent reached at this time (s)").open_min(),
         S::real("fold_ratio", 0.35, 0, 1, "folded bundle: centreline cone angle / seam cone angle").open_min().open_max(),
         S::boolean("edge_tapes", true, "tapes along every ring edge (the vent and skirt bands always)"),
         S::real("t_end", 8.0, 0, 1000, "end time (s)").open_min()},
        [](const ResolvedParams& p) { return std::make_unique<RingSlot>(p); },
        "ring-slot round canopy (28 gores, 7 rings) inflating from a folded bundle at 30 m/s (problems.md C)");
}

}  // namespace para
