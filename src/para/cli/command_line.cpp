#include "para/cli/command_line.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <utility>

#include "para/cli/run_config.hpp"
#include "para/excerpt.hpp"
#include "para/run.hpp"

namespace para {

namespace {

/// A number as typed (parse_decimal: no spaces, no hexadecimal, finite).
double parse_real(const std::string& opt, const std::string& text) {
  const std::optional<double> x = parse_decimal(text);
  if (!x) throw InputError(opt + ": '" + excerpt(text) + "' is not a finite number");
  return *x;
}

double parse_positive(const std::string& opt, const std::string& text) {
  const double x = parse_real(opt, text);
  if (!(x > 0)) throw InputError(opt + ": " + excerpt(text) + " is out of range (expected > 0)");
  return x;
}

double parse_nonnegative(const std::string& opt, const std::string& text) {
  const double x = parse_real(opt, text);
  if (!(x >= 0)) throw InputError(opt + ": " + excerpt(text) + " is out of range (expected >= 0)");
  return x;
}

bool is_flag(const std::string& k) {
  return k == "quiet" || k == "help" || k == "steady" || k == "smoke" || k == "force" ||
         k == "no_stability_check" || k == "static" || k == "version" || k == "adaptive";
}

/// An option's normalized name as typed on a command line: '_' → '-'.
std::string dashed(std::string k) {
  std::replace(k.begin(), k.end(), '_', '-');
  return k;
}

}  // namespace

const std::vector<std::string>& restart_options() {
  static const std::vector<std::string> names = {"t_end",
                                                 "out",
                                                 "force",
                                                 "summary",
                                                 "quiet",
                                                 "max_steps",
                                                 "max_newton",
                                                 "max_wall",
                                                 "min_dt",
                                                 "max_snapshots",
                                                 "snapshot_every",
                                                 "checkpoint_every",
                                                 "energy_tol",
                                                 "no_stability_check",
                                                 "unstable_energy_factor"};
  return names;
}

std::vector<std::string> without_options(const std::vector<std::string>& args,
                                         const std::vector<std::string>& names) {
  std::vector<std::string> kept;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) {
      kept.push_back(arg);
      continue;
    }
    std::string key = arg.substr(2);
    const bool inline_value = key.find('=') != std::string::npos;
    if (inline_value) key.resize(key.find('='));
    const std::string k = normalize_key(key);
    const bool takes_value =
        !inline_value && !is_flag(k) && i + 1 < args.size() && args[i + 1].rfind("--", 0) != 0;
    if (std::find(names.begin(), names.end(), k) != names.end()) {
      if (takes_value) ++i;
      continue;
    }
    kept.push_back(arg);
    if (takes_value) kept.push_back(args[++i]);
  }
  return kept;
}

