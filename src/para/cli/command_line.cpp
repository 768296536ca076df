#include "para/cli/command_line.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <utility>

#include "para/excerpt.hpp"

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

int parse_count(const std::string& opt, const std::string& text) {
  const std::optional<long long> v = parse_decimal_integer(text);
  if (!v) throw InputError(opt + ": '" + excerpt(text) + "' is not an integer");
  if (*v < 0 || *v > 1000000000)
    throw InputError(opt + ": " + excerpt(text) + " is out of range (expected 0 .. 1e9)");
  return static_cast<int>(*v);
}

bool is_flag(const std::string& k) {
  return k == "quiet" || k == "help" || k == "steady" || k == "smoke" || k == "force" ||
         k == "no_stability_check" || k == "static" || k == "version";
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
         "                        run (exit 1); default dt * 2^-10\n"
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

CommandLine parse_command_line(const std::vector<std::string>& args) {
  CommandLine c;
  std::set<std::string> seen;                    // normalized option names
  std::map<std::string, std::string> set_names;  // normalized --set name → as typed
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) {
      if (arg == "-h") {
        c.help = true;
        continue;
      }
      throw InputError("unexpected argument '" + excerpt(arg) + "' (options start with --; try --help)");
    }
    std::string key = arg.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = key.find('='); eq != std::string::npos) {
      inline_value = key.substr(eq + 1);
      key.resize(eq);
    }
    const std::string opt = "--" + excerpt(key);
    const std::string k = normalize_key(key);
    const bool flag = is_flag(k);
    c.given.push_back(k);
    if (flag) {
      if (inline_value) throw InputError(opt + ": takes no value");
      if (!seen.insert(k).second) throw InputError(opt + ": given twice");
      (k == "quiet"     ? c.quiet
       : k == "help"    ? c.help
       : k == "steady"  ? c.steady
       : k == "force"   ? c.force
       : k == "smoke"   ? c.smoke
       : k == "static"  ? c.static_solve
       : k == "version" ? c.version
                        : c.no_stability_check) = true;
      continue;
    }
    std::string value;
    if (inline_value) {
      value = *inline_value;
    } else {
      if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0) throw InputError(opt + ": missing value");
      value = args[++i];
    }
    if (k == "set") {
      const auto eq = value.find('=');
      if (eq == std::string::npos || eq == 0)
        throw InputError("--set: expected NAME=VALUE, got '" + excerpt(value) + "'");
      const std::string name = value.substr(0, eq);
      // One parameter, one value: "mesh-size" and "mesh_size" are the same name.
      if (const auto [it, fresh] = set_names.emplace(normalize_key(name), name); !fresh)
        throw InputError("--set: problem parameter '" + excerpt(it->first) + "' given twice" +
                         (it->second == name
                              ? std::string()
                              : " (as '" + excerpt(it->second) + "' and '" + excerpt(name) + "')"));
      c.problem_params.emplace(name, value.substr(eq + 1));
      continue;
    }
    if (!seen.insert(k).second) throw InputError(opt + ": given twice");
    if (k == "problem") {
      c.problem = value;
      c.problem_given = true;
    } else if (k == "scene") {
      c.scene = value;
    } else if (k == "integrator") {
      c.integrator = value;
      c.integrator_given = true;
    } else if (k == "eta") {
      c.eta = parse_nonnegative(opt, value);
    } else if (k == "lambda") {
      c.lambda = parse_nonnegative(opt, value);
    } else if (k == "mesh_size") {
      c.mesh_size = parse_positive(opt, value);
    } else if (k == "dt") {
      c.dt = parse_positive(opt, value);
    } else if (k == "t_end") {
      c.t_end = parse_positive(opt, value);
    } else if (k == "steady_ke_tol") {
      c.steady_ke_tol = parse_positive(opt, value);
    } else if (k == "steady_residual_tol") {
      c.steady_residual_tol = parse_positive(opt, value);
    } else if (k == "output_every") {
      c.output_every = parse_positive(opt, value);
    } else if (k == "snapshot_every") {
      c.snapshot_every = parse_count(opt, value);
    } else if (k == "min_dt") {
      c.min_dt = parse_positive(opt, value);
    } else if (k == "unstable_energy_factor") {
      c.unstable_energy_factor = parse_positive(opt, value);
      if (!(*c.unstable_energy_factor > 1))
        throw InputError(opt + ": " + value + " is out of range (expected > 1)");
    } else if (k == "energy_tol") {
      c.energy_tol = parse_positive(opt, value);
    } else if (k == "max_wall") {
      c.max_wall = parse_positive(opt, value);
    } else if (k == "max_snapshots") {
      c.max_snapshots = parse_count(opt, value);
    } else if (k == "max_steps") {
      c.max_steps = parse_count(opt, value);
      if (*c.max_steps == 0) throw InputError(opt + ": 0 is out of range (expected 1 .. 1e9)");
    } else if (k == "max_newton") {
      c.max_newton = parse_count(opt, value);
      if (*c.max_newton == 0) throw InputError(opt + ": 0 is out of range (expected 1 .. 1e9)");
    } else if (k == "out") {
      if (value.empty()) throw InputError("--out: empty file name");
      c.out = value;
    } else if (k == "summary") {
      if (value.empty()) throw InputError("--summary: empty file name");
      c.summary = value;
    } else if (k == "restart") {
      if (value.empty()) throw InputError("--restart: empty file name");
      c.restart = value;
    } else if (k == "checkpoint_every") {
      c.checkpoint_every = parse_nonnegative(opt, value);
    } else if (k == "help_integrator") {
      c.help_integrator = value;
    } else if (k == "help_problem") {
      c.help_problem = value;
    } else {
      c.integrator_params.emplace(key, value);
    }
  }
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
    if (c.integrator_given && c.integrator != "static")
      throw InputError("--static and --integrator " + excerpt(c.integrator) +
                       ": --static solves for the static equilibrium (integrator 'static'), without a time "
                       "integrator");
    c.integrator = "static";
    c.integrator_given = true;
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
  if (c.problem_given && !c.scene.empty())
    throw InputError("--problem and --scene: give one of them, not both");
  if (c.scene.empty() && c.problem.empty()) throw InputError("--problem: empty name");
  return c;
}

}  // namespace para
