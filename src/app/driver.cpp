#include "driver.hpp"

#include "para/version.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>

#include "para/cli/command_line.hpp"
#include "para/excerpt.hpp"
#include "para/fe/structural_model.hpp"
#include "para/io/hdf5_reader.hpp"
#include "para/io/hdf5_writer.hpp"
#include "para/io/json.hpp"
#include "para/io/json_reader.hpp"
#include "para/io/scene_file.hpp"
#include "para/observers.hpp"
#include "para/problem.hpp"
#include "para/run.hpp"
#include "problem_registry.hpp"
#include "register.hpp"
#include "static_equilibrium.hpp"
#include "summary.hpp"

namespace para::app {

namespace {

using Clock = std::chrono::steady_clock;

/// The signal received during a run (0: none). Set by the handler only.
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int sig) {
  g_signal = sig;
}

const char* signal_name(int sig) {
  return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "signal";
}

/// The run loop's cancellation: a SIGINT or SIGTERM received (checked before every step attempt
/// and between Newton iterations).
bool signal_received() {
  return g_signal != 0;
}

/// A run cancelled by a signal is recorded with the signal's name as its reason.
RunSummary with_signal_reason(const RunSummary& s) {
  RunSummary r = s;
  if (r.cancelled && g_signal != 0) r.reason = signal_name(static_cast<int>(g_signal));
  return r;
}

/// --min-dt, --max-steps, --max-wall into the run control (after dt is known).
void apply_run_limits(const CommandLine& cl, RunControl& c) {
  if (cl.min_dt) {
    if (*cl.min_dt > c.dt)
      throw InputError("--min-dt: " + format_param(*cl.min_dt) +
                       " s is larger than the step dt = " + format_param(c.dt) + " s");
    c.min_dt = *cl.min_dt;
  }
  if (cl.max_steps) c.max_steps = *cl.max_steps;
  if (cl.max_newton) c.max_newton = *cl.max_newton;
  if (cl.max_wall) c.max_wall = *cl.max_wall;
  c.stability.enabled = !cl.no_stability_check;
  if (cl.unstable_energy_factor) c.stability.energy_factor = *cl.unstable_energy_factor;
  c.cancelled = signal_received;
  c.adaptive.enabled = cl.adaptive;
  if (cl.rtol) c.adaptive.rtol = *cl.rtol;
  if (cl.atol) c.adaptive.atol = *cl.atol;
  if (cl.error_per) c.adaptive.per = error_per_from_name(*cl.error_per);
}

/// After a run cancelled by SIGINT/SIGTERM: the message, and the exit code 128 + signal.
int report_interrupted(const Io& io, const RunSummary& summary, const Hdf5Writer* writer,
                       const std::string& out) {
  const int sig = g_signal != 0 ? static_cast<int>(g_signal) : SIGINT;
  io.err << "parabench: run interrupted by " << signal_name(sig) << " at t = " << format_time(summary.t_final)
         << " s" << (writer ? "; " + out + " holds everything up to that state" : std::string()) << "\n";
  return 128 + sig;
}

/// After SIGINT/SIGTERM during the integrator's init(): the file is marked, 128 + signal.
int report_interrupted_init(const Io& io, Hdf5Writer* writer, const std::string& out) {
  const int sig = static_cast<int>(g_signal);
  if (writer) writer->interrupt(signal_name(sig));
  io.err << "parabench: interrupted by " << signal_name(sig) << " during the integrator's init"
         << (writer ? "; " + out + " holds the set-up and no outputs" : std::string()) << "\n";
  return 128 + sig;
}

/// Installs the SIGINT/SIGTERM handlers for its lifetime and restores the previous ones after.
class SignalGuard {
 public:
  SignalGuard() {
    g_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

std::string fmt(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* f, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return buf;
}

/// Forwards to an integrator, counts the accepted steps (for the progress line) and prints the
/// warnings an integrator attaches to accepted steps (StepResult::note on an Ok step, e.g.
/// central difference above Δt_crit), each text once.
class CountingIntegrator final : public ForwardingIntegrator {
 public:
  CountingIntegrator(Integrator& inner, std::ostream& warn) : ForwardingIntegrator(inner), warn_(warn) {}
  StepResult step(State& s, double dt) override {
    StepResult r = inner().step(s, dt);
    if (r.status == Status::Ok) {
      ++steps;
      if (!r.note.empty() && warned_.size() < 20 && warned_.insert(r.note).second)
        warn_ << "parabench: warning at t = " << format_time(s.t) << " s: " << r.note << "\n";
    }
    return r;
  }
  long steps = 0;  ///< Ok steps (with --adaptive, also those the error test then rejects)

 private:
  std::ostream& warn_;
  std::set<std::string> warned_;
};

/// The run file's part of a run (the library's observers, para/observers.hpp, do progress, the
/// steady-state test and the QoIs): every output and checkpoint into the writer and, at the end,
/// the QoIs, the steady-state or static verdict and the final state; keeps the run's ledger.
class RunFileObserver final : public RunObserver {
 public:
  RunFileObserver(std::ostream& err, Hdf5Writer* writer, const QoiTracker* qoi)
      : err_(err), writer_(writer), qoi_(qoi) {}

  void output(const State& s, const StepResult& last, const StepStats& since_output,
              const EnergyLedger& energy) override {
    if (writer_) writer_->output(s, last, since_output, energy);
  }
  bool wants_checkpoints() const override { return writer_ != nullptr; }
  void checkpoint(const RunCheckpoint& cp) override {
    if (writer_) writer_->checkpoint(cp);
  }
  void attempt(const StepAttempt& a) override {
    if (writer_) writer_->attempt(a);
  }
  void end(const State& s, const RunSummary& summary, const EnergyLedger& energy) override {
    ledger = energy;  // a copy: the run's own ledger ends with the run
    if (writer_ && qoi_) writer_->write_qois(qoi_->values());
    const bool ok = !summary.cancelled && summary.status == Status::Ok;
    if (ok && steady) {
      const SteadyStateObserver::Verdict v = steady->verdict();  // /run: steady.verdict beside the status
      update({{"steady.verdict", v.converged ? "converged" : "not_converged"},
              {"steady.ke_ratio", format_param(v.ke_ratio)},
              {"steady.ke_tol", format_param(v.ke_tol)},
              {"steady.residual_ratio", format_param(v.residual_ratio)},
              {"steady.residual_tol", format_param(v.residual_tol)}});
    }
    if (ok && final_parameters) {
      verdict = final_parameters(s);  // /run: e.g. static.verdict beside the status
      update(verdict);
    }
    if (writer_) writer_->end(s, with_signal_reason(summary), energy);
  }
  /// --steady: the observer whose verdict goes into /run.
  const SteadyStateObserver* steady = nullptr;
  /// Parameters computed from the final state of a run that ended Ok (written into /run before
  /// the file is closed, kept in `verdict`).
  std::function<ParamSet(const State&)> final_parameters;
  ParamSet verdict;
  EnergyLedger ledger;  ///< the run's ledger at its end (not started before)

 private:
  void update(const ParamSet& p) {
    if (!writer_) return;
    try {
      writer_->update_parameters(p);
    } catch (const std::exception& e) {
      err_ << "parabench: " << e.what() << "\n";  // the writer has abandoned the file; the run goes on
    }
  }
  std::ostream& err_;
  Hdf5Writer* writer_;
  const QoiTracker* qoi_;
};

/// A string as a JSON string literal (quotes, backslashes and control characters escaped).
std::string json_quoted(const std::string& text) {
  std::string o = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      o += fmt("\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
    } else {
      o += c;
    }
  }
  return o + '"';
}

/// What is run: from a registered problem or a scene file.
struct Setup {
  std::string name;                  ///< problem name, or "scene"
  ParamSet params;                   ///< the problem's describe(), or the scene file
  std::unique_ptr<Problem> problem;  ///< null for a scene
  std::unique_ptr<Model> model;
  State state;
  TimeSpan span;
  std::vector<Probe> probes;
  std::vector<Reference> references;
  SnapshotOptions snapshots;
  std::string echo;  ///< the line printed for this component
  /// The problem parameters as a run configuration gives them: name → JSON value text.
  std::vector<std::pair<std::string, std::string>> config_parameters;
};

/// A resolved parameter as a JSON value: a number that reads back as the same double, true/false
/// or a string.
std::string json_value(const ResolvedParams& r, const ParamSpec& p) {
  switch (p.kind) {
    case ParamSpec::Kind::Real:
      return json::number_text(r.real(p.name));
    case ParamSpec::Kind::Integer:
      return std::to_string(r.integer(p.name));
    case ParamSpec::Kind::Boolean:
      return r.boolean(p.name) ? "true" : "false";
    case ParamSpec::Kind::Choice:
      return json_quoted(r.choice(p.name));
  }
  return "null";
}

/// Every declared parameter of `r` as (name, JSON value).
std::vector<std::pair<std::string, std::string>> json_parameters(const ResolvedParams& r,
                                                                 const std::vector<ParamSpec>& specs) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const ParamSpec& p : specs) out.emplace_back(p.name, json_value(r, p));
  return out;
}