std::string command_line_usage() {
  return "usage: parabench [--problem NAME | --scene FILE.json] [--integrator NAME] [--<param> VALUE ...]\n"
         "                 [--set NAME=VALUE ...] [--dt S] [--t-end S] [--output-every S]\n"
         "                 [--snapshot-every K] [--out FILE.h5 [--force]] [--summary FILE.json] [--quiet]\n"
         "       parabench --config RUN.json [any option above, replacing the file's value]\n"
         "       parabench --write-config RUN.h5 > RUN.json\n"
         "       parabench --restart RUN.h5 [--t-end S] [--out NEW.h5] [run-control options]\n"
         "       parabench --help | --help-integrator NAME | --help-problem NAME | --version\n"
         "\n"
         "run options:\n"
         "  --problem NAME        registered problem (default pendulum)\n"
         "  --scene FILE.json     a scene file instead of a registered problem\n"
         "  --integrator NAME     time integrator (default newmark)\n"
         "  --<param> VALUE       a parameter of the chosen integrator (see below; '-' = '_')\n"
         "  --set NAME=VALUE      a parameter of the problem (repeatable)\n"
         "  --eta X               mass-proportional damping eta (1/s): problem parameter eta (its peak for\n"
         "                        problems with a damping ramp); for a scene, a constant eta(t) = X\n"
         "  --lambda X            stiffness-proportional damping lambda (s): problem parameter lambda; for\n"
         "                        a scene, its lambda\n"
         "  --mesh-size H         element size (m): problem parameter mesh_size\n"
         "  --smoke               the problem's smoke variant (coarse, short): problem parameter smoke\n"
         "  --dt S                step (s, > 0); default from the problem or scene\n"
         "  --t-end S             end time (s, > 0); default from the problem or scene\n"
         "  --output-every S      output interval (s, > 0); default from the problem or scene\n"
         "  --snapshot-every K    full-field snapshot at every K-th output (0 = none; default 1)\n"
         "  --min-dt S            smallest step a cut-back may make (s); a step failing there stops the\n"
         "                        run (exit 1); default dt * 2^-10 (with --adaptive dt * 2^-30)\n"
         "  --adaptive            error-controlled steps (newmark, generalized_alpha, hht): a local error\n"
         "                        estimate and a PI controller choose each step, at most --dt\n"
         "                        (docs/adaptive-steps.md)\n"
         "  --rtol R, --atol A    with --adaptive: relative and absolute (m, m/s) tolerances of the local\n"
         "                        error (default 1e-3, 1e-6); without it --rtol is IDA's own\n"
         "  --error-per W         with --adaptive: the error per 'unit_step' (default: the global error\n"
         "                        follows the tolerance) or per 'step' (as IDA)\n"
         "  --grow-max-iters N    after a cut, only steps of at most N Newton iterations count towards\n"
         "                        doubling the step back (0: every accepted step); default: the\n"
         "                        problem's suggestion for the one-step implicit schemes (ringslot 5),\n"
         "                        else 0\n"
         "  --grow-hold-max M     after a cut, the step doubles anyway after M accepted steps at the\n"
         "                        same reduced size, whatever their Newton iterations (0: no bound;\n"
         "                        else >= 4, the steps a doubling needs); default: with the problem's\n"
         "                        default integrator its suggestion (ringslot 48), else 0\n"
         "  --max-steps N         stop the run (exit 1) after N accepted steps; default none\n"
         "  --max-newton N        stop the run (exit 1) once it has taken N Newton iterations (a work\n"
         "                        bound independent of the machine); default none\n"
         "  --max-wall S          stop the run (exit 1) after S seconds of wall time; default none\n"
         "  --max-snapshots N     with --out: refuse a snapshot schedule of more than N snapshots\n"
         "                        (default 10000)\n"
         "  --out FILE.h5         write the HDF5 run file (and FILE.xdmf); default: no file. An existing\n"
         "                        file is not replaced, nor a file another run is writing\n"
         "  --force               with --out: replace an existing parabench run file (never anything else:\n"
         "                        not the scene, the mesh or any other file)\n"
         "  --summary FILE.json   write the run summary (parameters, status, counters, timings, energy,\n"
         "                        quantities of interest); default with --out RUN.h5: RUN.summary.json\n"
         "  --quiet               no progress line\n"
         "  --checkpoint-every S  with --out: a checkpoint (state, step, counters, ledger, integrator\n"
         "                        history) in the run file at the first output at or after every S s of\n"
         "                        simulated time; also at t0, on SIGINT/SIGTERM and at the end; default:\n"
         "                        at every output\n"
         "  --config FILE.json    a run configuration: problem or scene, integrator, their parameters and\n"
         "                        the run options in one JSON file (docs/run-config.md); the command line's\n"
         "                        options replace its values\n"
         "  --write-config RUN.h5 print the resolved configuration a run file records (every parameter\n"
         "                        as the run used it), for --config: the run again from its own output\n"
         "  --restart RUN.h5      continue the run recorded in RUN.h5 from its last checkpoint, with its\n"
         "                        configuration (problem or scene, integrator, parameters, dt, output\n"
         "                        interval); a new run file with --out (RUN.h5 itself is never written).\n"
         "                        Only run-control options may be given with it (--t-end to extend the\n"
         "                        run, --out, limits); the scene and mesh must be unchanged\n"
         "  --unstable-energy-factor X  stop a run as unstable (exit 1) when KE + SE exceeds X times\n"
         "                        the energy supplied (initial + |W_ext| + |W_act|); X > 1, default 10\n"
         "  --no-stability-check  no blow-up detection (a non-finite state still ends the run)\n"
         "  --energy-tol X        flag a final energy error above X (log, summary); default 0.05\n"
         "  --static              the static equilibrium by Newton with load stepping (integrator 'static':\n"
         "                        the run's time is the continuation parameter, the loads rise over\n"
         "                        --load-ramp, default the whole run; --dt the increment, default a tenth\n"
         "                        of the run; an output after every increment unless --output-every)\n"
         "  --steady              steady-state mode: run the (damped) dynamics until KE and the static\n"
         "                        residual are small (dynamic relaxation), and report whether it converged\n"
         "  --steady-ke-tol X     KE <= X * max(SE, |W_ext|) (default 1e-10)\n"
         "  --steady-residual-tol X  |r(t, u, 0, 0)|_inf <= X * |F_ext|_inf (default 1e-6)\n"
         "  --help                this text, every problem and integrator with its parameters\n"
         "  --help-integrator N   the parameters of integrator N\n"
         "  --help-problem N      the parameters of problem N (--set NAME=VALUE) and its description\n"
         "  --version             the version and the source revision of this build\n"
         "exit codes: 0 success, 1 run stopped early, 2 bad input, 130/143 interrupted (SIGINT/SIGTERM)\n";
}

