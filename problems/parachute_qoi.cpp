#include "parachute_qoi.hpp"

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "para/fe/scene_measures.hpp"
#include "para/fe/structural_model.hpp"

namespace para {

namespace {

/// One opening signal (time to 90 % of its largest value), the peak force of one cable group, and
/// QoIs of the payload's final velocity.
class ParachuteQoi final : public QoiTracker {
 public:
  using Signal = std::function<double(const Eigen::Matrix3Xd& x)>;
  struct FinalVelocity {
    std::string name, unit, definition;
    std::function<double(const Vec3& v)> measure;
  };
  ParachuteQoi(const StructuralModel& m, int payload, std::string opening_name,
               std::string opening_definition, Signal opening, std::string force_name,
               std::string force_definition, const std::string& group, std::vector<FinalVelocity> finals)
      : m_(m),
        payload_(payload),
        opening_name_(std::move(opening_name)),
        opening_definition_(std::move(opening_definition)),
        opening_(std::move(opening)),
        force_name_(std::move(force_name)),
        force_definition_(std::move(force_definition)),
        group_(cable_group(m, group)),
        finals_(std::move(finals)) {}

  void sample(const State& s) override {
    m_.positions(s.t, s.u, x_);
    opening_series_.add(s.t, opening_(x_));
    m_.cable_axial_forces(s.t, s.u, force_);
    peak_.add(s.t, max_over(force_, group_));
    m_.nodal_motion(s.t, s.u, s.v, nullptr, &v_);
    v_payload_ = v_.col(payload_);
  }

  std::vector<QoiValue> values() const override {
    std::vector<QoiValue> out{
        {opening_name_, first_reach_time(opening_series_, 0.9), "s", opening_definition_},
        {force_name_, peak_.value, "N", force_definition_}};
    for (const FinalVelocity& f : finals_)
      out.push_back({f.name, opening_series_.t.empty() ? NAN : f.measure(v_payload_), f.unit, f.definition});
    return out;
  }

 private:
  const StructuralModel& m_;
  int payload_;
  std::string opening_name_, opening_definition_;
  Signal opening_;
  std::string force_name_, force_definition_;
  const std::vector<int>& group_;
  std::vector<FinalVelocity> finals_;
  SampledSignal opening_series_;
  Peak peak_;
  Eigen::Matrix3Xd x_, v_;
  Vec force_;
  Vec3 v_payload_ = Vec3::Zero();
};

std::vector<int> all_membranes(const StructuralModel& m) {
  std::vector<int> e(m.scene().membranes.size());
  for (std::size_t k = 0; k < e.size(); ++k) e[k] = static_cast<int>(k);
  return e;
}

double horizontal(const Vec3& v) {
  return std::hypot(v.x(), v.y());
}

const StructuralModel& structural(const Model& model) {
  return dynamic_cast<const StructuralModel&>(model);
}

}  // namespace

std::unique_ptr<QoiTracker> make_cross_qoi(const Model& model, int payload) {
  const StructuralModel& m = structural(model);
  const std::vector<int> canopy = all_membranes(m);
  return std::make_unique<ParachuteQoi>(
      m, payload, "opening_time",
      "first time the canopy's area projected on the horizontal plane reaches 90 % of its largest value",
      [&m, canopy](const Eigen::Matrix3Xd& x) { return projected_area(m, x, canopy, Vec3::UnitZ()); },
      "peak_line_tension", "largest suspension-line force over the outputs", "suspension_lines",
      std::vector<ParachuteQoi::FinalVelocity>{
          {"descent_speed", "m/s", "-v_z of the payload at the end", [](const Vec3& v) { return -v.z(); }}});
}

std::unique_ptr<QoiTracker> make_parafoil_qoi(const Model& model, int payload) {
  const StructuralModel& m = structural(model);
  std::vector<int> pressurised;
  for (const PressureGroup& g : m.scene().pressure_groups)
    pressurised.insert(pressurised.end(), g.membranes.begin(), g.membranes.end());
  return std::make_unique<ParachuteQoi>(
      m, payload, "inflation_time",
      "first time the volume enclosed by the pressurised surfaces and the symmetry plane reaches 90 % of its "
      "largest value",
      [&m, pressurised](const Eigen::Matrix3Xd& x) { return volume_with_symmetry_plane(m, x, pressurised); },
      "peak_riser_tension", "largest riser force over the outputs", "riser",
      std::vector<ParachuteQoi::FinalVelocity>{
          {"glide_speed", "m/s", "horizontal speed of the payload at the end", horizontal},
          {"glide_ratio", "1", "horizontal over descent speed of the payload at the end",
           [](const Vec3& v) { return horizontal(v) / -v.z(); }}});
}

std::unique_ptr<QoiTracker> make_ringslot_qoi(const Model& model, int payload, int apex) {
  const StructuralModel& m = structural(model);
  std::vector<int> canopy_nodes;
  std::vector<bool> seen(m.n_nodes(), false);
  for (const MembraneElement& e : m.scene().membranes)
    for (int n : e.nodes)
      if (!seen[n]) seen[n] = true, canopy_nodes.push_back(n);
  return std::make_unique<ParachuteQoi>(
      m, payload, "inflation_time",
      "first time the canopy's width across the payload-apex axis reaches 90 % of its largest value",
      [canopy_nodes, apex, payload](const Eigen::Matrix3Xd& x) {
        return width_across_axis(x, canopy_nodes, apex, payload);
      },
      "peak_line_tension", "largest suspension-line force over the outputs", "suspension_lines",
      std::vector<ParachuteQoi::FinalVelocity>{
          {"path_angle", "deg", "angle of the payload's velocity below the horizontal at the end",
           [](const Vec3& v) { return std::atan2(-v.z(), horizontal(v)) * 180 / std::numbers::pi; }}});
}

}  // namespace para