/// "name = value (given | given as X | default ...)" for every resolved parameter.
std::string describe_resolved(const ResolvedParams& r, const std::vector<ParamSpec>& specs) {
  const ParamSet text = r.as_param_set();
  std::string line;
  for (const ParamSpec& p : specs) {
    if (!line.empty()) line += ", ";
    const auto it = text.find(p.name);
    line += p.name + " = " + (it != text.end() ? it->second : "?");
    if (r.given(p.name)) {
      const std::string& as = r.given_as(p.name);
      line += normalize_key(as) == p.name ? " (given)" : " (given as " + as + ")";
    } else if (!p.derived_doc.empty()) {
      line += " (default " + p.derived_doc + ")";
    } else {
      line += " (default)";
    }
  }
  return line.empty() ? "(no parameters)" : line;
}

/// Prefixes an InputError's message with the option it came from.
template <class F>
auto with_option(const std::string& opt, F&& f) {
  try {
    return f();
  } catch (const InputError& e) {
    throw InputError(opt + ": " + e.what());
  }
}

/// `base` with the values of `over` in place of the same parameters (by name or any alias, per
/// `specs`; by name for keys that are not declared, which resolution then rejects).
ParamSet with_overrides(const ParamSet& base, const ParamSet& over, const std::vector<ParamSpec>& specs) {
  ParamSet out = over;
  for (const auto& [key, value] : base) {
    const int spec = find_spec(specs, key);
    const bool overridden = std::any_of(over.begin(), over.end(), [&](const auto& kv) {
      return spec >= 0 ? find_spec(specs, kv.first) == spec : normalize_key(kv.first) == normalize_key(key);
    });
    if (!overridden) out[key] = value;
  }
  return out;
}

/// The problem parameters: the problem file's, overridden by the run configuration's, by --set, by by the
/// shorthands
/// --eta, --lambda, --mesh-size, --smoke (each checked to be a parameter of the problem).
ParamSet problem_parameters(const CommandLine& cl, const std::string& name, const ProblemFile* file) {
  const std::vector<ParamSpec>& specs = problems().specs(name);
  ParamSet params;
  auto put = [&](const std::string& key, const std::string& value) {
    std::erase_if(params, [&](const auto& kv) { return normalize_key(kv.first) == normalize_key(key); });
    params[key] = value;
  };
  if (file) {
    for (const auto& [key, value] : file->parameters) {
      try {  // one at a time, so that the message can point at the line
        problems().resolve(name, {{key, value}});
      } catch (const InputError& e) {
        throw InputError(file->where.at(key) + ": parameters." + key + ": " + e.what());
      }
      put(key, value);
    }
  }
  for (const auto& [key, value] : cl.config_problem_params) {
    with_option(cl.config_where.at("parameters." + key), [&] {
      return problems().resolve(name, {{key, value}});
    });
    put(key, value);
  }
  for (const auto& [key, value] : cl.problem_params) put(key, value);
  auto shorthand = [&](const char* option, const std::string& key, const std::string& value) {
    const bool declared =
        std::any_of(specs.begin(), specs.end(), [&](const ParamSpec& p) { return p.name == key; });
    if (!declared)
      throw InputError(std::string(option) + ": problem '" + name + "' has no parameter '" + key +
                       "' (see --help for its parameters)");
    put(key, value);
  };
  if (cl.eta) shorthand("--eta", "eta", format_param(*cl.eta));
  if (cl.lambda) shorthand("--lambda", "lambda", format_param(*cl.lambda));
  if (cl.mesh_size) shorthand("--mesh-size", "mesh_size", format_param(*cl.mesh_size));
  if (cl.smoke) shorthand("--smoke", "smoke", "true");
  return params;
}

Setup setup_problem(const CommandLine& cl, const ProblemFile* file) {
  Setup s;
  s.name = file ? file->problem : cl.problem;
  const std::string opt =
      file ? "--scene " + file->path + ": problem " + excerpt(s.name) : "--problem " + excerpt(s.name);
  if (!problems().contains(s.name))
    with_option(opt, [&] { return problems().resolve(s.name, {}); });  // names the known problems
  const ParamSet params = problem_parameters(cl, s.name, file);
  const ResolvedParams r = with_option(opt, [&] { return problems().resolve(s.name, params); });
  s.problem = with_option(opt, [&] { return problems().make(s.name, params); });
  s.echo = "problem " + s.name + (file ? " (from " + file->path + ")" : std::string()) + ": " +
           describe_resolved(r, problems().specs(s.name));
  s.config_parameters = json_parameters(r, problems().specs(s.name));
  s.params = s.problem->describe();
  if (file) s.params["problem_file"] = file->path;
  s.model = s.problem->make_model();
  s.state = s.problem->initial_state(*s.model);
  s.span = s.problem->time_span();
  s.probes = s.problem->probes();
  s.references = s.problem->references();
  s.snapshots.every = cl.snapshot_every.value_or(s.span.snapshot_every);
  s.snapshots.times = s.span.snapshot_times;
  return s;
}

Setup setup_scene(const CommandLine& cl) {
  if (!cl.problem_params.empty()) throw InputError("--set: a scene file has no problem parameters");
  if (cl.mesh_size)
    throw InputError("--mesh-size: a scene file's mesh is its own (only for registered problems)");
  if (cl.smoke) throw InputError("--smoke: only for registered problems, not for a scene file");
  SceneFile f = with_option("--scene", [&] { return load_scene_file(cl.scene); });
  // A run configuration's parameters for a scene: only eta and lambda, as --eta and --lambda.
  std::optional<double> eta = cl.eta, lambda = cl.lambda;
  for (const auto& [key, value] : cl.config_problem_params) {
    const std::string& where = cl.config_where.at("parameters." + key);
    const std::string k = normalize_key(key);
    if (k != "eta" && k != "lambda")
      throw InputError(where +
                       ": a scene file has no problem parameters (only eta and lambda, which replace "
                       "its damping as --eta and --lambda do)");
    const std::optional<double> x = parse_decimal(value);
    if (!x || *x < 0) throw InputError(where + ": '" + excerpt(value) + "' is not a number >= 0");
    std::optional<double>& slot = k == "eta" ? eta : lambda;
    if (!slot) slot = *x;  // the command line's value wins
  }
  if (eta) f.scene.damping.eta = TimeFunction(*eta);
  if (lambda) f.scene.damping.lambda = *lambda;
  Setup s;
  s.name = "scene";
  s.params = {{"file", f.path}};
  if (!f.description.empty()) s.params["description"] = f.description;
  if (!f.mesh_file.empty()) s.params["mesh_file"] = f.mesh_file;
  if (eta) s.params["eta"] = format_param(*eta) + (cl.eta ? " (--eta)" : " (--config)");
  if (lambda) s.params["lambda"] = format_param(*lambda) + (cl.lambda ? " (--lambda)" : " (--config)");
  if (eta) s.config_parameters.emplace_back("eta", json::number_text(*eta));
  if (lambda) s.config_parameters.emplace_back("lambda", json::number_text(*lambda));
  auto model = std::make_unique<StructuralModel>(f.scene);
  s.state = initial_state(f, model->dofs());
  s.echo = fmt("scene %s: %d nodes, %zu membranes, %zu cables, %d DOFs, t_end = %s s", f.path.c_str(),
               model->n_nodes(), model->scene().membranes.size(), model->scene().cables.size(),
               model->n_dofs(), format_param(f.t_end).c_str());
  s.model = std::move(model);
  s.span.t0 = s.state.t;
  s.span.t_end = f.t_end;
  s.span.dt = f.dt.value_or(0.0);
  s.span.output_every = f.output_every;
  s.probes = f.probes;
  if (cl.snapshot_every) {
    s.snapshots.every = *cl.snapshot_every;
  } else if (f.snapshot_interval > 0 || !f.snapshot_times.empty()) {
    s.snapshots.every = 0;
    s.snapshots.times = f.snapshot_times;
    s.snapshots.period = f.snapshot_interval;  // k·snapshot_interval, generated as the run goes
  }
  return s;
}