namespace {

/// Applies the options of one source to a CommandLine: the run configuration's (--config),
/// then the command line's, whose values replace the configuration's. `opt` names the option in
/// messages: "--dt" on the command line, "run.json:7:13: run.dt" from a configuration.
class OptionParser {
 public:
  /// `valued` collects the options with a value given by any source.
  OptionParser(CommandLine& c, bool from_config, std::set<std::string>& valued)
      : c_(c), from_config_(from_config), valued_(valued) {}

  /// `key` as typed; `value` empty for a flag given on the command line.
  void apply(const std::string& key, const std::optional<std::string>& value, const std::string& opt) {
    const std::string k = normalize_key(key);
    if (!from_config_) c_.given.push_back(k);
    if (is_flag(k)) {
      if (value && !from_config_) throw InputError(opt + ": takes no value");
      if (!seen_.insert(k).second) throw InputError(opt + ": given twice");
      const bool on = !value || *value == "true";
      (k == "quiet"      ? c_.quiet
       : k == "help"     ? c_.help
       : k == "steady"   ? c_.steady
       : k == "force"    ? c_.force
       : k == "smoke"    ? c_.smoke
       : k == "static"   ? c_.static_solve
       : k == "version"  ? c_.version
       : k == "adaptive" ? c_.adaptive
                         : c_.no_stability_check) = on;
      return;
    }
    if (!value) throw InputError(opt + ": missing value");
    option(key, k, *value, opt);
  }

