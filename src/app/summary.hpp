#pragma once
/// The machine-readable run summary (`parabench --summary FILE.json`, and RUN.summary.json beside
/// every `--out RUN.h5`): what the studies read instead of the text log (docs/studies.md). Layout:
///   { "format": "parabench-summary/1",
///     "status": "ok" | "recoverable" | "fatal" | "interrupted" | "init_failed",
///     "reason": "...", "exit_code": 0,
///     "t_final": s, "t_end": s,
///     "parameters": {every resolved parameter, as in /run},
///     "counters": {steps, rejected, outputs, newton_iters, residual_evals, jacobian_evals,
///                  factorizations, linear_iters, solves, internal_steps, error_test_fails,
///                  nonlinear_fails},
///     "timing": {wall, cpu, assembly, factor, solve}   (s; cpu = this process's CPU time),
///     "energy": {"max_error": ..., "final_balance": J, "scale": J, "W_damp": J, ...},
///     "qoi": {NAME: {"value": x | null, "unit": "...", "definition": "...", "known": x}},
///     "machine": {"cpu_model", "cores", "load_start": [1, 5, 15 min], "load_end": [...],
///                 "host"}, "date": UTC ISO 8601 }
/// Non-finite numbers are written as null. The file is written to FILE.tmp and renamed, so a
/// reader never sees half a summary.
#include <optional>
#include <string>
#include <vector>

#include "para/energy_ledger.hpp"
#include "para/integrator.hpp"
#include "para/qoi.hpp"
#include "para/run.hpp"

namespace para::app {

/// The machine's 1-, 5- and 15-minute load averages (NaN if unknown).
std::vector<double> load_averages();
/// This process's CPU time (s, user + system).
double process_cpu_seconds();

struct SummaryData {
  std::string status, reason;
  int exit_code = 0;
  double t_end = 0;
  ParamSet parameters;
  RunSummary run;
  double wall = 0, cpu = 0;
  const EnergyLedger* energy = nullptr;  ///< null or not started: no energy section
  double energy_tol = 0.05;              ///< --energy-tol: final_error above it is flagged
  std::vector<QoiValue> qois;
  std::vector<double> load_start, load_end;
  /// --steady: the verdict and the measured ratios at the last output (no section without it).
  struct Steady {
    bool converged = false;
    double ke_ratio = 0, residual_ratio = 0, ke_tol = 0, residual_tol = 0;
  };
  std::optional<Steady> steady;
};

/// The summary as JSON text.
std::string summary_json(const SummaryData& d);
/// Writes summary_json(d) to `path` (via path.tmp and a rename). Throws std::runtime_error
/// naming the path when it cannot be written.
void write_summary(const std::string& path, const SummaryData& d);
/// The default summary path of a run file: RUN.h5 → RUN.summary.json.
std::string summary_path_for(const std::string& run_file);

}  // namespace para::app