/// Velocity of every probe at the final state ("payload (0, 0, -3.2)"), or of the DOFs of a
/// small model without probes.
std::string final_velocities(const Setup& su, const State& s) {
  std::string out;
  if (const auto* sm = dynamic_cast<const StructuralModel*>(su.model.get()); sm && !su.probes.empty()) {
    Eigen::Matrix3Xd v;
    sm->nodal_motion(s.t, s.u, s.v, nullptr, &v);
    for (const Probe& p : su.probes) {
      if (!out.empty()) out += "; ";
      out += fmt("%s (%.6g, %.6g, %.6g)", p.name.c_str(), v(0, p.node), v(1, p.node), v(2, p.node));
    }
    return out + " m/s";
  }
  if (s.v.size() > 0 && s.v.size() <= 3) {
    for (Eigen::Index i = 0; i < s.v.size(); ++i) out += (i ? ", " : "v = (") + fmt("%.6g", s.v[i]);
    return out + ")";
  }
  return "-";
}

/// A reference value measured simply at the final state, if it can be.
std::optional<double> measure(const Setup& su, const State& s, const Reference& ref) {
  const auto* sm = dynamic_cast<const StructuralModel*>(su.model.get());
  for (const Probe& p : su.probes) {
    if (sm && ref.quantity == p.name + " vertical velocity at t_end") {
      Eigen::Matrix3Xd v;
      sm->nodal_motion(s.t, s.u, s.v, nullptr, &v);
      return v(2, p.node);
    }
    if (sm && ref.quantity == p.name + " vertical displacement at t_end") {
      Eigen::Matrix3Xd u;
      sm->nodal_motion(s.t, s.u, s.v, &u, nullptr);
      return u(2, p.node);
    }
  }
  if (ref.quantity == "u(t_end)" && s.u.size() == 1) return s.u[0];
  return std::nullopt;
}

void print_summary(std::ostream& out, const std::string& integrator, const RunSummary& r, double wall,
                   const std::string& velocities, const AdaptiveControl& adaptive) {
  // The columns: the run loop's steps and rejections, the counters with a column (integrator.hpp's
  // table, in its order), the wall time, the energy error, the probes.
  std::string head = fmt("%-20s %8s %8s", "integrator", "steps", "rejected");
  std::string row = fmt("%-20s %8ld %8ld", integrator.c_str(), r.steps, r.rejected);
  const StepStats& t = r.totals;
  for (const CounterSpec& c : step_counters()) {
    if (c.column.empty()) continue;
    const std::string heading(c.column);
    const int width = std::max<int>(9, static_cast<int>(heading.size()));
    head += fmt(" %*s", width, heading.c_str());
    row += c.count ? fmt(" %*d", width, t.*c.count) : fmt(" %*.3g", width, t.*c.value);
  }
  out << head << fmt(" %10s %10s  %s\n", "total [s]", "max E err", "final probe velocity");
  out << row << fmt(" %10.3g %10.3g  %s\n", wall, r.max_energy_error, velocities.c_str());
  // An integrator with its own step control (IDA): its steps and failures, which the run loop's
  // columns (one "step" per output interval, no rejections) do not show.
  if (t.internal_steps > 0) {
    std::string line;
    for (const CounterSpec& c : step_counters()) {
      if (c.own_step_phrase.empty()) continue;
      const std::string value = c.count ? std::to_string(t.*c.count) : fmt("%.3g", t.*c.value);
      const std::string phrase(c.own_step_phrase);
      line += (line.empty() ? "" : ", ") +
              (c.merge == CounterSpec::Merge::Sum ? value + " " + phrase : phrase + " " + value);
    }
    out << fmt("%-20s own step control: %s (at the end)\n", "", line.c_str());
  }
  if (adaptive.enabled)
    out << fmt(
        "%-20s adaptive steps: %ld accepted, %d rejected by the local error test (rtol %g, atol %g, "
        "error per %s), smallest step %.3g s\n",
        "", r.steps, t.error_test_fails, adaptive.rtol, adaptive.atol,
        std::string(error_per_name(adaptive.per)).c_str(), r.min_dt);
}

/// The most snapshots a run may write (--max-snapshots), and the check against the schedule:
/// an upper bound of the count (every K-th output, the listed times, the period, the last
/// output) and the bytes it would take (u, v, x: 72 bytes a node).
void check_snapshot_count(const CommandLine& cl, const Setup& su, const RunControl& c, int n_nodes) {
  const double span = c.t_end - su.state.t;
  // Outputs every output_every, or (output_every = 0) after every step: about span / dt of them
  // (cut-backs add steps; the bound is meant for absurd schedules, not to count exactly).
  const double outputs = c.output_every > 0 ? std::floor(span / c.output_every) + 2
                         : c.dt > 0         ? std::ceil(span / c.dt) + 1
                                            : 1;
  const SnapshotOptions& o = su.snapshots;
  double count = 1;  // the last output
  if (o.every > 0) count += std::ceil(outputs / o.every);
  count += static_cast<double>(
      std::count_if(o.times.begin(), o.times.end(), [&](double t) { return t <= c.t_end; }));
  if (o.period > 0) count += std::floor(c.t_end / o.period) + 1;
  const long limit = cl.max_snapshots.value_or(10000);
  if (count > static_cast<double>(limit))
    throw InputError(
        fmt("snapshots: the schedule asks for up to %.4g snapshots (%.3g GB for %d nodes), more than the "
            "limit %ld: give a larger snapshot interval, --snapshot-every, or --max-snapshots",
            count, count * 72.0 * n_nodes / 1e9, n_nodes, limit));
}

/// --out may not name an input: neither the run file nor its XDMF sidecar may be the scene file
/// or its mesh, even with --force (compared as files: links and other spellings of
/// the same path count).
void check_out_is_not_an_input(const CommandLine& cl, const Setup& su) {
  namespace fs = std::filesystem;
  std::vector<std::pair<std::string, std::string>> inputs;  // what, path
  if (!cl.scene.empty()) inputs.emplace_back("the scene file", cl.scene);
  if (const auto it = su.params.find("mesh_file"); it != su.params.end())
    inputs.emplace_back("the mesh", it->second);
  const fs::path out = cl.out;
  for (const fs::path& target : {out, xdmf_path_for(out)}) {
    for (const auto& [what, input] : inputs) {
      std::error_code ec;
      const bool same = fs::equivalent(target, input, ec) ||
                        fs::weakly_canonical(target, ec) == fs::weakly_canonical(fs::path(input), ec);
      if (same)
        throw InputError(
            "--out " + cl.out + ": " +
            (target == out ? std::string("the run file") : "its XDMF sidecar " + target.string()) +
            " would replace " + what + " '" + input + "'; not overwritten");
    }
  }
}