 private:
  void option(const std::string& key, const std::string& k, const std::string& value,
              const std::string& opt) {
    if (k == "set") {
      const auto eq = value.find('=');
      if (eq == std::string::npos || eq == 0)
        throw InputError("--set: expected NAME=VALUE, got '" + excerpt(value) + "'");
      const std::string name = value.substr(0, eq);
      // One parameter, one value: "mesh-size" and "mesh_size" are the same name.
      if (const auto [it, fresh] = set_names_.emplace(normalize_key(name), name); !fresh)
        throw InputError("--set: problem parameter '" + excerpt(it->first) + "' given twice" +
                         (it->second == name
                              ? std::string()
                              : " (as '" + excerpt(it->second) + "' and '" + excerpt(name) + "')"));
      c_.problem_params.emplace(name, value.substr(eq + 1));
      return;
    }
    if (!seen_.insert(k).second) throw InputError(opt + ": given twice");
    valued_.insert(k);
    if (k == "problem" || k == "scene") {
      // The command line's problem or scene replaces the configuration's (either of them).
      if (!from_config_ && c_.target_from_config) {
        c_.problem_given = false;
        c_.scene.clear();
        c_.target_from_config = false;
      }
      if (from_config_) c_.target_from_config = true;
    }
    if (k == "problem") {
      c_.problem = value;
      c_.problem_given = true;
    } else if (k == "scene") {
      c_.scene = value;
    } else if (k == "integrator") {
      c_.integrator = value;
      c_.integrator_given = true;
      c_.integrator_from_config = from_config_;
    } else if (k == "eta") {
      c_.eta = parse_nonnegative(opt, value);
    } else if (k == "lambda") {
      c_.lambda = parse_nonnegative(opt, value);
    } else if (k == "mesh_size") {
      c_.mesh_size = parse_positive(opt, value);
    } else if (k == "dt") {
      c_.dt = parse_positive(opt, value);
    } else if (k == "t_end") {
      c_.t_end = parse_positive(opt, value);
    } else if (k == "steady_ke_tol") {
      c_.steady_ke_tol = parse_positive(opt, value);
    } else if (k == "steady_residual_tol") {
      c_.steady_residual_tol = parse_positive(opt, value);
    } else if (k == "output_every") {
      c_.output_every = parse_positive(opt, value);
    } else if (k == "snapshot_every") {
      c_.snapshot_every = parse_count(opt, value);
    } else if (k == "min_dt") {
      c_.min_dt = parse_positive(opt, value);
    } else if (k == "unstable_energy_factor") {
      c_.unstable_energy_factor = parse_positive(opt, value);
      if (!(*c_.unstable_energy_factor > 1))
        throw InputError(opt + ": " + value + " is out of range (expected > 1)");
    } else if (k == "energy_tol") {
      c_.energy_tol = parse_positive(opt, value);
    } else if (k == "max_wall") {
      c_.max_wall = parse_positive(opt, value);
    } else if (k == "max_snapshots") {
      c_.max_snapshots = parse_count(opt, value);
    } else if (k == "max_steps") {
      c_.max_steps = parse_count(opt, value);
      if (*c_.max_steps == 0) throw InputError(opt + ": 0 is out of range (expected 1 .. 1e9)");
    } else if (k == "grow_max_iters") {
      c_.grow_max_iters = parse_count(opt, value);
    } else if (k == "grow_hold_max") {
      c_.grow_hold_max = parse_count(opt, value);
      if (const std::string why = grow_hold_max_range_error(*c_.grow_hold_max, RunControl{}.grow_after);
          !why.empty())
        throw InputError(opt + ": " + why);
    } else if (k == "max_newton") {
      c_.max_newton = parse_count(opt, value);
      if (*c_.max_newton == 0) throw InputError(opt + ": 0 is out of range (expected 1 .. 1e9)");
    } else if (k == "out") {
      if (value.empty()) throw InputError("--out: empty file name");
      c_.out = value;
    } else if (k == "summary") {
      if (value.empty()) throw InputError("--summary: empty file name");
      c_.summary = value;
    } else if (k == "restart") {
      if (value.empty()) throw InputError("--restart: empty file name");
      c_.restart = value;
    } else if (k == "config") {
      if (value.empty()) throw InputError("--config: empty file name");
      c_.config = value;
    } else if (k == "write_config") {
      if (value.empty()) throw InputError("--write-config: empty file name");
      c_.write_config = value;
    } else if (k == "rtol" || k == "atol") {
      // The run loop's tolerances with --adaptive; without it, --rtol on the command line is an
      // integrator parameter again (IDA's), see parse().
      const double x = parse_positive(opt, value);
      (k == "rtol" ? c_.rtol : c_.atol) = x;
      c_.tolerance_text[k] = {value, from_config_ ? opt : std::string()};
    } else if (k == "error_per") {
      if (value != "step" && value != "unit_step")
        throw InputError(opt + ": '" + excerpt(value) + "' is not one of step, unit_step");
      c_.error_per = value;
    } else if (k == "checkpoint_every") {
      c_.checkpoint_every = parse_nonnegative(opt, value);
    } else if (k == "help_integrator") {
      c_.help_integrator = value;
    } else if (k == "help_problem") {
      c_.help_problem = value;
    } else {
      c_.integrator_params.emplace(key, value);
    }
  }

