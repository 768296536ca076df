#pragma once
/// The parabench command line, parsed into plain settings (no registry needed): the run options
/// are checked here; every other `--key VALUE` is kept as an integrator parameter, to be checked
/// against the chosen integrator's declared parameters by the driver. Every error is an
/// InputError whose message names the option.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "para/params.hpp"  // normalize_key
#include "para/status.hpp"

namespace para {

/// What the user asked for.
struct CommandLine {
  std::string problem = "pendulum";  ///< --problem (default when neither it nor --scene is given)
  bool problem_given = false;
  std::string scene;  ///< --scene FILE.json (empty: a registered problem)
  std::string integrator = "newmark";
  bool integrator_given = false;  ///< else the problem's default_integrator() (if any) applies
  ParamSet integrator_params;     ///< key as typed without "--" → value text
  ParamSet problem_params;        ///< from --set NAME=VALUE and the shorthands below
  /// --eta, --lambda, --mesh-size, --smoke: shorthands of the problem parameters eta, lambda,
  /// mesh_size, smoke (for a scene file: --eta, --lambda replace its damping).
  std::optional<double> eta, lambda, mesh_size;
  bool smoke = false;
  std::optional<double> dt, t_end, output_every;  ///< s
  std::optional<int> snapshot_every;              ///< every K-th output
  std::optional<double> min_dt;                   ///< --min-dt S: smallest cut step (default dt·2⁻¹⁰)
  std::optional<double> max_wall;                 ///< --max-wall S: wall-time limit (default none)
  std::optional<int> max_steps;                   ///< --max-steps N: accepted-step limit (default none)
  std::optional<int> max_newton;                  ///< --max-newton N: Newton-iteration limit (default none)
  std::optional<int>
      grow_max_iters;  ///< --grow-max-iters N: RunControl::grow_max_iters (default: the problem's)
  std::optional<int>
      grow_hold_max;  ///< --grow-hold-max M: RunControl::grow_hold_max (default: the problem's)
  std::optional<int> max_snapshots;  ///< --max-snapshots N: snapshot bound (default 10000)
  std::string out;                   ///< --out FILE.h5 (empty: no run file)
  std::string summary;  ///< --summary FILE.json (empty: RUN.summary.json beside --out RUN.h5, else none)
  bool force = false;   ///< --force: --out may replace an existing parabench run file (only that)
  bool quiet = false;
  /// --no-stability-check: no blow-up detection (RunControl::stability.enabled = false).
  bool no_stability_check = false;
  /// --unstable-energy-factor X (> 1): KE + SE above X times the energy supplied is a blow-up.
  std::optional<double> unstable_energy_factor;
  /// --energy-tol X (> 0): a final energy error above X is flagged in the log and the summary.
  double energy_tol = 0.05;
  bool steady = false;  ///< --steady: stop at the steady state (dynamic relaxation)
  /// --static: the quasi-static continuation (integrator "static"; the run's time is the
  /// continuation parameter).
  bool static_solve = false;
  double steady_ke_tol = 1e-10;       ///< --steady-ke-tol: KE ≤ tol · max(SE, |W_ext|)
  double steady_residual_tol = 1e-6;  ///< --steady-residual-tol: ‖r(t, u, 0, 0)‖∞ ≤ tol · ‖F_ext‖∞
  bool help = false;
  bool version = false;         ///< --version: the version and the source revision
  std::string help_integrator;  ///< --help-integrator NAME
  std::string help_problem;     ///< --help-problem NAME
  /// --restart RUN.h5: continue the run recorded in RUN.h5 from its last checkpoint.
  std::string restart;
  /// --adaptive: error-controlled steps (the Newmark family; RunControl::adaptive), with
  /// --rtol R, --atol A (m, m/s) and --error-per step|unit_step; without --adaptive, --rtol is an
  /// integrator parameter (IDA's).
  bool adaptive = false;
  std::optional<double> rtol, atol;
  std::optional<std::string> error_per;
  /// rtol, atol as given: the text, and where a configuration gave it ("" on the command line).
  std::map<std::string, std::pair<std::string, std::string>> tolerance_text;
  /// --checkpoint-every S: simulated time between checkpoints in the run file (s; default: at
  /// every output).
  std::optional<double> checkpoint_every;
  /// --config FILE.json: a run configuration (run_config.hpp) read before the command line, whose
  /// options replace its values. Its problem and integrator parameters are kept apart from the
  /// command line's (which replace them by name or alias when the problem and the integrator are
  /// known); config_where["parameters.eta"] is "FILE:LINE:COL: parameters.eta" for messages.
  std::string config;
  ParamSet config_problem_params, config_integrator_params;
  std::map<std::string, std::string> config_where;
  bool target_from_config = false;      ///< the problem or scene is the configuration's
  bool integrator_from_config = false;  ///< the integrator is the configuration's
  /// --write-config RUN.h5: print the resolved configuration recorded in a run file (as JSON, for
  /// --config) and exit.
  std::string write_config;
  /// Every option given on the command line, normalized ("t_end", "set", "gamma", …), in command-line order.
  std::vector<std::string> given;
};

/// The options a --restart may be given with: the ones that control the run, not the model or
/// the integrator (t_end, out, force, summary, quiet, max_steps, max_wall, min_dt, max_snapshots,
/// snapshot_every, checkpoint_every, energy_tol, no_stability_check, unstable_energy_factor).
const std::vector<std::string>& restart_options();

/// `args` without the options whose normalized names are in `names` (with their values).
std::vector<std::string> without_options(const std::vector<std::string>& args,
                                         const std::vector<std::string>& names);

/// The usage line and the run options, for --help.
std::string command_line_usage();

/// A count 0 … 10⁹ in decimal; InputError naming `what` (an option, or a recorded setting and its
/// file) if the text is no integer or out of that range.
int parse_count(const std::string& what, const std::string& text);

/// Parses `args` (without the program name). `--key=VALUE` equals `--key VALUE`; '-' and '_'
/// are the same in option names. Throws InputError naming the option on a missing, unparsable
/// or out-of-range value, an option given twice, or both --problem and --scene.
CommandLine parse_command_line(const std::vector<std::string>& args);

struct RunConfig;
/// The same with the values of a run configuration (run_config.hpp) under those of `args` (what
/// --config FILE does; `args` may not give --config again).
CommandLine parse_command_line(const std::vector<std::string>& args, const RunConfig& config);

}  // namespace para