/// The summary may replace neither an input (scene, mesh), nor the run file or its sidecar, nor an
/// existing file that is not a parabench summary (an older summary is replaced, like the sidecar).
void check_summary_path(const std::string& summary, const CommandLine& cl, const Setup& su) {
  namespace fs = std::filesystem;
  std::vector<std::pair<std::string, std::string>> taken;  // what, path
  if (!cl.scene.empty()) taken.emplace_back("the scene file", cl.scene);
  if (const auto it = su.params.find("mesh_file"); it != su.params.end())
    taken.emplace_back("the mesh", it->second);
  if (!cl.out.empty()) {
    taken.emplace_back("the run file", cl.out);
    taken.emplace_back("the run file's XDMF sidecar", xdmf_path_for(cl.out).string());
  }
  for (const auto& [what, path] : taken) {
    std::error_code ec;
    if (fs::equivalent(summary, path, ec) ||
        fs::weakly_canonical(summary, ec) == fs::weakly_canonical(path, ec))
      throw InputError("--summary " + summary + ": would replace " + what + " '" + path +
                       "'; not overwritten");
  }
  std::error_code ec;
  const fs::file_status status = fs::status(summary, ec);
  if (fs::exists(status) && !fs::is_regular_file(status))  // a FIFO would block the read below
    throw InputError("--summary " + summary +
                     ": an existing file that is not a regular file; not overwritten");
  if (fs::exists(status)) {
    std::ifstream in(summary);
    char head[64] = {};
    in.read(head, sizeof head);
    if (std::string(head, static_cast<std::size_t>(in.gcount())).find("\"parabench-summary/") ==
        std::string::npos)
      throw InputError("--summary " + summary +
                       ": an existing file that is not a parabench run summary; not overwritten");
  }
}

/// Where an integrator's step limit comes from, from its describe(): "safety 0.9 * dt_crit 1e-4 s".
std::string stable_step_origin(const Integrator& integ) {
  const ParamSet d = integ.describe();
  const auto safety = d.find("safety"), crit = d.find("dt_crit");
  if (safety == d.end() || crit == d.end()) return "its stability limit";
  return "safety " + safety->second + " * dt_crit " + crit->second + " s; dt_policy cap or free to run above";
}

/// "integrator NAME: init failed (fatal): <the integrator's reason>".
std::string init_failure(const std::string& integrator, Status st, const std::string& note) {
  return "integrator " + integrator + ": init failed (" + std::string(to_string(st)) +
         "): " + (note.empty() ? std::string("no reason given") : note);
}