  CommandLine& c_;
  bool from_config_;
  std::set<std::string>& valued_;
  std::set<std::string> seen_;                    // normalized option names
  std::map<std::string, std::string> set_names_;  // normalized --set name → as typed
};

/// The configuration's values, applied before the command line's.
void apply_config(CommandLine& c, const RunConfig& f, std::set<std::string>& valued) {
  OptionParser config(c, true, valued);
  if (f.problem) config.apply("problem", f.problem->value, f.problem->where);
  if (f.scene) config.apply("scene", f.scene->value, f.scene->where);
  if (f.integrator) {
    config.apply("integrator", f.integrator->value, f.integrator->where);
    c.config_where["integrator"] = f.integrator->where;
  }
  for (const ConfigEntry& e : f.run) {
    if (e.key == "stability_check")  // the file says what is checked; the command line what is not
      config.apply("no_stability_check", e.value == "true" ? "false" : "true", e.where);
    else
      config.apply(e.key, e.value, e.where);
  }
  for (const ConfigEntry& e : f.parameters) {
    c.config_problem_params[e.key] = e.value;
    c.config_where["parameters." + e.key] = e.where;
  }
  for (const ConfigEntry& e : f.integrator_parameters) {
    c.config_integrator_params[e.key] = e.value;
    c.config_where["integrator_parameters." + e.key] = e.where;
  }
}

}  // namespace

namespace {
CommandLine parse(const std::vector<std::string>& args, const RunConfig* given_config);
}

CommandLine parse_command_line(const std::vector<std::string>& args) {
  return parse(args, nullptr);
}

CommandLine parse_command_line(const std::vector<std::string>& args, const RunConfig& config) {
  return parse(args, &config);
}

