#pragma once
/// The HDF5 run file (docs/architecture.md §2.7; layout in docs/run-file.md): a RunObserver that
/// writes the resolved parameters and software versions, the mesh, probe histories, snapshots,
/// per-output work statistics and the energy ledger, appending at every output and flushing,
/// so that a run that fails, is interrupted or is killed leaves a readable file with
/// everything up to its last output. An XDMF sidecar (RUN.xdmf, see xdmf.hpp) is rewritten
/// after every snapshot.
///
/// /run status: "running" from construction; at end() the RunSummary's status ("ok",
/// "recoverable", "fatal"; "interrupted" if the run was cancelled); "interrupted" (with the given
/// reason) when interrupt() is called or the writer is destroyed without end() (an exception
/// unwinding the run).
///
/// Claiming the path (before anything is truncated; docs/reliability.md):
///  - the XDMF sidecar may not be the run file itself (`--out X.xdmf`);
///  - an existing file is replaced only with RunFileOptions::overwrite, and even then only if it
///    is empty or a parabench run file (an HDF5 file whose /run has `software.parabench`); an
///    existing sidecar only if it is an XDMF document; neither may be anything but a regular file;
///  - a new file is created with O_EXCL, and the writer holds an exclusive open-file-description
///    lock (fcntl F_OFD_SETLK) on it from before H5Fcreate truncates it until it is closed: a
///    second writer on the same path is refused before it can touch the file. (A lock rather
///    than a temporary file renamed at the end: the file keeps its name while it grows, so a
///    killed run leaves its data where the user asked for it and the sidecar and a running
///    ParaView session can refer to it by that name. OFD locks belong to the open file, so
///    HDF5's own opening and closing of the path cannot drop them, and they are independent of
///    the flock() HDF5 takes.)
/// A write that fails (a full disk) abandons the file without another HDF5 flush or close, so
/// that it keeps what the last completed output flushed; before each output the free space of
/// the file system is compared with what the output needs, so that normally the run stops
/// before the disk is full with status "interrupted" and the reason written.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "para/fe/structural_model.hpp"
#include "para/integrator.hpp"
#include "para/qoi.hpp"
#include "para/run.hpp"

namespace para {

class Hdf5Reader;

/// Everything resolved about a run, written as string attributes of /run.
struct RunInfo {
  /// Keys are attribute names ("problem", "problem.cells", "integrator", "integrator.gamma",
  /// "run.dt", "software.hdf5", …). The writer adds software_versions() for keys not given.
  ParamSet parameters;
};

/// Which outputs also store a full-field snapshot.
struct SnapshotOptions {
  int every = 1;              ///< every k-th output (outputs 0, k, 2k, …); 0 = none by count
  std::vector<double> times;  ///< and the first output at or after each of these times (s)
  /// And the first output at or after each k·period, k = 0, 1, … (s; 0 = none): generated as
  /// the run goes, so that a tiny period or a huge t_end costs no memory.
  double period = 0;
  bool last = true;  ///< and the last output of the run (at end() or interruption)
};

/// How the writer treats the path and the file system.
struct RunFileOptions {
  /// Replace an existing run file (and its sidecar) at the path: only an empty file or a
  /// parabench run file (and an XDMF sidecar); anything else is never replaced.
  bool overwrite = false;
  /// Before each output: stop (status "interrupted", reason "not enough free space ...") when
  /// the file system holds less than twice what the output will add plus a reserve for the
  /// status (free_space_reserve bytes).
  bool check_free_space = true;
  long long free_space_reserve = 64 * 1024;
};

/// Versions of the software the run used: software.parabench (kVersion),
/// software.git_revision (kGitRevision, para/version.hpp), software.hdf5, software.eigen, software.sundials.
ParamSet software_versions();

/// Resolved control of the run loop as "run.*" entries (t_end, dt, output_every, max_cuts,
/// grow_after, max_steps, min_dt (resolved), max_wall, cut_window, max_cuts_in_window, energy).
ParamSet describe_run_control(const RunControl& c);

/// Adds every entry of `from` to `to` as "<prefix>.<key>" (an entry whose key equals `prefix`,
/// such as describe()'s own "integrator", is skipped). Existing keys are overwritten.
void add_params(ParamSet& to, std::string_view prefix, const ParamSet& from);

/// The RunInfo of a run: problem name and parameters, the integrator's name and describe(),
/// the run control and software_versions().
RunInfo make_run_info(std::string_view problem, const ParamSet& problem_params, const Integrator& integ,
                      const RunControl& control);

class Hdf5Writer final : public RunObserver {
 public:
  /// Claims `path` (see above), creates it and writes /run (status "running"), /mesh and the
  /// empty, extendible series. `model` must outlive the writer. `probes` maps a probe name (a
  /// valid HDF5 link name, no '/') to a node index. Throws InputError naming the path when the
  /// path may not be used (it exists, it is locked by another writer, it is not a run file, the
  /// sidecar is the run file) or the file cannot be created, naming the probe when a probe is
  /// bad, or naming the key when a parameter collides with a status attribute (status, reason,
  /// steps, …).
  Hdf5Writer(std::filesystem::path path, RunInfo info, const StructuralModel& model,
             std::map<std::string, int> probes = {}, SnapshotOptions snapshots = {},
             RunFileOptions options = {});
  /// Without end(): marks /run "interrupted" if the file is still open, then closes. Never throws.
  ~Hdf5Writer() override;
  Hdf5Writer(const Hdf5Writer&) = delete;
  Hdf5Writer& operator=(const Hdf5Writer&) = delete;

