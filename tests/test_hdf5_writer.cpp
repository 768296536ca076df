// The HDF5 run file and its XDMF sidecar: a small demo canopy run through the real run loop
// with Newmark, read back with Hdf5Reader and compared with independent computations (the
// model's positions, the run's ledger and states captured beside the writer). Also a run that
// fails, a writer destroyed without end(), a process killed after an output, an unwritable
// path, the XDMF checked by python3's xml.etree against the .h5, and studies/plot_run.py.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "demo_scene.hpp"
#include "para/fe/structural_model.hpp"
#include "para/io/hdf5_reader.hpp"
#include "para/io/hdf5_writer.hpp"
#include "para/io/xdmf.hpp"
#include "para/run.hpp"
#include "para/version_stamp.hpp"  // generated at build time
#include "register.hpp"

namespace para {
namespace {

namespace fs = std::filesystem;

/// A fresh directory under the system temporary directory, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("parabench-h5-" + std::to_string(::getpid()) + "-" +
                                         std::to_string(counter++) + "-" + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

constexpr int cells = 2;
constexpr int payload_node = (cells + 1) * (cells + 1);        // demo scene: the node after the canopy grid
constexpr int node_a = (cells / 2) * (cells + 1) + cells / 2;  // canopy centre
constexpr double t_end = 0.2, dt = 0.01, output_every = 0.02;
constexpr long n_outputs = 11;  // t_end / output_every + 1

/// The demo canopy with the centre node held in x and y (so that constrained components appear).
Scene test_scene() {
  Scene s = demo_scene({.cells = cells});
  s.fixed.assign(s.nodes.size(), {false, false, false});
  s.fixed[node_a] = {true, true, false};
  CableGroup all{"all_cables", {}, true};
  for (int k = 0; k < static_cast<int>(s.cables.size()); ++k) all.cables.push_back(k);
  s.cable_groups.push_back(std::move(all));
  return s;
}

RunControl control() {
  RunControl c;
  c.t_end = t_end;
  c.dt = dt;
  c.output_every = output_every;
  return c;
}

State at_rest(const Model& m) {
  const int n = m.n_dofs();
  return {0.0, Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
}

std::map<std::string, int> probes() {
  return {{"payload", payload_node}, {"node_A", node_a}};
}

/// The ledger's values at one output.
struct LedgerRow {
  double t = 0, ke = 0, se = 0, ext = 0, drag = 0, damp = 0, act = 0, balance = 0, error = 0;
  static LedgerRow of(double t, const EnergyLedger& e) {
    return {t,          e.kinetic(), e.strain(),  e.w_ext(),       e.w_drag(),
            e.w_damp(), e.w_act(),   e.balance(), e.energy_error()};
  }
};

/// Forwards to the writer and records, independently of it, what the run loop handed out.
class Tee final : public RunObserver {
 public:
  explicit Tee(Hdf5Writer* w, int throw_after = -1) : w_(w), throw_after_(throw_after) {}
  void output(const State& s, const StepResult& r, const StepStats& st, const EnergyLedger& e) override {
    if (w_) w_->output(s, r, st, e);
    states.push_back(s);
    rows.push_back(LedgerRow::of(s.t, e));
    newton.push_back(st.newton_iters);
    if (static_cast<int>(states.size()) == throw_after_) throw std::runtime_error("stopped by the test");
  }
  void end(const State& s, const RunSummary& sum, const EnergyLedger& e) override {
    final_row = LedgerRow::of(s.t, e);
    summary = sum;
    if (w_) w_->end(s, sum, e);
  }
  std::vector<State> states;
  std::vector<LedgerRow> rows;
  std::vector<int> newton;
  LedgerRow final_row;
  RunSummary summary;

 private:
  Hdf5Writer* w_;
  int throw_after_;
};

/// Delegates to a model but returns Fatal from every residual evaluated after t_bad.
class FailingModel final : public Model {
 public:
  FailingModel(const Model& inner, double t_bad) : inner_(inner), t_bad_(t_bad) {}
  int n_dofs() const override { return inner_.n_dofs(); }
  const SparsityPattern& pattern() const override { return inner_.pattern(); }
  void mass(PatternMatrix& M) const override { inner_.mass(M); }
  void lumped_mass(Vec& m) const override { inner_.lumped_mass(m); }
  Status residual(double t, const Vec& u, const Vec& v, const Vec& a, Vec& r) const override {
    return t > t_bad_ ? Status::Fatal : inner_.residual(t, u, v, a, r);
  }
  Status jacobian(double t, const Vec& u, const Vec& v, const Vec& a, JacobianCoeffs c,
                  PatternMatrix& J) const override {
    return inner_.jacobian(t, u, v, a, c, J);
  }
  Status residual_and_jacobian(double t, const Vec& u, const Vec& v, const Vec& a, JacobianCoeffs c, Vec& r,
                               PatternMatrix& J) const override {
    return t > t_bad_ ? Status::Fatal : inner_.residual_and_jacobian(t, u, v, a, c, r, J);
  }
  void energy_parts(double t, const Vec& u, const Vec& v, EnergyParts& e) const override {
    inner_.energy_parts(t, u, v, e);
  }
  std::vector<double> schedule_breakpoints() const override { return inner_.schedule_breakpoints(); }

 private:
  const Model& inner_;
  double t_bad_;
};

/// One complete run written to `file`; returns the Tee (captured states, ledger, summary) and
/// the final state.
struct Completed {
  Tee tee{nullptr};
  State final_state;
};

Completed run_to_file(const StructuralModel& model, const fs::path& file, SnapshotOptions snaps = {},
                      const Model* run_model = nullptr) {
  auto integ = integrators().make("newmark", {});
  Completed out;
  State s = at_rest(model);
  EXPECT_EQ(integ->init(run_model ? *run_model : model, s), Status::Ok);
  const RunControl c = control();
  Hdf5Writer writer(file, make_run_info("demo", {{"cells", std::to_string(cells)}}, *integ, c), model,
                    probes(), snaps);
  out.tee = Tee(&writer);
  run(run_model ? *run_model : model, *integ, s, c, &out.tee);
  EXPECT_TRUE(writer.closed());
  out.final_state = s;
  return out;
}

std::vector<std::size_t> dims(std::initializer_list<std::size_t> d) {
  return d;
}

// --- the run file --------------------------------------------------------------------------

TEST(Hdf5Writer, RunAttributesHoldParametersVersionsAndTheSummary) {
  TempDir dir;
  const StructuralModel model(test_scene());
  const Completed r = run_to_file(model, dir / "run.h5");
  ASSERT_EQ(r.tee.summary.status, Status::Ok) << r.tee.summary.reason;

  const ParamSet a = read_run_attributes(dir / "run.h5");
  EXPECT_EQ(a.at("status"), "ok");
  EXPECT_EQ(a.at("reason"), "");
  EXPECT_EQ(a.at("problem"), "demo");
  EXPECT_EQ(a.at("problem.cells"), "2");
  EXPECT_EQ(a.at("integrator"), "newmark");
  EXPECT_EQ(a.at("integrator.gamma"), "0.5");  // Newmark defaults: γ = ½, β = ¼(½ + γ)² = ¼
  EXPECT_EQ(a.at("integrator.beta"), "0.25");
  EXPECT_EQ(a.at("integrator.linear_solver"), "auto");
  EXPECT_EQ(a.at("integrator.linear_solver_used"), "klu");  // a 2-cell scene: far below MUMPS's size
  EXPECT_EQ(a.at("run.dt"), "0.01");
  EXPECT_EQ(a.at("run.t_end"), "0.2");
  EXPECT_EQ(a.at("software.parabench"), PARA_VERSION_STRING);
  EXPECT_EQ(a.at("software.git_revision"), PARA_GIT_REVISION_STRING);
  EXPECT_TRUE(std::regex_match(a.at("software.git_revision"), std::regex("[0-9a-f]{12}(-dirty)?|unknown")))
      << a.at("software.git_revision");
  EXPECT_EQ(a.at("software.hdf5").substr(0, 5), "1.10.");
  EXPECT_EQ(a.at("software.eigen").substr(0, 4), "3.4.");
  EXPECT_FALSE(a.at("software.sundials").empty());
  EXPECT_EQ(std::stol(a.at("steps")), r.tee.summary.steps);
  EXPECT_EQ(std::stol(a.at("rejected")), r.tee.summary.rejected);
  EXPECT_EQ(std::stol(a.at("outputs")), n_outputs);
  EXPECT_EQ(std::stol(a.at("total.newton_iters")), r.tee.summary.totals.newton_iters);
  const Hdf5Reader h5(dir / "run.h5");
  EXPECT_DOUBLE_EQ(h5.attribute_real("/run", "t_final"), t_end);
  EXPECT_DOUBLE_EQ(h5.attribute_real("/run", "max_energy_error"), r.tee.summary.max_energy_error);
  EXPECT_EQ(h5.attribute("/probes/payload", "node"), std::to_string(payload_node));
}

TEST(Hdf5Writer, DatasetShapesFollowTheOutputScheduleAndTheMesh) {
  TempDir dir;
  const StructuralModel model(test_scene());
  const Completed r = run_to_file(model, dir / "run.h5");
  const Hdf5Reader h5(dir / "run.h5");
  const Scene& sc = model.scene();
  const std::size_t n = sc.nodes.size(), k = n_outputs;
  std::size_t tris = 0, quads = 0;
  for (const auto& m : sc.membranes) (m.nodes.size() == 3 ? tris : quads)++;
  ASSERT_GT(tris, 0u);
  ASSERT_GT(quads, 0u);

  EXPECT_EQ(h5.shape("/mesh/x0"), dims({n, 3}));
  EXPECT_EQ(h5.shape("/mesh/tri"), dims({tris, 3}));
  EXPECT_EQ(h5.shape("/mesh/quad"), dims({quads, 4}));
  EXPECT_EQ(h5.shape("/mesh/cable"), dims({sc.cables.size(), 2}));
  for (const char* p : {"/probes/payload", "/probes/node_A"}) {
    EXPECT_EQ(h5.shape(std::string(p) + "/t"), dims({k}));
    EXPECT_EQ(h5.shape(std::string(p) + "/x"), dims({k, 3}));
    EXPECT_EQ(h5.shape(std::string(p) + "/v"), dims({k, 3}));
  }
  EXPECT_EQ(h5.shape("/snapshots/t"), dims({k}));
  for (const char* d : {"/snapshots/u", "/snapshots/v", "/snapshots/x"})
    EXPECT_EQ(h5.shape(d), dims({k, n, 3}));
  for (const char* d : {"t", "newton_iters", "residual_evals", "jacobian_evals", "factorizations",
                        "linear_iters", "rejected", "t_assembly", "t_factor", "t_solve"})
    EXPECT_EQ(h5.shape(std::string("/stats/") + d), dims({k})) << d;
  for (const char* d : {"t", "KE", "SE", "W_ext", "W_drag", "W_damp", "W_act", "balance", "error"})
    EXPECT_EQ(h5.shape(std::string("/energy/") + d), dims({k})) << d;

  // Mesh content against the scene, 0-based.
  const MatX x0 = h5.matrix("/mesh/x0");
  for (std::size_t i = 0; i < n; ++i)
    EXPECT_EQ((x0.row(static_cast<Eigen::Index>(i)).transpose() - sc.nodes[i]).norm(), 0);
  const MatX cable = h5.matrix("/mesh/cable");
  for (std::size_t e = 0; e < sc.cables.size(); ++e) {
    EXPECT_EQ(cable(static_cast<Eigen::Index>(e), 0), sc.cables[e].nodes[0]);
    EXPECT_EQ(cable(static_cast<Eigen::Index>(e), 1), sc.cables[e].nodes[1]);
  }
  // Output times k·output_every, and the per-output work adds up to the run's totals.
  const std::vector<double> t = h5.read("/stats/t");
  for (std::size_t i = 0; i < k; ++i) EXPECT_NEAR(t[i], static_cast<double>(i) * output_every, 1e-14) << i;
  long newton = 0;
  for (const long long x : h5.read_int("/stats/newton_iters")) newton += x;
  EXPECT_EQ(newton, r.tee.summary.totals.newton_iters);
  EXPECT_GT(newton, 0);
  const std::vector<long long> per_output = h5.read_int("/stats/newton_iters");
  ASSERT_EQ(per_output.size(), r.tee.newton.size());
  for (std::size_t i = 0; i < k; ++i) EXPECT_EQ(per_output[i], r.tee.newton[i]);
}

TEST(Hdf5Writer, ProbesEqualSnapshotsAndTheModelsPositions) {
  TempDir dir;
  const StructuralModel model(test_scene());
  const Completed r = run_to_file(model, dir / "run.h5");
  const Hdf5Reader h5(dir / "run.h5");
  const MatX x0 = h5.matrix("/mesh/x0");
  const std::vector<double> st = h5.read("/snapshots/t");
  const std::vector<long long> so = h5.read_int("/snapshots/output");
  ASSERT_EQ(st.size(), static_cast<std::size_t>(n_outputs));
  for (const auto& [name, node] : probes()) {
    const std::string g = "/probes/" + name;
    const MatX px = h5.matrix(g + "/x"), pv = h5.matrix(g + "/v");
    const std::vector<double> pt = h5.read(g + "/t");
    for (std::size_t i = 0; i < st.size(); ++i) {
      const auto row = static_cast<Eigen::Index>(so[i]);
      EXPECT_EQ(pt[static_cast<std::size_t>(row)], st[i]);
      const MatX u = h5.slice("/snapshots/u", i), v = h5.slice("/snapshots/v", i),
                 x = h5.slice("/snapshots/x", i);
      EXPECT_LE((x0.row(node) + u.row(node) - px.row(row)).norm(), 1e-14) << name << " " << i;
      EXPECT_LE((x.row(node) - px.row(row)).norm(), 1e-14) << name << " " << i;
      EXPECT_LE((v.row(node) - pv.row(row)).norm(), 0) << name << " " << i;
      // Against the state the run loop handed out at that output.
      Eigen::Matrix3Xd xs;
      model.positions(r.tee.states[static_cast<std::size_t>(row)].t,
                      r.tee.states[static_cast<std::size_t>(row)].u, xs);
      EXPECT_LE((xs.col(node).transpose() - px.row(row)).norm(), 1e-12 * (1 + xs.col(node).norm()));
    }
    // At the final state returned by run().
    Eigen::Matrix3Xd xf;
    model.positions(r.final_state.t, r.final_state.u, xf);
    const Eigen::Index last = px.rows() - 1;
    EXPECT_LE((xf.col(node).transpose() - px.row(last)).norm(), 1e-12 * xf.col(node).norm()) << name;
    for (int c = 0; c < 3; ++c) {
      const int d = model.dofs().dof(node, c);
      EXPECT_EQ(pv(last, c), d < 0 ? 0.0 : r.final_state.v[d]) << name << " " << c;
    }
  }
  // The payload moved; the constrained components of node A stayed at their prescribed 0.
  const MatX pay = h5.matrix("/probes/payload/x");
  EXPECT_GT((pay.row(pay.rows() - 1) - pay.row(0)).norm(), 1e-4);
  const MatX av = h5.matrix("/probes/node_A/v");
  const MatX ax = h5.matrix("/probes/node_A/x");
  for (Eigen::Index i = 0; i < av.rows(); ++i) {
    EXPECT_EQ(av(i, 0), 0.0);
    EXPECT_EQ(av(i, 1), 0.0);
    EXPECT_EQ(ax(i, 0), x0(node_a, 0));
    EXPECT_EQ(ax(i, 1), x0(node_a, 1));
  }
  EXPECT_NE(av(av.rows() - 1, 2), 0.0);
  const MatX u_last = h5.slice("/snapshots/u", st.size() - 1);
  EXPECT_EQ(u_last(node_a, 0), 0.0);
  EXPECT_EQ(u_last(node_a, 1), 0.0);
}

TEST(Hdf5Writer, CableMembraneAndReactionSeriesFollowTheStates) {
  TempDir dir;
  const StructuralModel model(test_scene());
  const Completed r = run_to_file(model, dir / "run.h5");
  const Hdf5Reader h5(dir / "run.h5");
  const auto& states = r.tee.states;
  ASSERT_EQ(states.size(), static_cast<std::size_t>(n_outputs));
  const std::string g = "/cables/groups/all_cables/";
  EXPECT_EQ(h5.shape(g + "max_tension"), dims({n_outputs}));
  const auto ends = h5.read_int(g + "end_elements");
  const std::size_t n_lines = ends.size() / 2;
  EXPECT_EQ(h5.shape(g + "end_tension"), dims({n_outputs, 2 * n_lines}));
  const std::vector<double> t = h5.read("/cables/t"), max_t = h5.read(g + "max_tension"),
                            end_t = h5.read(g + "end_tension"),
                            fractions = h5.read("/membranes/area_fraction"), sums = h5.read("/reactions/sum");
  Vec N;
  double peak = 0;
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_EQ(t[k], states[k].t);
    model.cable_axial_forces(states[k].t, states[k].u, N);
    EXPECT_EQ(max_t[k], N.maxCoeff()) << k;
    peak = std::max(peak, N.maxCoeff());
    for (std::size_t l = 0; l < 2 * n_lines; ++l) EXPECT_EQ(end_t[k * 2 * n_lines + l], N[ends[l]]);
    EXPECT_NEAR(fractions[3 * k] + fractions[3 * k + 1] + fractions[3 * k + 2], 1.0, 1e-12);
    // Node A is held in x and y only: the reaction's z component is zero.
    EXPECT_EQ(sums[3 * k + 2], 0.0);
  }
  EXPECT_GT(peak, 0.0);
  EXPECT_EQ(h5.attribute_real("/run", "peak_tension.all_cables"), peak);
  EXPECT_EQ(h5.attribute_real(g, "peak_tension"), peak);
  EXPECT_EQ(h5.read_int("/reactions/nodes"), (std::vector<long long>{node_a}));
  // Snapshots: the tension of every cable at the snapshot's state (u from the file).
  const std::vector<double> snap_t = h5.read("/snapshots/t"), tension = h5.read("/snapshots/cable_tension"),
                            u = h5.read("/snapshots/u");
  const std::size_t nc = model.scene().cables.size(), nn = static_cast<std::size_t>(model.n_nodes());
  ASSERT_EQ(tension.size(), snap_t.size() * nc);
  for (std::size_t k = 0; k < snap_t.size(); ++k) {
    Eigen::Matrix3Xd U(3, model.n_nodes());
    std::copy(u.begin() + static_cast<std::ptrdiff_t>(3 * nn * k),
              u.begin() + static_cast<std::ptrdiff_t>(3 * nn * (k + 1)), U.data());
    Vec uf;
    model.dofs().gather(U, uf);
    model.cable_axial_forces(snap_t[k], uf, N);
    for (std::size_t c = 0; c < nc; ++c) EXPECT_EQ(tension[k * nc + c], N[c]);
  }
  EXPECT_EQ(h5.shape("/snapshots/membrane_stress"), dims({snap_t.size(), model.scene().membranes.size(), 2}));
  EXPECT_EQ(h5.shape("/snapshots/membrane_state"), dims({snap_t.size(), model.scene().membranes.size()}));
}

TEST(Hdf5Writer, EnergyColumnsMatchTheLedger) {
  TempDir dir;
  const StructuralModel model(test_scene());
  const Completed r = run_to_file(model, dir / "run.h5");
  const Hdf5Reader h5(dir / "run.h5");
  const LedgerRow& e = r.tee.final_row;
  const std::map<std::string, double> expect = {{"t", e.t},       {"KE", e.ke},           {"SE", e.se},
                                                {"W_ext", e.ext}, {"W_drag", e.drag},     {"W_damp", e.damp},
                                                {"W_act", e.act}, {"balance", e.balance}, {"error", e.error}};
  for (const auto& [name, value] : expect) {
    const std::vector<double> col = h5.read("/energy/" + name);
    ASSERT_EQ(col.size(), static_cast<std::size_t>(n_outputs)) << name;
    EXPECT_EQ(col.back(), value) << name;
  }
  // Every row against the ledger at that output, and KE against ½ vᵀ M v of the final state.
  const std::vector<double> ke = h5.read("/energy/KE"), se = h5.read("/energy/SE"),
                            w = h5.read("/energy/W_ext");
  for (std::size_t i = 0; i < ke.size(); ++i) {
    EXPECT_EQ(ke[i], r.tee.rows[i].ke) << i;
    EXPECT_EQ(se[i], r.tee.rows[i].se) << i;
    EXPECT_EQ(w[i], r.tee.rows[i].ext) << i;
  }
  EnergyParts parts;
  model.energy_parts(r.final_state.t, r.final_state.u, r.final_state.v, parts);
  EXPECT_NEAR(ke.back(), parts.kinetic, 1e-12 * parts.kinetic);
  EXPECT_NEAR(se.back(), parts.strain(), 1e-12 * std::abs(parts.strain()));
  EXPECT_GT(ke.back(), 0);
  EXPECT_GT(w.back(), 0);  // gravity and pressure did work
}

TEST(Hdf5Writer, SnapshotScheduleByCountTimesAndLast) {
  TempDir dir;
  const StructuralModel model(test_scene());
  {  // every 4th output (0, 4, 8) and the last (10)
    run_to_file(model, dir / "a.h5", {.every = 4, .times = {}, .last = true});
    const Hdf5Reader h5(dir / "a.h5");
    EXPECT_EQ(h5.read_int("/snapshots/output"), (std::vector<long long>{0, 4, 8, 10}));
    const std::vector<double> t = h5.read("/snapshots/t");
    ASSERT_EQ(t.size(), 4u);
    EXPECT_NEAR(t[3], t_end, 1e-15);
    EXPECT_EQ(h5.attribute("/run", "snapshots"), "4");
  }
  {  // the first output at or after 0.05 (0.06) and at 0.1 (exactly an output time)
    run_to_file(model, dir / "b.h5", {.every = 0, .times = {0.1, 0.05}, .last = false});
    const Hdf5Reader h5(dir / "b.h5");
    EXPECT_EQ(h5.read_int("/snapshots/output"), (std::vector<long long>{3, 5}));
    const std::vector<double> t = h5.read("/snapshots/t");
    ASSERT_EQ(t.size(), 2u);
    EXPECT_NEAR(t[0], 0.06, 1e-15);
    EXPECT_NEAR(t[1], 0.10, 1e-15);
    EXPECT_EQ(h5.shape("/snapshots/u"), dims({2, model.scene().nodes.size(), 3}));
  }
}

TEST(Hdf5Writer, FatalRunLeavesAReadableFileWithTheReason) {
  TempDir dir;
  const StructuralModel model(test_scene());
  const FailingModel failing(model, 0.105);  // the step 0.10 → 0.11 fails
  const Completed r = run_to_file(model, dir / "fatal.h5", {.every = 2, .times = {}, .last = true}, &failing);
  ASSERT_EQ(r.tee.summary.status, Status::Fatal);
  const Hdf5Reader h5(dir / "fatal.h5");
  EXPECT_EQ(h5.attribute("/run", "status"), "fatal");
  EXPECT_EQ(h5.attribute("/run", "reason"), r.tee.summary.reason);
  EXPECT_NE(h5.attribute("/run", "reason").find("fatal at t = 0.1"), std::string::npos);
  EXPECT_DOUBLE_EQ(h5.attribute_real("/run", "t_final"), 0.1);
  EXPECT_EQ(std::stol(h5.attribute("/run", "steps")), r.tee.summary.steps);
  EXPECT_GE(r.tee.summary.steps, 10);
  // Outputs at 0, 0.02, …, 0.1: six rows everywhere; snapshots 0, 2, 4 and the last output 5.
  for (const char* d : {"/stats/t", "/energy/KE", "/probes/payload/t"}) EXPECT_EQ(h5.shape(d)[0], 6u) << d;
  EXPECT_NEAR(h5.read("/stats/t").back(), 0.1, 1e-15);
  EXPECT_EQ(h5.read_int("/snapshots/output"), (std::vector<long long>{0, 2, 4, 5}));
  Eigen::Matrix3Xd xf;
  model.positions(r.final_state.t, r.final_state.u, xf);
  EXPECT_LE((h5.slice("/snapshots/x", 3).row(payload_node) - xf.col(payload_node).transpose()).norm(), 1e-14);
}

TEST(Hdf5Writer, WriterDestroyedWithoutEndMarksTheRunInterrupted) {
  TempDir dir;
  const StructuralModel model(test_scene());
  const fs::path file = dir / "interrupted.h5";
  bool threw = false;
  try {
    auto integ = integrators().make("newmark", {});
    State s = at_rest(model);
    ASSERT_EQ(integ->init(model, s), Status::Ok);
    Hdf5Writer writer(file, make_run_info("demo", {}, *integ, control()), model, probes(),
                      {.every = 2, .times = {}, .last = true});
    Tee tee(&writer, 4);  // throws after the 4th output (t = 0.06)
    run(model, *integ, s, control(), &tee);
  } catch (const std::runtime_error& e) {
    threw = std::string(e.what()) == "stopped by the test";
  }
  ASSERT_TRUE(threw);
  const Hdf5Reader h5(file);
  EXPECT_EQ(h5.attribute("/run", "status"), "interrupted");
  EXPECT_FALSE(h5.attribute("/run", "reason").empty());
  EXPECT_EQ(h5.shape("/stats/t"), dims({4}));
  EXPECT_EQ(h5.shape("/probes/node_A/x"), dims({4, 3}));
  EXPECT_DOUBLE_EQ(h5.attribute_real("/run", "t_final"), 0.06);
  EXPECT_EQ(h5.read_int("/snapshots/output"), (std::vector<long long>{0, 2, 3}));  // 3: the last output
}

TEST(Hdf5Writer, ProcessKilledAfterAnOutputLeavesAReadableFile) {
  // A child process writes three outputs and dies without closing anything (like SIGKILL right
  // after a flush): the file is readable, still "running", with those three outputs.
  TempDir dir;
  const fs::path file = dir / "killed.h5";
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    try {
      const StructuralModel model(test_scene());
      auto integ = integrators().make("newmark", {});
      State s = at_rest(model);
      if (integ->init(model, s) != Status::Ok) ::_exit(1);
      Hdf5Writer writer(file, make_run_info("demo", {}, *integ, control()), model, probes());
      class Killer final : public RunObserver {
       public:
        explicit Killer(Hdf5Writer& w) : w_(w) {}
        void output(const State& s, const StepResult& r, const StepStats& st,
                    const EnergyLedger& e) override {
          w_.output(s, r, st, e);
          if (w_.outputs() == 3) ::_exit(42);
        }

       private:
        Hdf5Writer& w_;
      } killer(writer);
      run(model, *integ, s, control(), &killer);
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(3);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 42);
  const Hdf5Reader h5(file);
  EXPECT_EQ(h5.attribute("/run", "status"), "running");
  EXPECT_EQ(h5.attribute("/run", "outputs"), "3");
  EXPECT_EQ(h5.shape("/stats/t"), dims({3}));
  EXPECT_EQ(h5.shape("/snapshots/x")[0], 3u);
  EXPECT_NEAR(h5.read("/energy/t").back(), 0.04, 1e-15);
  EXPECT_EQ(h5.matrix("/probes/payload/x").rows(), 3);
}

TEST(Hdf5Writer, BadSetUpThrowsInputErrorNamingTheCause) {
  TempDir dir;
  const StructuralModel model(test_scene());
  const fs::path bad = dir / "no-such-directory" / "run.h5";
  try {
    Hdf5Writer w(bad, {}, model);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW((Hdf5Writer(dir / "p.h5", {}, model, {{"far", model.n_nodes()}})), InputError);
  EXPECT_THROW((Hdf5Writer(dir / "p.h5", {}, model, {{"a/b", 0}})), InputError);
  EXPECT_THROW((Hdf5Writer(dir / "p.h5", RunInfo{{{"status", "x"}}}, model)), InputError);
  EXPECT_THROW(Hdf5Reader(dir / "missing.h5"), InputError);
  { std::ofstream(dir / "not.h5") << "not an HDF5 file\n"; }
  EXPECT_THROW(Hdf5Reader(dir / "not.h5"), InputError);
}

// --- the XDMF sidecar ----------------------------------------------------------------------

/// Runs a command, returns its exit status and standard output.
std::pair<int, std::string> shell(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return {-1, ""};
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = ::pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

bool have_python() {
  return fs::exists("/usr/bin/python3");
}

/// Parses the sidecar with xml.etree and lists what it refers to, one item a line:
///   GRIDS n | TIME value | TOPO n_elements | HDF dims<TAB>file<TAB>path | SLAB dims<TAB>selection.
constexpr const char* xdmf_lister = R"PY(
import sys
import xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.tag == "Xdmf", root.tag
domain = root.find("Domain")
coll = domain.find("Grid")
assert coll.get("GridType") == "Collection" and coll.get("CollectionType") == "Temporal"
grids = coll.findall("Grid")
print("GRIDS", len(grids))
for g in grids:
    print("TIME", g.find("Time").get("Value"))
    print("TOPO", g.find("Topology").get("NumberOfElements"))
    assert g.find("Geometry").get("GeometryType") == "XYZ"
for item in root.iter("DataItem"):
    if item.get("Format") == "HDF":
        f, p = item.text.strip().split(":", 1)
        print("HDF", item.get("Dimensions") + "\t" + f + "\t" + p)
    elif item.get("ItemType") == "HyperSlab":
        sel, data = item.findall("DataItem")
        print("SLAB", item.get("Dimensions") + "\t" + " ".join(sel.text.split()) + "\t" + data.get("Dimensions"))
)PY";

std::vector<std::size_t> parse_dims(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::size_t> d;
  std::size_t x;
  while (in >> x) d.push_back(x);
  return d;
}

/// Checks the sidecar of `h5file` against the file; returns the number of grids.
std::size_t check_sidecar(const fs::path& h5file, const fs::path& dir) {
  const fs::path lister = dir / "list_xdmf.py";
  std::ofstream(lister) << xdmf_lister;
  const fs::path xdmf = xdmf_path_for(h5file);
  EXPECT_TRUE(fs::exists(xdmf)) << xdmf;
  const auto [rc, out] = shell("/usr/bin/python3 '" + lister.string() + "' '" + xdmf.string() + "' 2>&1");
  EXPECT_EQ(rc, 0) << out;
  const Hdf5Reader h5(h5file);
  const std::vector<double> snap_t = h5.read("/snapshots/t");
  const std::size_t n_cells = h5.shape("/mesh/cell_kind")[0];
  std::size_t grids = 0, times = 0, hdf_items = 0, slabs = 0;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    const std::string tag = line.substr(0, line.find(' '));
    const std::string rest = line.substr(line.find(' ') + 1);
    if (tag == "GRIDS") {
      grids = std::stoul(rest);
    } else if (tag == "TIME") {
      EXPECT_LT(times, snap_t.size());
      if (times < snap_t.size()) {
        EXPECT_EQ(std::stod(rest), snap_t[times]);
      }
      ++times;
    } else if (tag == "TOPO") {
      EXPECT_EQ(std::stoul(rest), n_cells);
    } else if (tag == "HDF") {
      std::istringstream f(rest);
      std::string d, file, path;
      std::getline(f, d, '\t'), std::getline(f, file, '\t'), std::getline(f, path);
      EXPECT_EQ(file, h5file.filename().string());
      EXPECT_TRUE(h5.is_dataset(path)) << path;
      if (h5.is_dataset(path)) {
        EXPECT_EQ(parse_dims(d), h5.shape(path)) << path;
      }
      ++hdf_items;
    } else if (tag == "SLAB") {
      std::istringstream f(rest);
      std::string d, sel, inner;
      std::getline(f, d, '\t'), std::getline(f, sel, '\t'), std::getline(f, inner);
      const auto outer = parse_dims(d), s = parse_dims(sel), in = parse_dims(inner);
      EXPECT_EQ(s.size(), 3 * in.size()) << line;
      if (s.size() != 3 * in.size()) continue;
      std::size_t count = 1, outer_count = 1;
      for (std::size_t a = 0; a < in.size(); ++a) {
        const std::size_t start = s[a], stride = s[in.size() + a], cnt = s[2 * in.size() + a];
        EXPECT_LT(start + stride * (cnt - 1), in[a]) << line;
        count *= cnt;
      }
      for (const std::size_t x : outer) outer_count *= x;
      EXPECT_EQ(count, outer_count) << line;
      ++slabs;
    } else {
      ADD_FAILURE() << "unexpected line: " << line;
    }
  }
  EXPECT_EQ(grids, snap_t.size());
  EXPECT_EQ(times, snap_t.size());
  EXPECT_EQ(hdf_items, 13 * grids);  // topology, x, u, v, cell_kind and the 8 cell fields
  EXPECT_EQ(slabs, 0u);              // plain items only: every reader reads them
  return grids;
}

TEST(Xdmf, SidecarParsesAndEveryReferencedDatasetExistsWithItsDimensions) {
  if (!have_python()) GTEST_SKIP() << "/usr/bin/python3 not found: the XDMF is not parsed";
  TempDir dir;
  const StructuralModel model(test_scene());
  run_to_file(model, dir / "run.h5", {.every = 3, .times = {}, .last = true});
  EXPECT_EQ(check_sidecar(dir / "run.h5", dir.path()), 5u);  // outputs 0, 3, 6, 9 and the last, 10
}

TEST(Xdmf, SidecarOfAnInterruptedRunIsConsistentWithItsFile) {
  if (!have_python()) GTEST_SKIP() << "/usr/bin/python3 not found: the XDMF is not parsed";
  TempDir dir;
  const StructuralModel model(test_scene());
  const FailingModel failing(model, 0.075);
  run_to_file(model, dir / "f.h5", {.every = 1, .times = {}, .last = true}, &failing);
  EXPECT_EQ(check_sidecar(dir / "f.h5", dir.path()), 4u);  // 0, 0.02, 0.04, 0.06
}

TEST(Xdmf, MeshTopologyDescribesEveryElement) {
  // The Mixed connectivity decodes back to /mesh/tri, /mesh/quad and /mesh/cable.
  TempDir dir;
  const StructuralModel model(test_scene());
  run_to_file(model, dir / "run.h5", {.every = 0, .times = {}, .last = false});
  const Hdf5Reader h5(dir / "run.h5");
  const std::vector<long long> topo = h5.read_int("/mesh/topology"), kind = h5.read_int("/mesh/cell_kind");
  std::vector<long long> tri, quad, cable;
  std::size_t i = 0, cell = 0;
  while (i < topo.size()) {
    const long long code = topo[i++];
    std::size_t nn = code == 4 ? 3 : code == 5 ? 4 : 0;
    if (code == 2 || code == 1) nn = static_cast<std::size_t>(topo[i++]);
    auto& dst = code == 4 ? tri : code == 5 ? quad : cable;
    ASSERT_TRUE(code == 4 || code == 5 || code == 2) << code;  // the demo has no loose node
    EXPECT_EQ(kind[cell++], code == 4 ? 3 : code == 5 ? 4 : 2);
    dst.insert(dst.end(), topo.begin() + static_cast<std::ptrdiff_t>(i),
               topo.begin() + static_cast<std::ptrdiff_t>(i + nn));
    i += nn;
  }
  EXPECT_EQ(cell, kind.size());
  EXPECT_EQ(tri, h5.read_int("/mesh/tri"));
  EXPECT_EQ(quad, h5.read_int("/mesh/quad"));
  EXPECT_EQ(cable, h5.read_int("/mesh/cable"));
  const std::string doc = xdmf_document({"r.h5", 5, 2, 8, {}}, {0.0, 0.5, 1.0});
  std::size_t grids = 0;
  for (std::size_t p = doc.find("<Time Value="); p != std::string::npos; p = doc.find("<Time Value=", p + 1))
    ++grids;
  EXPECT_EQ(grids, 3u);
}

// --- studies/plot_run.py -------------------------------------------------------------------

TEST(Hdf5Writer, PlotScriptDrawsEveryFigure) {
  if (!have_python()) GTEST_SKIP() << "/usr/bin/python3 not found";
  if (shell("/usr/bin/python3 -c 'import numpy, h5py, matplotlib' 2>&1").first != 0)
    GTEST_SKIP() << "/usr/bin/python3 lacks numpy, h5py or matplotlib (apt-get install python3-numpy "
                    "python3-h5py python3-matplotlib)";
  const fs::path script = fs::path(__FILE__).parent_path().parent_path() / "studies" / "plot_run.py";
  ASSERT_TRUE(fs::exists(script)) << script;
  TempDir dir;
  const StructuralModel model(test_scene());
  run_to_file(model, dir / "run.h5");
  const std::string env;  // matplotlib keeps its font cache in the user's cache folder
  const auto [rc, out] = shell(env + "/usr/bin/python3 '" + script.string() + "' '" +
                               (dir / "run.h5").string() + "' --out '" + (dir / "png").string() + "' 2>&1");
  ASSERT_EQ(rc, 0) << out;
  for (const char* name : {"run_position.png", "run_velocity.png", "run_trajectory.png", "run_energy.png",
                           "run_newton.png", "run_tension.png", "run_membrane_state.png"}) {
    const fs::path png = dir / "png" / name;
    ASSERT_TRUE(fs::exists(png)) << png << "\n" << out;
    EXPECT_GT(fs::file_size(png), 1000u) << png;
    std::ifstream f(png, std::ios::binary);
    char magic[4] = {};
    f.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << png;
  }
  // A missing file and a file without the run groups: a message and a non-zero exit.
  const auto [rc_missing, msg_missing] =
      shell(env + "/usr/bin/python3 '" + script.string() + "' '" + (dir / "nope.h5").string() + "' 2>&1");
  EXPECT_NE(rc_missing, 0);
  EXPECT_NE(msg_missing.find("nope.h5"), std::string::npos) << msg_missing;
  const fs::path empty = dir / "empty.h5";
  ASSERT_EQ(shell("/usr/bin/python3 -c \"import h5py; h5py.File('" + empty.string() +
                  "', 'w').create_group('run')\"")
                .first,
            0);
  const auto [rc_empty, msg_empty] = shell(env + "/usr/bin/python3 '" + script.string() + "' '" +
                                           empty.string() + "' --out '" + (dir / "png2").string() + "' 2>&1");
  EXPECT_NE(rc_empty, 0);
  EXPECT_NE(msg_empty.find("/probes"), std::string::npos) << msg_empty;
}

}  // namespace
}  // namespace para