namespace {

CommandLine parse(const std::vector<std::string>& args, const RunConfig* given_config) {
  // Split into (key, value) first: --config is read before every other option.
  struct Typed {
    std::string key;
    std::optional<std::string> value;
    std::string opt;
  };
  std::vector<Typed> typed;
  std::optional<std::string> config_file;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) {
      if (arg == "-h") {
        typed.push_back({"help", std::nullopt, "-h"});
        continue;
      }
      throw InputError("unexpected argument '" + excerpt(arg) + "' (options start with --; try --help)");
    }
    Typed t;
    t.key = arg.substr(2);
    if (const auto eq = t.key.find('='); eq != std::string::npos) {
      t.value = t.key.substr(eq + 1);
      t.key.resize(eq);
    }
    t.opt = "--" + excerpt(t.key);
    if (!t.value && !is_flag(normalize_key(t.key))) {
      if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0)
        throw InputError(t.opt + ": missing value");
      t.value = args[++i];
    }
    if (normalize_key(t.key) == "config") {
      if (config_file) throw InputError("--config: given twice");
      if (t.value->empty()) throw InputError("--config: empty file name");
      config_file = *t.value;
    }
    typed.push_back(std::move(t));
  }
  CommandLine c;
  std::set<std::string> seen;  // the options with a value, from the configuration or the command line
  if (config_file && given_config) throw InputError("--config: a configuration is given already");
  if (given_config) apply_config(c, *given_config, seen);
  if (config_file) apply_config(c, read_run_config(*config_file), seen);
  OptionParser command_line(c, false, seen);
  for (const Typed& t : typed) command_line.apply(t.key, t.value, t.opt);
  // The shorthands are problem parameters too: one name, one value.
  for (const auto& [name, value] : c.problem_params) {
    const std::string n = normalize_key(name);
    if ((n == "eta" && c.eta) || (n == "lambda" && c.lambda) || (n == "mesh_size" && c.mesh_size) ||
        (n == "smoke" && c.smoke))
      throw InputError("--" + std::string(n == "mesh_size" ? "mesh-size" : n) + " and --set " +
                       excerpt(name) + "=...: the same problem parameter given twice");
  }
  if (c.no_stability_check && c.unstable_energy_factor)
    throw InputError("--unstable-energy-factor and --no-stability-check: the factor would not be used");
  // The steady-state tolerances mean nothing without --steady: given alone they would be ignored.
  for (const auto& [key, option] : {std::pair{"steady_ke_tol", "--steady-ke-tol"},
                                    std::pair{"steady_residual_tol", "--steady-residual-tol"}})
    if (seen.count(key) && !c.steady) throw InputError(std::string(option) + ": only with --steady");
  if (c.static_solve) {
    // --static is the integrator "static"; --integrator static says the same.
    if (c.steady)
      throw InputError(
          "--static and --steady: two ways to the equilibrium (Newton with load stepping, or "
          "the damped dynamics); give one");
    if (c.integrator_given && c.integrator != "static" && !c.integrator_from_config)
      throw InputError("--static and --integrator " + excerpt(c.integrator) +
                       ": --static solves for the static equilibrium (integrator 'static'), without a time "
                       "integrator");
    c.integrator = "static";
    c.integrator_given = true;
  }
  // Adaptive steps: --rtol and --atol are the run loop's tolerances. Without --adaptive they are
  // integrator parameters given on the command line (IDA's own rtol); in a configuration's "run"
  // they belong to the adaptive steps only (IDA's go into "integrator_parameters").
  if (c.adaptive) {
    if (c.rtol && !(*c.rtol < 1)) {
      const auto& [text, where] = c.tolerance_text.at("rtol");
      throw InputError((where.empty() ? "--rtol" : where) + ": " + text +
                       " is out of range (expected 0 < rtol < 1)");
    }
  } else {
    if (c.error_per) throw InputError("--error-per: only with --adaptive");
    for (const auto& [k, given] : c.tolerance_text) {
      const auto& [text, where] = given;
      if (!where.empty())
        throw InputError(where +
                         ": only with run.adaptive = true (an integrator's own tolerances, such as "
                         "IDA's, go into \"integrator_parameters\")");
      c.integrator_params.emplace(k, text);
    }
    c.rtol.reset();
    c.atol.reset();
  }
  if (c.force && c.out.empty())
    throw InputError("--force: only with --out (it lets --out replace a run file)");
  if (c.checkpoint_every && c.out.empty())
    throw InputError("--checkpoint-every: only with --out (checkpoints are kept in the run file)");
  if (!c.restart.empty()) {
    // A restart continues the recorded configuration: only the run control may be given anew.
    for (const std::string& k : c.given) {
      if (k == "restart") continue;
      const auto& ok = restart_options();
      if (std::find(ok.begin(), ok.end(), k) == ok.end())
        throw InputError(
            "--restart: --" + excerpt(dashed(k)) +
            " would change the recorded configuration (a restart continues the problem or "
            "scene, integrator and parameters recorded in the run file); with --restart only "
            "--t-end, --out, --force, --summary, --quiet, --max-steps, --max-newton, --max-wall, --min-dt, "
            "--max-snapshots, --snapshot-every, --checkpoint-every, --energy-tol, "
            "--no-stability-check, --unstable-energy-factor may be given");
    }
  }
  if (!c.write_config.empty() && c.given.size() != 1)
    throw InputError("--write-config: given alone (it prints the configuration recorded in a run file)");
  if (c.problem_given && !c.scene.empty())
    throw InputError("--problem and --scene: give one of them, not both");
  if (c.scene.empty() && c.problem.empty()) throw InputError("--problem: empty name");
  return c;
}

}  // namespace

int parse_count(const std::string& opt, const std::string& text) {
  const std::optional<long long> v = parse_decimal_integer(text);
  if (!v) throw InputError(opt + ": '" + excerpt(text) + "' is not an integer");
  if (*v < 0 || *v > 1000000000)
    throw InputError(opt + ": " + excerpt(text) + " is out of range (expected 0 .. 1e9)");
  return static_cast<int>(*v);
}

}  // namespace para