/// FNV-1a (64 bit) of a file's bytes, as 16 hex digits: recorded for the scene and the mesh, so
/// that a restart can tell whether they changed.
std::string file_fnv1a64(const std::string& path) {
  const std::string bytes = json::read_text_file(path);
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

/// A JSON array of strings (run.arguments).
std::string json_string_array(const std::vector<std::string>& items) {
  std::string o = "[";
  for (std::size_t i = 0; i < items.size(); ++i) o += (i ? ", " : "") + json_quoted(items[i]);
  return o + "]";
}

/// The configuration a run resolved to, as a --config file (docs/run-config.md): the problem or
/// scene, every parameter of the problem and of the integrator as the run used it, and the run
/// options that decide its result (not the output files).
std::string resolved_config(const CommandLine& cl, const Setup& su, const std::string& integrator,
                            const ResolvedParams& ir, const RunControl& c, double configured_dt) {
  using Members = std::vector<std::pair<std::string, std::string>>;
  auto object = [](const Members& members) {
    if (members.empty()) return std::string("{}");
    std::string o = "{";
    for (std::size_t i = 0; i < members.size(); ++i)
      o += (i ? ",\n    " : "\n    ") + json_quoted(members[i].first) + ": " + members[i].second;
    return o + "\n  }";
  };
  Members run{{"dt", json::number_text(configured_dt)},
              {"t_end", json::number_text(c.t_end)},
              {"output_every", json::number_text(c.output_every)}};
  if (cl.snapshot_every) run.emplace_back("snapshot_every", std::to_string(*cl.snapshot_every));
  if (cl.min_dt) run.emplace_back("min_dt", json::number_text(*cl.min_dt));
  if (cl.max_steps) run.emplace_back("max_steps", std::to_string(*cl.max_steps));
  if (cl.max_newton) run.emplace_back("max_newton", std::to_string(*cl.max_newton));
  run.emplace_back("grow_max_iters", std::to_string(c.grow_max_iters));
  run.emplace_back("grow_hold_max", std::to_string(c.grow_hold_max));
  if (cl.max_wall) run.emplace_back("max_wall", json::number_text(*cl.max_wall));
  run.emplace_back("adaptive", cl.adaptive ? "true" : "false");
  if (cl.adaptive) {
    run.emplace_back("rtol", json::number_text(c.adaptive.rtol));
    run.emplace_back("atol", json::number_text(c.adaptive.atol));
    run.emplace_back("error_per", json_quoted(std::string(error_per_name(c.adaptive.per))));
  }
  run.emplace_back("energy_tol", json::number_text(cl.energy_tol));
  run.emplace_back("stability_check", cl.no_stability_check ? "false" : "true");
  if (!cl.no_stability_check)
    run.emplace_back("unstable_energy_factor", json::number_text(c.stability.energy_factor));
  run.emplace_back("steady", cl.steady ? "true" : "false");
  if (cl.steady) {
    run.emplace_back("steady_ke_tol", json::number_text(cl.steady_ke_tol));
    run.emplace_back("steady_residual_tol", json::number_text(cl.steady_residual_tol));
  }
  std::string o = "{\n  \"description\": " +
                  json_quoted("the resolved configuration of a run of parabench " + std::string(kVersion) +
                              " (" + kGitRevision + ")") +
                  ",\n";
  if (cl.scene.empty())
    o += "  \"problem\": " + json_quoted(su.name) + ",\n";
  else
    o += "  \"scene\": " + json_quoted(std::filesystem::absolute(cl.scene).string()) + ",\n";
  o += "  \"parameters\": " + object(su.config_parameters) + ",\n";
  o += "  \"integrator\": " + json_quoted(integrator) + ",\n";
  o += "  \"integrator_parameters\": " + object(json_parameters(ir, integrators().specs(integrator))) + ",\n";
  o += "  \"run\": " + object(run) + "\n}\n";
  return o;
}

/// A parabench run file opened for reading (--restart, --write-config): a regular file, an HDF5
/// file, with /run and software.parabench; otherwise an InputError starting with `opt`.
Hdf5Reader open_run_file(const std::string& opt, const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(opt + ": " +
                     (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  Hdf5Reader reader = with_option(opt, [&] { return Hdf5Reader(path); });
  if (!reader.exists("/run") || !reader.has_attribute("/run", "software.parabench"))
    throw InputError(opt + ": not a parabench run file (no /run group with software.parabench)");
  return reader;
}

/// What a --restart continues from: the run file's recorded /run and its latest checkpoint.
struct Restart {
  std::string from;   ///< the run file
  ParamSet recorded;  ///< its /run attributes
  RunCheckpoint checkpoint;
};

int run_configured(const CommandLine& cl, const std::vector<std::string>& args, const Io& io,
                   const Restart* restart);

/// --restart RUN.h5: the recorded command line with the run-control options given now in place
/// of the recorded ones, run from the latest checkpoint.
int run_restart(const CommandLine& given, const std::vector<std::string>& args, const Io& io) {
  namespace fs = std::filesystem;
  const std::string opt = "--restart " + excerpt(given.restart);
  Restart rs;
  rs.from = given.restart;
  {
    const Hdf5Reader reader = open_run_file(opt, given.restart);
    rs.recorded = reader.attributes("/run");
    if (!rs.recorded.count("run.arguments"))
      throw InputError(opt +
                       ": the run file records no command line (run.arguments): written by a parabench "
                       "without restart support");
    std::optional<RunCheckpoint> cp = with_option(opt, [&] { return read_checkpoint(reader); });
    if (!cp)
      throw InputError(opt +
                       ": the run file has no checkpoint (/checkpoint): the run was written without --out "
                       "checkpoints or was killed before its first output");
    rs.checkpoint = std::move(*cp);
  }
  std::vector<std::string> recorded;
  {
    const json::Value v =
        with_option(opt, [&] { return json::parse(rs.recorded.at("run.arguments"), "run.arguments"); });
    if (!v.is_array()) throw InputError(opt + ": run.arguments is not a JSON array");
    for (const json::Value& item : v.items()) {
      if (!item.is_string()) throw InputError(opt + ": run.arguments holds a non-string");
      recorded.push_back(item.as_string());
    }
  }
  // The recorded options, minus the ones given now (and the recorded output files), then those.
  std::vector<std::string> drop = given.given;
  for (const char* k : {"out", "force", "summary", "restart", "checkpoint_every"}) drop.emplace_back(k);
  if (const auto file = rs.recorded.find("input.config_file"); file != rs.recorded.end()) {
    // The run configuration it was started with, unchanged since the run.
    const auto hash = rs.recorded.find("input.config_fnv1a64");
    const std::string now =
        with_option(opt + ": the recorded run configuration", [&] { return file_fnv1a64(file->second); });
    if (hash == rs.recorded.end() || now != hash->second)
      throw InputError(opt + ": the run configuration '" + excerpt(file->second) +
                       "' has changed since the run (FNV-1a hash " + now + ", recorded " +
                       (hash == rs.recorded.end() ? std::string("none") : hash->second) +
                       "): a restart needs the same configuration");
  }
  std::vector<std::string> effective = without_options(recorded, drop);
  for (const std::string& a : without_options(args, {"restart"})) effective.push_back(a);
  CommandLine cl =
      with_option(opt + ": the recorded command line", [&] { return parse_command_line(effective); });
  if (!cl.scene.empty()) {
    // The recorded scene (by its absolute path), unchanged since the run.
    const auto file = rs.recorded.find("input.scene_file");
    const auto hash = rs.recorded.find("input.scene_fnv1a64");
    if (file == rs.recorded.end() || hash == rs.recorded.end())
      throw InputError(opt + ": the run file does not record its scene file's hash");
    cl.scene = file->second;
    const std::string now = with_option(opt + ": the recorded scene", [&] { return file_fnv1a64(cl.scene); });
    if (now != hash->second)
      throw InputError(opt + ": the scene file '" + excerpt(cl.scene) +
                       "' has changed since the run (FNV-1a hash " + now + ", recorded " + hash->second +
                       "): a restart needs the same model");
  }
  if (!cl.out.empty()) {
    std::error_code ec;
    if (fs::equivalent(cl.out, given.restart, ec) ||
        fs::weakly_canonical(cl.out, ec) == fs::weakly_canonical(fs::path(given.restart), ec))
      throw InputError("--out " + excerpt(cl.out) +
                       ": the run file restarted from; a restart writes a new run file (give another --out)");
  }
  return run_configured(cl, effective, io, &rs);
}

int run_checked(const CommandLine& cl, const std::vector<std::string>& args, const Io& io) {
  if (cl.help) {
    io.out << command_line_usage() << "\nproblems (--problem NAME, parameters with --set NAME=VALUE):\n\n"
           << problems().help() << "integrators (--integrator NAME, parameters with --NAME VALUE):\n\n"
           << integrators().help();
    return 0;
  }
  if (!cl.help_integrator.empty()) {
    io.out << with_option("--help-integrator", [&] { return integrators().help(cl.help_integrator); });
    return 0;
  }
  if (!cl.help_problem.empty()) {
    io.out << with_option("--help-problem", [&] { return problems().help(cl.help_problem); })
           << "(--eta X, --lambda X, --mesh-size H and --smoke are shorthands of --set eta=X, lambda=X,\n"
              " mesh_size=H and smoke=true, for a problem that has the parameter)\n";
    return 0;
  }
  if (cl.version) {
    io.out << "parabench " << kVersion << " (" << kGitRevision << ")\n";
    return 0;
  }
  if (!cl.write_config.empty()) {
    const std::string opt = "--write-config " + excerpt(cl.write_config);
    const Hdf5Reader reader = open_run_file(opt, cl.write_config);
    if (!reader.has_attribute("/run", "run.config"))
      throw InputError(opt +
                       ": the run file records no configuration (run.config): written by a parabench "
                       "without --write-config");
    io.out << reader.attribute("/run", "run.config");
    return 0;
  }
  if (!cl.restart.empty()) return run_restart(cl, args, io);
  return run_configured(cl, args, io, nullptr);
}

int run_configured(const CommandLine& cl, const std::vector<std::string>& args, const Io& io,
                   const Restart* restart) {
  const RunCheckpoint* cp = restart ? &restart->checkpoint : nullptr;

  std::optional<ProblemFile> problem_file;
  if (!cl.scene.empty()) problem_file = with_option("--scene", [&] { return read_problem_file(cl.scene); });
  Setup su = cl.scene.empty() || problem_file ? setup_problem(cl, problem_file ? &*problem_file : nullptr)
                                              : setup_scene(cl);
  std::string mesh_file;
  if (const auto it = su.params.find("mesh_file"); it != su.params.end())
    mesh_file = std::filesystem::absolute(it->second).string();
  if (cp) {
    const std::string opt = "--restart " + excerpt(restart->from);
    if (!mesh_file.empty()) {
      const auto hash = restart->recorded.find("input.mesh_fnv1a64");
      const std::string now = file_fnv1a64(mesh_file);
      if (hash == restart->recorded.end() || hash->second != now)
        throw InputError(opt + ": the mesh file '" + excerpt(mesh_file) +
                         "' has changed since the run (or its hash was not recorded): a restart needs the "
                         "same model");
    }
    // The rebuilt model must be the recorded one: the same problem parameters and DOFs.
    ParamSet rebuilt{{"problem", su.name}};
    add_params(rebuilt, "problem", su.params);
    for (const auto& [key, value] : rebuilt) {
      // Paths may be spelled differently now (the scene by its absolute path); the hashes above
      // identify the files.
      if (key == "problem.file" || key == "problem.problem_file" || key == "problem.mesh_file") continue;
      const auto it = restart->recorded.find(key);
      if (it == restart->recorded.end() || it->second != value)
        throw InputError(opt + ": the recorded configuration rebuilds another model: " + key + " = '" +
                         excerpt(value) + "', recorded '" +
                         excerpt(it == restart->recorded.end() ? std::string("(none)") : it->second) + "'");
    }
    if (cp->state.u.size() != su.model->n_dofs())
      throw InputError(opt + ": the checkpoint has " + std::to_string(cp->state.u.size()) +
                       " DOFs, the rebuilt model " + std::to_string(su.model->n_dofs()));
    su.state.t = cp->state.t;
    su.state.u = cp->state.u;
    su.state.v = cp->state.v;
    su.state.a = cp->state.a;
  }

  // The integrator: --integrator, else the problem's default (its parameters overridden by the
  // command line's), else newmark. Every extra option must be one of its declared parameters.
  std::string integrator = cl.integrator;
  ParamSet choice_params;
  std::string integrator_origin;
  int choice_grow_hold_max = 0;
  if (const IntegratorChoice choice = su.problem ? su.problem->default_integrator() : IntegratorChoice{};
      !cl.integrator_given && !choice.name.empty()) {
    integrator = choice.name;
    choice_params = choice.params;
    choice_grow_hold_max = choice.grow_hold_max;
    integrator_origin = " [problem " + su.name + "'s default: " + choice.why + "]";
  }
  if (!integrators().contains(integrator))
    with_option(cl.integrator_from_config ? cl.config_where.at("integrator") : std::string("--integrator"),
                [&] { return integrators().resolve(integrator, {}); });
  integrator = integrators().canonical(integrator);  // "genalpha" → "generalized_alpha"
  const std::vector<ParamSpec>& specs = integrators().specs(integrator);
  for (const auto& [key, value] : cl.integrator_params) {
    if (find_spec(specs, key) < 0)
      throw InputError("unknown option '--" + excerpt(key) +
                       "' (neither a run option nor a parameter of integrator '" + integrator +
                       "'; try --help)");
  }
  // The configuration's parameters, each checked alone so that the message points into the file.
  for (const auto& [key, value] : cl.config_integrator_params) {
    const std::string& where = cl.config_where.at("integrator_parameters." + key);
    if (find_spec(specs, key) < 0) {
      std::vector<std::string> names;
      for (const ParamSpec& p : specs) names.push_back(p.name);
      throw InputError(where + ": not a parameter of integrator '" + integrator + "'" +
                       json::suggestion(key, names) + " (its parameters: " + join_names(names) + ")");
    }
    with_option(where, [&] { return integrators().resolve(integrator, {{key, value}}); });
  }
  // The problem's choice, then the configuration's, then the command line's: a parameter given by
  // a later one, by its name or any alias, replaces the earlier value.
  ParamSet iparams = with_overrides(with_overrides(choice_params, cl.config_integrator_params, specs),
                                    cl.integrator_params, specs);
  // The static continuation: the loads rise over the whole run unless --load-ramp says otherwise.
  const bool static_solve = integrator == "static";
  if (static_solve && find_spec(specs, "load_ramp") >= 0 &&
      std::none_of(iparams.begin(), iparams.end(), [&](const auto& kv) {
        return find_spec(specs, kv.first) == find_spec(specs, "load_ramp");
      }))
    iparams["load_ramp"] = format_param(cl.t_end.value_or(su.span.t_end) - su.state.t);
  const ResolvedParams ir =
      with_option("--integrator " + integrator, [&] { return integrators().resolve(integrator, iparams); });
  std::unique_ptr<Integrator> integ = integrators().make(integrator, iparams);

  RunControl c;
  c.t_end = cl.t_end.value_or(su.span.t_end);
  c.dt = cl.dt.value_or(su.span.dt);
  c.output_every = cl.output_every.value_or(su.span.output_every);
  // A step-control count as the command line gives it, else, on a restart, as the run used it:
  // from the recorded command line if it gave one, else from /run (0 in a run file from before
  // the option, as that run grew its steps), else the suggestion.
  auto resolve_count = [&](const std::optional<int>& given, const std::string& key, int suggested) {
    if (given) return *given;
    if (!restart) return suggested;
    const auto it = restart->recorded.find(key);
    return it == restart->recorded.end()
               ? 0
               : parse_count("--restart " + excerpt(restart->from) + ": " + key, it->second);
  };
  // The problem's suggestion holds for the one-step implicit schemes (an IDA step or a static
  // increment takes many iterations by design).
  c.grow_max_iters = resolve_count(cl.grow_max_iters, "run.grow_max_iters",
                                   integ->step_is_one_solve() ? su.span.grow_max_iters : 0);
  // The bound on that hold comes with the problem's default integrator, for which it was measured
  // (its Newton guess decides how long cut steps are held), not with an integrator the run names.
  c.grow_hold_max = resolve_count(cl.grow_hold_max, "run.grow_hold_max", choice_grow_hold_max);
  // A suggestion or a record: checked before the run file exists.
  if (const std::string why = grow_hold_max_range_error(c.grow_hold_max, c.grow_after); !why.empty())
    throw InputError("run.grow_hold_max: " + why);
  if (static_solve) {
    // Increments, not time steps: a tenth of the run by default, an output after each.
    c.dt = cl.dt.value_or((c.t_end - su.state.t) / 10);
    c.output_every = cl.output_every.value_or(c.dt);
  }
  if (!(c.dt > 0)) throw InputError("--dt: required (the scene file gives no time.dt)");
  const double configured_dt = c.dt;  // the step asked for (a restart continues with the one used)
  if (cp) {
    // The step as the run used it (central difference: safety * dt_crit found at its t0).
    c.dt = cp->dt;
    if (c.output_every != cp->output_every)
      throw InputError("--restart " + excerpt(restart->from) +
                       ": the recorded configuration gives output_every " + format_param(c.output_every) +
                       " s, the checkpoint " + format_param(cp->output_every) + " s");
    if (!(c.t_end > su.state.t))
      throw InputError(
          "--t-end: the checkpoint of " + excerpt(restart->from) + " is at t = " + format_param(su.state.t) +
          " s, not before t_end = " + format_param(c.t_end) + " s: give a later --t-end to extend the run");
  }
  if (!(c.t_end > su.state.t))
    throw InputError("--t-end: " + format_param(c.t_end) + " s is not after the start time " +
                     format_param(su.state.t) + " s");
  apply_run_limits(cl, c);
  if (c.adaptive.enabled && !integ->has_local_error())
    throw InputError("--adaptive: integrator '" + integrator +
                     "' has no local error estimate to control the step by (newmark, generalized_alpha "
                     "and hht have one; ida and kinsol control their own steps by their --rtol, "
                     "--atol-u, --atol-v)");
  // At rest there is no kinetic energy to blow up, and the ledger's W_ext (the full loads' work)
  // is not the work of the ramped loads: the equilibrium residual is the static run's check.
  if (static_solve) c.stability.enabled = false;
  c.checkpoint_every = cl.checkpoint_every.value_or(0.0);

  RunInfo info = make_run_info(su.name, su.params, *integ, c);
  info.parameters["run.snapshot_every"] = std::to_string(su.snapshots.every);
  // What a restart needs to rebuild the run: the command line (without the output files), the
  // working directory, the inputs with their hashes.
  // The configuration file by its absolute path (a restart reads it again, checked by its hash).
  std::vector<std::string> recorded_args =
      without_options(args, {"out", "force", "summary", "restart", "checkpoint_every", "config"});
  if (!cl.config.empty()) {
    recorded_args.push_back("--config=" + std::filesystem::absolute(cl.config).string());
    info.parameters["input.config_file"] = std::filesystem::absolute(cl.config).string();
    info.parameters["input.config_fnv1a64"] = file_fnv1a64(cl.config);
  }
  info.parameters["run.arguments"] = json_string_array(recorded_args);
  // The same run again: parabench --write-config RUN.h5 > run.json; parabench --config run.json.
  info.parameters["run.config"] = resolved_config(cl, su, integrator, ir, c, configured_dt);
  if (!cl.scene.empty()) {
    info.parameters["input.scene_file"] = std::filesystem::absolute(cl.scene).string();
    info.parameters["input.scene_fnv1a64"] = file_fnv1a64(cl.scene);
  }
  if (!mesh_file.empty()) {
    info.parameters["input.mesh_file"] = mesh_file;
    info.parameters["input.mesh_fnv1a64"] = file_fnv1a64(mesh_file);
  }
  if (cp) {
    info.parameters["restart.from"] = std::filesystem::absolute(restart->from).string();
    info.parameters["restart.t"] = format_param(cp->state.t);
    info.parameters["restart.steps"] = std::to_string(cp->steps);
  }
  const std::string summary_file = !cl.summary.empty() ? cl.summary
                                   : !cl.out.empty()   ? summary_path_for(cl.out)
                                                       : std::string();
  if (!summary_file.empty()) check_summary_path(summary_file, cl, su);
  std::unique_ptr<Hdf5Writer> writer;
  if (!cl.out.empty()) {
    const auto* sm = dynamic_cast<const StructuralModel*>(su.model.get());
    if (!sm) throw InputError("--out: problem '" + su.name + "' has no structural model to write");
    check_out_is_not_an_input(cl, su);
    check_snapshot_count(cl, su, c, sm->n_nodes());
    std::map<std::string, int> probes;
    for (const Probe& p : su.probes) probes[p.name] = p.node;
    RunFileOptions file_options;
    file_options.overwrite = cl.force;
    writer = with_option("--out", [&] {
      return std::make_unique<Hdf5Writer>(cl.out, info, *sm, probes, su.snapshots, file_options);
    });
  }

  io.out << "parabench " << kVersion << " (" << kGitRevision << ")\n"
         << su.echo << "\n"
         << "integrator " << integrator << ": " << describe_resolved(ir, specs) << integrator_origin << "\n"
         << "run: t0 = " << format_param(su.state.t) << " s, t_end = " << format_param(c.t_end)
         << " s, dt = " << format_param(c.dt) << " s, output_every = " << format_param(c.output_every)
         << " s, snapshot_every = " << su.snapshots.every
         << (c.grow_max_iters > 0 ? ", grow_max_iters = " + std::to_string(c.grow_max_iters) : std::string())
         << (c.grow_hold_max > 0 ? ", grow_hold_max = " + std::to_string(c.grow_hold_max) : std::string())
         << ", out = " << (cl.out.empty() ? "(none)" : cl.out)
         << ", summary = " << (summary_file.empty() ? "(none)" : summary_file) << "\n"
         << std::flush;  // a log shows the run header before the run starts
  if (cp)
    io.out << "restart: from " << restart->from << ", checkpoint at t = " << format_param(cp->state.t)
           << " s after " << cp->steps << " steps (dt = " << format_param(cp->dt) << " s, current step "
           << format_param(cp->h) << " s)\n"
           << std::flush;

  // The summary is written on every way out of the run below: a failed run is a data point.
  const std::unique_ptr<QoiTracker> qoi = su.problem ? su.problem->make_qoi_tracker(*su.model) : nullptr;
  const std::vector<double> load_start = load_averages();
  const double cpu_start = process_cpu_seconds();
  const auto t_start = Clock::now();
  std::function<SummaryData::Steady()> steady_verdict;  // --steady, once the run has started
  auto finish = [&](const std::string& status, const std::string& reason, int code, const RunSummary& rs,
                    const EnergyLedger* ledger) {
    if (summary_file.empty()) return code;
    SummaryData d;
    d.status = status;
    d.reason = reason;
    d.exit_code = code;
    d.t_end = c.t_end;
    d.parameters = info.parameters;
    d.run = rs;
    d.wall = std::chrono::duration<double>(Clock::now() - t_start).count();
    d.cpu = process_cpu_seconds() - cpu_start;
    d.energy = ledger;
    d.energy_tol = cl.energy_tol;
    if (qoi) d.qois = qoi->values();
    if (steady_verdict && rs.status == Status::Ok && !rs.cancelled) d.steady = steady_verdict();
    d.load_start = load_start;
    d.load_end = load_averages();
    try {
      write_summary(summary_file, d);
    } catch (const std::exception& e) {
      io.err << "parabench: " << e.what() << "\n";
      return code != 0 ? code : 1;
    }
    return code;
  };

  CountingIntegrator counter(*integ, io.err);
  SignalGuard guard;  // from here on SIGINT/SIGTERM end the run cleanly, in init() too
  counter.set_cancel(signal_received);
  if (const Status st = counter.init(*su.model, su.state); st != Status::Ok) {
    if (g_signal != 0)
      return finish("interrupted", signal_name(static_cast<int>(g_signal)),
                    report_interrupted_init(io, writer.get(), cl.out), RunSummary{}, nullptr);
    const std::string why = init_failure(integrator, st, counter.init_note());
    io.err << "parabench: " << why << "\n";
    if (writer) writer->interrupt(why, "init_failed");
    return finish("init_failed", why, 1, RunSummary{}, nullptr);
  }
  // The integrator's own step limit (central difference: safety · Δt_crit), known after init():
  // the default step is at most the limit, a requested step above it is refused.
  if (cp) {
    // Continue as the run that wrote the checkpoint: its acceleration and integrator history.
    su.state.a = cp->state.a;
    with_option("--restart " + excerpt(restart->from), [&] {
      counter.load_state(cp->integrator);
      return 0;
    });
    c.resume = cp;
  } else if (const double limit = counter.stable_step(); std::isfinite(limit) && c.dt > limit * (1 + 1e-12)) {
    if (cl.dt) {
      const std::string why = "--dt " + format_param(c.dt) + " s: above the stable step " +
                              format_param(limit) + " s of integrator " + integrator + " (" +
                              stable_step_origin(counter) + ")";
      io.err << "parabench: " << why << "\n";
      if (writer) writer->interrupt(why, "bad_input");
      return finish("bad_input", why, 2, RunSummary{}, nullptr);
    }
    // Uniform steps: the largest step ≤ the limit that divides the output interval, so that no step
    // is shortened to land on an output. A step sequence with a periodic short step can be unstable
    // for central difference below its constant-step limit (the taut string at 0.9 Δt_crit with a
    // 28.1-step output interval went unstable at t = 0.014 s).
    const double dt = c.output_every > 0 ? c.output_every / std::ceil(c.output_every / limit) : limit;
    io.out << "run: dt = " << format_param(dt) << " s, the largest step at most the stable step "
           << format_param(limit) << " s of integrator " << integrator << " (" << stable_step_origin(counter)
           << ") that divides output_every, instead of the problem's " << format_param(c.dt) << " s\n";
    c.dt = dt;
  }
  {
    // What init() resolved (e.g. Δt_crit) and the step used, in the run file and the summary.
    ParamSet resolved;
    add_params(resolved, "integrator", counter.describe());
    resolved["run.dt"] = format_param(c.dt);
    resolved["run.min_dt"] = format_param(resolved_min_dt(c));
    for (const auto& [k, v] : resolved) info.parameters[k] = v;
    if (cp) {
      // The integrator must be the recorded one (its resolved parameters and, restored, its estimates).
      for (const auto& [k, v] : resolved) {
        const auto it = restart->recorded.find(k);
        if (k.rfind("integrator.", 0) == 0 && k != "integrator.init_note" &&
            (it == restart->recorded.end() || it->second != v))
          throw InputError("--restart " + excerpt(restart->from) +
                           ": the recorded configuration rebuilds another integrator: " + k + " = '" +
                           excerpt(v) + "', recorded '" +
                           excerpt(it == restart->recorded.end() ? std::string("(none)") : it->second) + "'");
      }
    }
    if (writer) writer->update_parameters(resolved);
    if (const auto it = resolved.find("integrator.dt_crit"); it != resolved.end())
      io.out << "integrator " << integrator << ": dt_crit = " << it->second << " s (omega_max "
             << resolved["integrator.omega_max"] << " rad/s, xi_max " << resolved["integrator.xi_max"]
             << "), step limit "
             << (std::isfinite(counter.stable_step()) ? format_param(counter.stable_step()) + " s" : "none")
             << "\n";
  }
  // The observers, in the order they see each output and the end: the QoIs, the steady-state
  // test, the run file (which writes the QoIs and the verdicts at the end), the progress.
  ObserverChain chain;
  std::optional<QoiObserver> qoi_observer;
  if (qoi) chain.add(qoi_observer.emplace(*qoi));
  std::optional<SteadyStateObserver> steady_observer;
  if (cl.steady)
    chain.add(steady_observer.emplace(*su.model, su.state.t, cl.steady_ke_tol, cl.steady_residual_tol));
  RunFileObserver obs(io.err, writer.get(), qoi.get());
  chain.add(obs);
  ProgressObserver progress(io.err, {io.terminal && !cl.quiet, cl.quiet ? 0.0 : io.log_every}, su.state.t,
                            c.t_end, [&counter] { return counter.steps; });
  chain.add(progress);
  if (const auto* st = dynamic_cast<const StaticEquilibrium*>(integ.get())) {
    // The verdict of a static run: the load factor reached and the residual at full load,
    // ‖r(t, u, 0, 0)‖∞ / ‖F_ext‖∞.
    obs.final_parameters = [st, &su](const State& s) {
      const Vec zero = Vec::Zero(su.model->n_dofs());
      Vec r(su.model->n_dofs());
      EnergyParts e;
      su.model->energy_parts(s.t, s.u, zero, e);
      const double f = std::max(e.f_ext.size() ? e.f_ext.cwiseAbs().maxCoeff() : 0.0, 1.0);  // as --steady
      const double ratio =
          su.model->residual(s.t, s.u, zero, zero, r) == Status::Ok ? r.cwiseAbs().maxCoeff() / f : NAN;
      const double lf = st->load_factor(s.t);
      return ParamSet{{"static.verdict", lf >= 1.0 ? "converged" : "partial_load"},
                      {"static.load_factor", format_param(lf)},
                      {"static.residual_ratio", format_param(ratio)}};
    };
  }
  if (steady_observer) {
    obs.steady = &*steady_observer;
    steady_verdict = [&steady_observer] {
      const SteadyStateObserver::Verdict v = steady_observer->verdict();
      return SummaryData::Steady{v.converged, v.ke_ratio, v.residual_ratio, v.ke_tol, v.residual_tol};
    };
  }
  const RunSummary summary = run(*su.model, counter, su.state, c, &chain);
  const double wall = std::chrono::duration<double>(Clock::now() - t_start).count();
  if (summary.cancelled) {
    const int code = report_interrupted(io, summary, writer.get(), cl.out);
    return finish("interrupted", with_signal_reason(summary).reason, code, summary, &obs.ledger);
  }

  io.out << "\n";
  print_summary(io.out, integrator, summary, wall, final_velocities(su, su.state), c.adaptive);
  if (qoi) {
    io.out << "\nquantities of interest (" << su.name << "):\n";
    for (const QoiValue& q : qoi->values()) {
      io.out << fmt("  %-22s %.10g %s", q.name.c_str(), q.value, q.unit.c_str());
      if (!std::isnan(q.known))
        io.out << fmt("  (known %.10g, relative error %.3g)", q.known,
                      std::abs(q.value - q.known) / std::max(std::abs(q.known), 1e-300));
      io.out << "  [" << q.definition << "]\n";
    }
  }
  if (!su.references.empty()) {
    io.out << "\nreferences (" << su.name << "):\n";
    const std::vector<ReferenceCheck> checks = compare_references(
        su.references, summary.status == Status::Ok && c.t_end == su.span.t_end,
        [&](const Reference& ref) { return measure(su, su.state, ref); },
        qoi ? qoi->values() : std::vector<QoiValue>{});
    for (const ReferenceCheck& k : checks) {
      const Reference& ref = k.reference;
      io.out << "  " << ref.quantity << ": " << format_param(ref.value) << " " << ref.unit << " ("
             << ref.source << ")";
      if (!k.compared) {
        io.out << "; not compared (the run did not reach the problem's own t_end)";
      } else if (k.measured) {
        const std::string from = k.measured_by.empty() ? "" : " (QoI " + k.measured_by + ")";
        io.out << fmt("; measured %.10g%s, relative error %.3g", *k.measured, from.c_str(), k.relative_error);
        if (ref.tolerance > 0)
          io.out << (k.within_tolerance ? " (within " : " (OUTSIDE ") << format_param(ref.tolerance) << ")";
      } else {
        io.out << "; not measured by this run (tests/ check it)";
      }
      io.out << "\n";
    }
  }
  auto print_run_file = [&] {
    if (writer) io.out << "run file: " << cl.out << " (and " << writer->xdmf_path().string() << ")\n";
  };
  if (cl.steady) {
    if (summary.stopped) {
      io.out << "steady state: converged at t = " << format_time(summary.t_final)
             << fmt(" s (KE/max(SE, |W_ext|) = %.3g <= %.3g, |r(u, 0, 0)|/|F_ext| = %.3g <= %.3g)\n",
                    steady_observer->verdict().ke_ratio, cl.steady_ke_tol,
                    steady_observer->verdict().residual_ratio, cl.steady_residual_tol);
    } else if (summary.status == Status::Ok) {
      io.out << fmt(
          "steady state: NOT reached by t_end (KE/max(SE, |W_ext|) = %.3g, |r(u, 0, 0)|/|F_ext| = %.3g)\n",
          steady_observer->verdict().ke_ratio, steady_observer->verdict().residual_ratio);
      print_run_file();
      io.err << "parabench: steady state not reached by t_end = " << format_param(c.t_end) << " s\n";
      return finish("not_converged", "steady state not reached by t_end", 1, summary, &obs.ledger);
    }
  }
  if (static_solve && summary.status == Status::Ok) {
    const ParamSet& v = obs.verdict;
    const bool full = v.at("static.verdict") == "converged";
    io.out << "static equilibrium: " << (full ? "converged" : "PARTIAL LOAD")
           << " at t = " << format_time(summary.t_final) << " s, load factor " << v.at("static.load_factor")
           << " (|r(u, 0, 0)|/|F_ext| = " << v.at("static.residual_ratio") << " at full load) after "
           << summary.steps << " increments\n";
    for (const auto& [k, value] : v) info.parameters[k] = value;
    if (!full) {
      print_run_file();
      io.err << "parabench: the load ramp (" << ir.as_param_set().at("load_ramp")
             << " s) did not end by t_end: the final state is at load factor " << v.at("static.load_factor")
             << "\n";
      return finish("not_converged", "static: the load ramp did not end by t_end", 1, summary, &obs.ledger);
    }
  }
  print_run_file();
  if (!static_solve && cl.no_stability_check && summary.peak_energy_ratio > c.stability.energy_factor)
    io.err << "parabench: warning: KE + SE reached " << fmt("%.3g", summary.peak_energy_ratio)
           << " times the energy supplied (a blow-up; with the stability check off the run went on: the "
              "check would have stopped it at "
           << format_param(c.stability.energy_factor) << ")\n";
  if (!static_solve && obs.ledger.started() && obs.ledger.energy_error() > cl.energy_tol)
    io.err << "parabench: warning: energy error " << fmt("%.3g", obs.ledger.energy_error())
           << " at the end exceeds --energy-tol " << format_param(cl.energy_tol)
           << fmt(" (balance %.4g J against the largest energy %.4g J)", obs.ledger.balance(),
                  obs.ledger.energy_scale())
           << "\n";
  if (summary.status != Status::Ok) {
    io.err << "parabench: the run stopped early at t = " << format_time(summary.t_final) << " s ("
           << status_name(summary) << "): " << summary.reason << "\n";
    return finish(status_name(summary), summary.reason, 1, summary, &obs.ledger);
  }
  if (!summary_file.empty()) io.out << "summary: " << summary_file << "\n";
  return finish("ok", summary.reason, 0, summary, &obs.ledger);
}

}  // namespace

int run_command(const std::vector<std::string>& args, const Io& io) {
  try {
    return run_checked(parse_command_line(args), args, io);
  } catch (const InputError& e) {
    // The places that quote user text cut it (excerpt); this bounds whatever a message collected.
    io.err << "parabench: " << bounded_message(e.what()) << "\n";
    return 2;
  } catch (const std::exception& e) {
    io.err << "parabench: error: " << bounded_message(e.what()) << "\n";
    return 1;
  }
}

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  const bool terminal = isatty(STDERR_FILENO) != 0;
  return run_command(args, Io{std::cout, std::cerr, terminal, terminal ? 0.0 : 5.0});
}

}  // namespace para::app