  /// Appends one row to every series (and a snapshot if selected), updates /run's t_final,
  /// outputs and max_energy_error, and flushes the file. Throws std::runtime_error with the
  /// HDF5 error stack text on a write failure (the file is then abandoned: closed() is true and
  /// the file holds the previous outputs), or naming the free and the needed space when the
  /// free-space check stops the run (the file is then marked "interrupted" and closed).
  void output(const State& s, const StepResult& last, const StepStats& since_output,
              const EnergyLedger& energy) override;
  /// Writes the summary into /run (status, reason, steps, rejected, max_energy_error, t_final,
  /// min_dt, totals) and closes the file. Later calls do nothing.
  void end(const State& s, const RunSummary& summary, const EnergyLedger& energy) override;
  /// The writer keeps the run's checkpoints in /checkpoint.
  bool wants_checkpoints() const override { return true; }
  /// Writes `cp` into /checkpoint (docs/run-file.md): two slots written in turn, each marked
  /// incomplete (sequence −1, flushed) before its data are overwritten and complete (its
  /// sequence number, flushed) after, so that a kill leaves the previous checkpoint readable.
  /// Throws like output() on a write failure. Does nothing once closed.
  void checkpoint(const RunCheckpoint& cp) override;
  /// Records an adaptive run's step attempt for /steps (t, dt, error, outcome; docs/run-file.md):
  /// kept in memory and appended in one block per series at the next flush (output, checkpoint,
  /// end or interruption).
  void attempt(const StepAttempt& a) override;
  /// Adds or replaces string attributes of /run after construction (what the integrator's init()
  /// resolved, e.g. integrator.dt_crit, and the step finally used). Throws InputError on a
  /// reserved name, h5::Error on a write failure.
  void update_parameters(const ParamSet& parameters);
  /// Marks /run status `status` ("interrupted": a signal, an exception; "init_failed" or
  /// "bad_input": the run ended before its first step) with `reason` and closes the file. Does
  /// nothing once closed. Never throws; returns whether the file was marked.
  bool interrupt(std::string_view reason, std::string_view status = "interrupted") noexcept;

  /// Writes the quantities of interest into /qoi: per QoI a float64 attribute NAME (NaN: not
  /// reached) and string attributes NAME.unit, NAME.definition, and NAME.known (float64) when the
  /// answer is known. Call before end(); later calls replace the values. Does nothing once closed.
  void write_qois(const std::vector<QoiValue>& qois);

  /// The run file.
  const std::filesystem::path& path() const;
  /// The XDMF sidecar (the run file's path with extension .xdmf).
  std::filesystem::path xdmf_path() const;
  /// Rows written so far to the per-output series.
  long outputs() const;
  /// Snapshots written so far.
  long snapshots() const;
  /// Whether end() or interrupt() has closed the file.
  bool closed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The latest complete checkpoint of the run file `reader` reads (docs/run-file.md), or nothing if
/// it has none. Throws InputError naming the item if a checkpoint is there but malformed.
std::optional<RunCheckpoint> read_checkpoint(const Hdf5Reader& reader);

/// The sidecar path of a run file: `h5` with its extension replaced by .xdmf.
std::filesystem::path xdmf_path_for(const std::filesystem::path& h5);

}  // namespace para
