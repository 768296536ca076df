#include "para/io/hdf5_writer.hpp"

#include "para/version.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <fstream>
#include <limits>
#include <utility>

#include <Eigen/Core>

#if __has_include(<sundials/sundials_config.h>)
#include <sundials/sundials_config.h>
#endif

#include "para/fe/structural_outputs.hpp"
#include "para/io/hdf5_handle.hpp"
#include "para/io/hdf5_reader.hpp"
#include "para/io/xdmf.hpp"
#include "para/params.hpp"
#include "para/status.hpp"

namespace para {

namespace {

constexpr hsize_t series_chunk_rows = 256;

/// Attributes of /run that the writer owns; a parameter may not use these names.
constexpr std::array<std::string_view, 11> reserved_attributes = {
    "status",  "reason",    "steps",   "rejected", "max_energy_error", "t_final", "min_dt",
    "outputs", "snapshots", "created", "energy"};
constexpr std::string_view totals_prefix = "total.", peak_prefix = "peak_tension";

h5::Handle make_string_type() {
  h5::Handle t(h5::check_id(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose);
  h5::check_ok(H5Tset_size(t.get(), H5T_VARIABLE), "H5Tset_size");
  h5::check_ok(H5Tset_cset(t.get(), H5T_CSET_UTF8), "H5Tset_cset");
  return t;
}

/// Writes the scalar attribute `name` of `obj`: in place if it exists with the same type,
/// otherwise created (replacing one of another type).
void put_attribute(hid_t obj, const std::string& name, hid_t type, const void* value) {
  const htri_t exists = H5Aexists(obj, name.c_str());
  h5::check_ok(static_cast<herr_t>(exists), "H5Aexists '" + name + "'");
  if (exists > 0) {
    {
      h5::Handle attr(
          h5::check_id(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "cannot open attribute '" + name + "'"),
          H5Aclose);
      h5::Handle old_type(h5::check_id(H5Aget_type(attr.get()), "H5Aget_type '" + name + "'"), H5Tclose);
      if (H5Tequal(old_type.get(), type) > 0) {
        h5::check_ok(H5Awrite(attr.get(), type, value), "cannot write attribute '" + name + "'");
        return;
      }
    }
    h5::check_ok(H5Adelete(obj, name.c_str()), "H5Adelete '" + name + "'");
  }
  h5::Handle space(h5::check_id(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose);
  h5::Handle attr(h5::check_id(H5Acreate2(obj, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                               "cannot create attribute '" + name + "'"),
                  H5Aclose);
  h5::check_ok(H5Awrite(attr.get(), type, value), "cannot write attribute '" + name + "'");
}

void put_string(hid_t obj, const std::string& name, const std::string& value) {
  const h5::Handle type = make_string_type();
  const char* p = value.c_str();
  put_attribute(obj, name, type.get(), &p);
}

void put_int(hid_t obj, const std::string& name, long long value) {
  const std::int64_t v = value;
  put_attribute(obj, name, H5T_NATIVE_INT64, &v);
}

void put_real(hid_t obj, const std::string& name, double value) {
  put_attribute(obj, name, H5T_NATIVE_DOUBLE, &value);
}

h5::Handle make_group(hid_t loc, const std::string& name) {
  return h5::Handle(h5::check_id(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                                 "cannot create group '" + name + "'"),
                    H5Gclose);
}

/// A fixed-size dataset `dims` of `file_type`, written from `data` (row-major, `mem_type`).
void write_fixed(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                 const std::vector<hsize_t>& dims, const void* data) {
  h5::Handle space(h5::check_id(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                                "H5Screate_simple '" + name + "'"),
                   H5Sclose);
  h5::Handle d(h5::check_id(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                                       H5P_DEFAULT),
                            "cannot create dataset '" + name + "'"),
               H5Dclose);
  hsize_t count = 1;
  for (const hsize_t n : dims) count *= n;
  if (count > 0)
    h5::check_ok(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                 "cannot write '" + name + "'");
}

/// A virtual dataset `name` (inner dims) showing row `row` of the dataset `source` of this file.
void write_row_view(hid_t loc, const std::string& name, const std::string& source, hsize_t row,
                    const std::vector<hsize_t>& inner) {
  std::vector<hsize_t> src_dims{row + 1}, start{row}, count{1};
  for (const hsize_t n : inner) src_dims.push_back(n), start.push_back(0), count.push_back(n);
  h5::Handle vspace(h5::check_id(H5Screate_simple(static_cast<int>(inner.size()), inner.data(), nullptr),
                                 "H5Screate_simple '" + name + "'"),
                    H5Sclose);
  std::vector<hsize_t> src_max(src_dims);
  src_max[0] = H5S_UNLIMITED;
  h5::Handle sspace(
      h5::check_id(H5Screate_simple(static_cast<int>(src_dims.size()), src_dims.data(), src_max.data()),
                   "H5Screate_simple '" + source + "'"),
      H5Sclose);
  h5::check_ok(
      H5Sselect_hyperslab(sspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
      "H5Sselect_hyperslab '" + source + "'");
  h5::Handle dcpl(h5::check_id(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate"), H5Pclose);
  h5::check_ok(H5Pset_virtual(dcpl.get(), vspace.get(), ".", source.c_str(), sspace.get()),
               "H5Pset_virtual '" + name + "'");
  h5::Handle d(h5::check_id(H5Dcreate2(loc, name.c_str(), H5T_IEEE_F64LE, vspace.get(), H5P_DEFAULT,
                                       dcpl.get(), H5P_DEFAULT),
                            "cannot create virtual dataset '" + name + "'"),
               H5Dclose);
}

/// A chunked dataset of rows × inner (rows extendible without limit), appended one row at a time.
class Series {
 public:
  Series() = default;
  Series(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, std::vector<hsize_t> inner)
      : mem_type_(mem_type), inner_(std::move(inner)), name_(name) {
    row_bytes_ = H5Tget_size(file_type);
    for (const hsize_t n : inner_) row_bytes_ *= n;
    std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{series_chunk_rows};
    hsize_t row_size = 1;
    for (const hsize_t n : inner_) {
      dims.push_back(n);
      maxdims.push_back(n);
      chunk.push_back(std::max<hsize_t>(n, 1));
      row_size *= std::max<hsize_t>(n, 1);
    }
    if (!inner_.empty())
      chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(series_chunk_rows, 4096 / row_size));
    chunk_rows_ = chunk[0];
    h5::Handle space(
        h5::check_id(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()),
                     "H5Screate_simple '" + name + "'"),
        H5Sclose);
    h5::Handle dcpl(h5::check_id(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate"), H5Pclose);
    h5::check_ok(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()),
                 "H5Pset_chunk '" + name + "'");
    dset_ = h5::Handle(h5::check_id(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                                               dcpl.get(), H5P_DEFAULT),
                                    "cannot create dataset '" + name + "'"),
                       H5Dclose);
  }

  /// Appends one row (row-major, inner dims) from `data`.
  void append(const void* data) { append_rows(data, 1); }
  /// Appends `n` rows (row-major, inner dims) from `data` in one extension and one write.
  void append_rows(const void* data, hsize_t n) {
    if (dset_.get() == H5I_INVALID_HID || n == 0) return;  // not created (a zero-size row)
    std::vector<hsize_t> dims{rows_ + n}, start{rows_}, count{n};
    for (const hsize_t n : inner_) {
      dims.push_back(n);
      start.push_back(0);
      count.push_back(n);
    }
    h5::check_ok(H5Dset_extent(dset_.get(), dims.data()), "cannot extend '" + name_ + "'");
    h5::Handle file_space(h5::check_id(H5Dget_space(dset_.get()), "H5Dget_space '" + name_ + "'"), H5Sclose);
    h5::check_ok(
        H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
        "H5Sselect_hyperslab '" + name_ + "'");
    h5::Handle mem_space(h5::check_id(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                                      "H5Screate_simple '" + name_ + "'"),
                         H5Sclose);
    h5::check_ok(H5Dwrite(dset_.get(), mem_type_, mem_space.get(), file_space.get(), H5P_DEFAULT, data),
                 "cannot append to '" + name_ + "'");
    rows_ += n;
  }
  void append(double x) { append(static_cast<const void*>(&x)); }
  void append(int x) { append(static_cast<const void*>(&x)); }
  void append(long long x) { append(static_cast<const void*>(&x)); }
  hsize_t rows() const { return rows_; }
  /// Bytes of file space the next append allocates: a new chunk when the last one is full.
  hsize_t next_allocation() const {
    return dset_.valid() && rows_ % chunk_rows_ == 0 ? chunk_rows_ * row_bytes_ : 0;
  }
  void close() { dset_.reset(); }
  /// Forgets the dataset without closing it (the file is abandoned).
  void abandon() { dset_.release(); }

 private:
  h5::Handle dset_;
  hid_t mem_type_ = H5I_INVALID_HID;
  std::vector<hsize_t> inner_;
  hsize_t rows_ = 0;
  hsize_t chunk_rows_ = 1, row_bytes_ = 0;
  std::string name_;
};

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

double wall_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Whether `p` is a parabench run file: HDF5 with the attribute /run software.parabench.
bool is_run_file(const std::filesystem::path& p) {
  if (H5Fis_hdf5(p.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  const h5::Handle file(f, H5Fclose);
  const bool yes = H5Lexists(f, "run", H5P_DEFAULT) > 0 &&
                   H5Aexists_by_name(f, "run", "software.parabench", H5P_DEFAULT) > 0;
  H5Eclear2(H5E_DEFAULT);
  return yes;
}

/// Whether `p` starts like an XDMF document (what the writer writes as the sidecar).
bool is_xdmf_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  char head[512] = {};
  in.read(head, sizeof head);
  const std::string text(head, static_cast<std::size_t>(in.gcount()));
  return text.rfind("<?xml", 0) == 0 && text.find("<Xdmf") != std::string::npos;
}

bool reserved(std::string_view key) {
  if (key.substr(0, totals_prefix.size()) == totals_prefix) return true;
  if (key.substr(0, peak_prefix.size()) == peak_prefix) return true;
  return std::find(reserved_attributes.begin(), reserved_attributes.end(), key) != reserved_attributes.end();
}

}  // namespace

ParamSet software_versions() {
  h5::prepare_library();  // H5get_libversion starts the library
  ParamSet v;
  v["software.parabench"] = kVersion;
  v["software.git_revision"] = kGitRevision;
  unsigned maj = 0, min = 0, rel = 0;
  if (H5get_libversion(&maj, &min, &rel) >= 0)
    v["software.hdf5"] = std::to_string(maj) + "." + std::to_string(min) + "." + std::to_string(rel);
  else
    v["software.hdf5"] = "unknown";
  v["software.hdf5_headers"] = H5_VERSION;
  v["software.eigen"] = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
                        "." + std::to_string(EIGEN_MINOR_VERSION);
#ifdef SUNDIALS_VERSION
  v["software.sundials"] = SUNDIALS_VERSION;
#else
  v["software.sundials"] = "unknown";
#endif
  return v;
}

ParamSet describe_run_control(const RunControl& c) {
  ParamSet p{{"run.t_end", format_param(c.t_end)},
             {"run.dt", format_param(c.dt)},
             {"run.output_every", format_param(c.output_every)},
             {"run.max_cuts", std::to_string(c.max_cuts)},
             {"run.grow_after", std::to_string(c.grow_after)},
             {"run.grow_max_iters", std::to_string(c.grow_max_iters)},
             {"run.grow_hold_max", std::to_string(c.grow_hold_max)},
             {"run.max_steps", std::to_string(c.max_steps)},
             {"run.max_newton", std::to_string(c.max_newton)},
             {"run.min_dt", format_param(resolved_min_dt(c))},
             {"run.max_wall", format_param(c.max_wall)},
             {"run.cut_window", std::to_string(c.cut_window)},
             {"run.max_cuts_in_window", std::to_string(c.max_cuts_in_window)},
             {"run.energy", c.energy ? "true" : "false"}};
  for (const auto& [k, v] : describe(c.adaptive)) p["run." + k] = v;
  return p;
}

void add_params(ParamSet& to, std::string_view prefix, const ParamSet& from) {
  for (const auto& [k, v] : from) {
    if (k == prefix) continue;
    to[std::string(prefix) + "." + k] = v;
  }
}

RunInfo make_run_info(std::string_view problem, const ParamSet& problem_params, const Integrator& integ,
                      const RunControl& control) {
  RunInfo info;
  info.parameters["problem"] = std::string(problem);
  add_params(info.parameters, "problem", problem_params);
  info.parameters["integrator"] = std::string(integ.name());
  add_params(info.parameters, "integrator", integ.describe());
  for (auto& [k, v] : describe_run_control(control)) info.parameters[k] = v;
  for (auto& [k, v] : software_versions()) info.parameters[k] = v;
  return info;
}

std::filesystem::path xdmf_path_for(const std::filesystem::path& h5) {
  std::filesystem::path p = h5;
  p.replace_extension(".xdmf");
  return p;
}

struct Hdf5Writer::Impl {
  struct Probe {
    std::string name;
    int node = 0;
    h5::Handle group;
    Series t, x, v;
  };
  struct PendingSnapshot {
    bool valid = false;
    long long output = 0;
    State state;
  };
  struct GroupSeries {
    h5::Handle group;
    Series max_tension, end_tension;
  };

  std::filesystem::path path, sidecar;
  const StructuralModel& model;
  SnapshotOptions snap;
  RunFileOptions options;
  int lock_fd = -1;          // the claimed path, locked (F_OFD_SETLK) until closed
  bool created_new = false;  // the path did not exist before this writer

  h5::Handle file;  // declared first: closed last
  h5::Handle run, mesh, probes_group, snapshots_group, stats_group, energy_group;
  h5::Handle steps_group;  // adaptive runs: every step attempt (created at the first)
  Series sp_t, sp_dt, sp_error, sp_outcome;
  // Step attempts not yet in /steps: appended in one block per series at the next flush (an
  // adaptive run makes thousands of attempts between outputs).
  std::vector<double> steps_t, steps_dt, steps_error;
  std::vector<int> steps_outcome;
  void write_pending_steps() {
    if (steps_t.empty()) return;
    const auto n = static_cast<hsize_t>(steps_t.size());
    sp_t.append_rows(steps_t.data(), n);
    sp_dt.append_rows(steps_dt.data(), n);
    sp_error.append_rows(steps_error.data(), n);
    sp_outcome.append_rows(steps_outcome.data(), n);
    steps_t.clear(), steps_dt.clear(), steps_error.clear(), steps_outcome.clear();
  }
  std::vector<Probe> probes;
  Series snap_t, snap_output, snap_u, snap_v, snap_x;
  Series st_t, st_dt;
  std::vector<Series> st_counters;  // one per step_counters() entry, in its order
  Series en_t, en_ke, en_se, en_ext, en_drag, en_damp, en_act, en_balance, en_error;
  // Engineering outputs (structural_outputs.hpp).
  StructuralOutputs results;
  h5::Handle cables_group, cable_groups_group, membranes_group, reactions_group, xdmf_group;
  std::vector<GroupSeries> group_series;
  Series cab_t, mem_t, mem_fraction, re_t, re_force, re_sum;
  Series snap_tension, snap_stress, snap_direction, snap_strain, snap_state;
  std::vector<int> cell_membrane, cell_cable;  ///< scene membrane / cable of each XDMF cell, -1
  std::vector<double> stress_buf, direction_buf, strain_buf, cell_scalar, cell_vector;
  std::vector<int> state_buf, cell_int;
  std::size_t sidecar_grids = 0;  ///< snapshots listed in the sidecar as last written
  double sidecar_written_at = 0;  ///< wall clock (s) of that write

  Eigen::Matrix3Xd x0, u, v, x;
  XdmfLayout layout;
  std::vector<double> snapshot_times;
  std::size_t next_time = 0;
  double next_period_k = 0;  // the next k of SnapshotOptions::period
  PendingSnapshot pending;
  long long outputs = 0;
  double max_energy_error = 0;
  bool closed = false;
  long long checkpoints = 0;  ///< checkpoints written (the next one's sequence number)

  Impl(std::filesystem::path p, const StructuralModel& m, SnapshotOptions s, RunFileOptions o)
      : path(std::move(p)),
        sidecar(xdmf_path_for(path)),
        model(m),
        snap(std::move(s)),
        options(o),
        results(m) {}

  std::string where() const { return "run file '" + path.string() + "'"; }

  void claim();
  void create(const RunInfo& info, const std::map<std::string, int>& probe_nodes);
  /// Empty if the file system has room for the next output (a snapshot if `snapshot`), else why not.
  std::string space_shortage(bool snapshot) const;
  void write_mesh();
  void create_results();
  void write_results(const State& s);
  void write_snapshot(const State& s, long long output);
  void write_snapshot_cells(std::size_t index);
  /// Rewrites the sidecar if `force`, or once the snapshots have grown by a quarter since the
  /// last rewrite, or 5 s after it: O(snapshots) work in all, and always a complete document
  /// listing only data already in the file.
  void update_sidecar(bool force);
  void flush() {
    write_pending_steps();
    h5::check_ok(H5Fflush(file.get(), H5F_SCOPE_LOCAL), "H5Fflush");
  }
  void write_pending_snapshot() {
    if (!pending.valid) return;
    write_snapshot(pending.state, pending.output);
    pending.valid = false;
  }
  void release_lock() noexcept {
    if (lock_fd >= 0) ::close(lock_fd);
    lock_fd = -1;
  }
  /// After a failed write: forgets every handle without closing it, so that HDF5 writes nothing
  /// more to the file (H5Fclose would flush the failed cache again and could overwrite the
  /// superblock with an end of file that the data never reached). The file keeps what the last
  /// successful flush wrote.
  void abandon() noexcept {
    for (auto& p : probes) {
      p.t.abandon(), p.x.abandon(), p.v.abandon();
      p.group.release();
    }
    for (Series* s : all_series()) s->abandon();
    for (h5::Handle* g :
         {&run, &mesh, &probes_group, &snapshots_group, &stats_group, &energy_group, &steps_group})
      g->release();
    file.release();
    H5Eclear2(H5E_DEFAULT);
    release_lock();
    closed = true;
  }
  std::vector<Series*> all_series() {
    std::vector<Series*> all{
        &snap_t,     &snap_output,  &snap_u,      &snap_v,         &snap_x,       &st_t,       &st_dt,
        &en_t,       &en_ke,        &en_se,       &en_ext,         &en_drag,      &en_damp,    &en_act,
        &en_balance, &en_error,     &cab_t,       &mem_t,          &mem_fraction, &re_t,       &re_force,
        &re_sum,     &snap_tension, &snap_stress, &snap_direction, &snap_strain,  &snap_state, &sp_t,
        &sp_dt,      &sp_error,     &sp_outcome};
    for (auto& g : group_series) all.push_back(&g.max_tension), all.push_back(&g.end_tension);
    for (auto& c : st_counters) all.push_back(&c);
    return all;
  }
  /// Closes every handle, the file last. Returns whether the file closed cleanly.
  bool close_all() noexcept {
    for (auto& p : probes) {
      p.t.close(), p.x.close(), p.v.close();
      p.group.reset();
    }
    for (Series* s : all_series()) s->close();
    for (auto& g : group_series) g.group.reset();
    for (h5::Handle* g :
         {&run, &mesh, &probes_group, &snapshots_group, &stats_group, &energy_group, &steps_group,
          &cables_group, &cable_groups_group, &membranes_group, &reactions_group, &xdmf_group})
      g->reset();
    closed = true;
    const bool ok = file.reset();
    release_lock();
    return ok;
  }
};

void Hdf5Writer::Impl::claim() {
  namespace fs = std::filesystem;
  if (sidecar.lexically_normal() == path.lexically_normal())
    throw InputError(where() +
                     ": its XDMF sidecar (the same name with the extension .xdmf) would be the run file "
                     "itself; give the run file another extension, e.g. .h5");
  std::error_code ec;
  const fs::file_status side = fs::status(sidecar, ec);
  if (fs::exists(side)) {
    if (!options.overwrite)
      throw InputError(where() + ": its XDMF sidecar '" + sidecar.string() +
                       "' already exists; not overwritten (--force replaces a run file and its sidecar)");
    if (!fs::is_regular_file(side) || !is_xdmf_file(sidecar))
      throw InputError(
          where() + ": '" + sidecar.string() +
          "', the place of its XDMF sidecar, is not an XDMF file; not overwritten, even with --force");
  }
  const int flags = O_RDWR | O_CREAT | O_CLOEXEC | O_NONBLOCK | (options.overwrite ? 0 : O_EXCL);
  const int fd = ::open(path.c_str(), flags, 0644);
  if (fd < 0) {
    const int e = errno;
    if (e == EEXIST)
      throw InputError(where() + " already exists; not overwritten (--force replaces a parabench run file)");
    throw InputError("cannot create the " + where() + ": " + std::strerror(e));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(where() + " is not a regular file; not used");
  }
  // The lock is taken before anything is truncated (H5Fcreate below), so that a second run on the
  // same path is refused without harming the first run's file.
  struct flock lk {};
  lk.l_type = F_WRLCK;
  lk.l_whence = SEEK_SET;
  lk.l_start = 0;
  lk.l_len = 0;  // the whole file
  if (::fcntl(fd, F_OFD_SETLK, &lk) != 0) {
    const int e = errno;
    ::close(fd);
    if (e == EAGAIN || e == EACCES)
      throw InputError(where() + " is being written by another run (it holds the file's lock); not touched");
    throw InputError(where() + ": cannot lock it: " + std::strerror(e));
  }
  lock_fd = fd;
  created_new = !options.overwrite;  // O_EXCL succeeded
  if (st.st_size > 0 && !is_run_file(path)) {
    release_lock();
    throw InputError(where() + " exists and is not a parabench run file; not overwritten, even with --force");
  }
}

std::string Hdf5Writer::Impl::space_shortage(bool snapshot) const {
  if (!options.check_free_space || lock_fd < 0) return {};
  struct statvfs fs {};
  if (::fstatvfs(lock_fd, &fs) != 0) return {};  // unknown: the writes themselves will tell
  const long double free_bytes =
      static_cast<long double>(fs.f_bavail) * static_cast<long double>(fs.f_frsize);
  // What this output allocates: a new chunk for every series whose last chunk is full (with a
  // page of chunk index each), a snapshot's rows, and the rewritten sidecar.
  long double adds = 4096;
  auto add = [&](const Series& s) {
    if (const hsize_t b = s.next_allocation(); b > 0) adds += static_cast<long double>(b) + 4096;
  };
  for (const auto& p : probes) add(p.t), add(p.x), add(p.v);
  for (const Series* s : const_cast<Impl*>(this)->all_series())
    if (snapshot || (s != &snap_t && s != &snap_output && s != &snap_u && s != &snap_v && s != &snap_x))
      add(*s);
  if (snapshot) {
    std::error_code ec;
    const auto side = std::filesystem::file_size(sidecar, ec);
    const long double side_bytes = ec ? 4096.0L : static_cast<long double>(side);
    adds += side_bytes * (1 + 1.0L / std::max<std::size_t>(snapshot_times.size(), 1)) + 4096;
  }
  const long double need = 2 * adds + static_cast<long double>(options.free_space_reserve);
  if (free_bytes >= need) return {};
  char buf[200];
  std::snprintf(
      buf, sizeof buf,
      "not enough free space on the file system: %.0Lf bytes free, the next output needs about %.0Lf "
      "(twice its size plus a reserve of %lld for the status)",
      free_bytes, need, options.free_space_reserve);
  return buf;
}

void Hdf5Writer::Impl::create(const RunInfo& info, const std::map<std::string, int>& probe_nodes) {
  h5::silence_errors();
  claim();
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) throw InputError("cannot create the run file '" + path.string() + "': " + h5::error_stack());
  file = h5::Handle(f, H5Fclose);

  run = make_group(file.get(), "/run");
  ParamSet params = info.parameters;
  for (const auto& [k, val] : software_versions())
    if (!params.count(k)) params[k] = val;
  for (const auto& [k, val] : params) put_string(run.get(), k, val);
  put_string(run.get(), "status", "running");
  put_string(run.get(), "reason", "");
  put_int(run.get(), "steps", -1);
  put_int(run.get(), "rejected", -1);
  put_real(run.get(), "max_energy_error", 0.0);
  put_real(run.get(), "t_final", std::numeric_limits<double>::quiet_NaN());
  put_real(run.get(), "min_dt", std::numeric_limits<double>::quiet_NaN());
  put_int(run.get(), "outputs", 0);
  put_int(run.get(), "snapshots", 0);
  put_string(run.get(), "created", utc_now());

  write_mesh();

  const hsize_t n = static_cast<hsize_t>(model.n_nodes());
  probes_group = make_group(file.get(), "/probes");
  for (const auto& [name, node] : probe_nodes) {
    Probe p;
    p.name = name;
    p.node = node;
    p.group = make_group(probes_group.get(), name);
    put_int(p.group.get(), "node", node);
    p.t = Series(p.group.get(), "t", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {});
    p.x = Series(p.group.get(), "x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3});
    p.v = Series(p.group.get(), "v", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3});
    probes.push_back(std::move(p));
  }

  snapshots_group = make_group(file.get(), "/snapshots");
  const hid_t sg = snapshots_group.get();
  snap_t = Series(sg, "t", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {});
  snap_output = Series(sg, "output", H5T_STD_I64LE, H5T_NATIVE_LLONG, {});
  snap_u = Series(sg, "u", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3});
  snap_v = Series(sg, "v", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3});
  snap_x = Series(sg, "x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3});

  stats_group = make_group(file.get(), "/stats");
  const hid_t g = stats_group.get();
  auto real_series = [](hid_t loc, const char* name) {
    return Series(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {});
  };
  auto int_series = [](hid_t loc, const char* name) {
    return Series(loc, name, H5T_STD_I32LE, H5T_NATIVE_INT, {});
  };
  st_t = real_series(g, "t");
  st_dt = real_series(g, "dt");
  st_counters.clear();
  for (const CounterSpec& c : step_counters()) {
    const std::string name(c.name);
    st_counters.push_back(c.count ? int_series(g, name.c_str()) : real_series(g, name.c_str()));
  }

  energy_group = make_group(file.get(), "/energy");
  const hid_t e = energy_group.get();
  en_t = real_series(e, "t");
  en_ke = real_series(e, "KE");
  en_se = real_series(e, "SE");
  en_ext = real_series(e, "W_ext");
  en_drag = real_series(e, "W_drag");
  en_damp = real_series(e, "W_damp");
  en_act = real_series(e, "W_act");
  en_balance = real_series(e, "balance");
  en_error = real_series(e, "error");

  create_results();
  write_xdmf(sidecar, layout, snapshot_times);
  sidecar_written_at = wall_seconds();
  flush();
}

void Hdf5Writer::Impl::write_mesh() {
  const Scene& sc = model.scene();
  const int n = model.n_nodes();
  mesh = make_group(file.get(), "/mesh");
  x0.resize(3, n);
  for (int i = 0; i < n; ++i) x0.col(i) = sc.nodes[static_cast<std::size_t>(i)];
  write_fixed(mesh.get(), "x0", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {static_cast<hsize_t>(n), 3}, x0.data());

  std::vector<int> tri, quad, cable, topology, kind, fixed;
  std::vector<char> used(static_cast<std::size_t>(n), 0);
  for (const MembraneElement& m : sc.membranes) {
    auto& dst = m.nodes.size() == 3 ? tri : quad;
    for (const int a : m.nodes) {
      dst.push_back(a);
      used[static_cast<std::size_t>(a)] = 1;
    }
  }
  for (const CableElement& c : sc.cables) {
    cable.push_back(c.nodes[0]);
    cable.push_back(c.nodes[1]);
    used[static_cast<std::size_t>(c.nodes[0])] = used[static_cast<std::size_t>(c.nodes[1])] = 1;
  }
  // The scene element behind each cell, in the cell order below (triangles, quadrilaterals, cables).
  cell_membrane.clear(), cell_cable.clear();
  for (int want : {3, 4})
    for (std::size_t e = 0; e < sc.membranes.size(); ++e)
      if (static_cast<int>(sc.membranes[e].nodes.size()) == want)
        cell_membrane.push_back(static_cast<int>(e)), cell_cable.push_back(-1);
  for (std::size_t k = 0; k < sc.cables.size(); ++k)
    cell_membrane.push_back(-1), cell_cable.push_back(static_cast<int>(k));
  auto cells = [&](const std::vector<int>& conn, int per, int code, std::initializer_list<int> prefix) {
    for (std::size_t e = 0; e < conn.size(); e += static_cast<std::size_t>(per)) {
      topology.push_back(code);
      topology.insert(topology.end(), prefix);
      topology.insert(topology.end(), conn.begin() + static_cast<std::ptrdiff_t>(e),
                      conn.begin() + static_cast<std::ptrdiff_t>(e) + per);
      kind.push_back(per);  // 3 triangle, 4 quadrilateral, 2 cable
    }
  };
  cells(tri, 3, 4, {});
  cells(quad, 4, 5, {});
  cells(cable, 2, 2, {2});
  for (int i = 0; i < n; ++i)
    if (!used[static_cast<std::size_t>(i)]) {
      topology.insert(topology.end(), {1, 1, i});
      kind.push_back(1);
    }
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) fixed.push_back(model.dofs().dof(i, c) < 0 ? 1 : 0);

  const hid_t g = mesh.get();
  write_fixed(g, "tri", H5T_STD_I32LE, H5T_NATIVE_INT, {tri.size() / 3, 3}, tri.data());
  write_fixed(g, "quad", H5T_STD_I32LE, H5T_NATIVE_INT, {quad.size() / 4, 4}, quad.data());
  write_fixed(g, "cable", H5T_STD_I32LE, H5T_NATIVE_INT, {cable.size() / 2, 2}, cable.data());
  write_fixed(g, "fixed", H5T_STD_I32LE, H5T_NATIVE_INT, {static_cast<hsize_t>(n), 3}, fixed.data());
  write_fixed(g, "topology", H5T_STD_I32LE, H5T_NATIVE_INT, {topology.size()}, topology.data());
  write_fixed(g, "cell_kind", H5T_STD_I32LE, H5T_NATIVE_INT, {kind.size()}, kind.data());

  layout.h5_name = path.filename().string();
  layout.n_nodes = n;
  layout.n_cells = static_cast<long>(kind.size());
  layout.topology_size = static_cast<long>(topology.size());
  cell_membrane.resize(kind.size(), -1);  // loose nodes
  cell_cable.resize(kind.size(), -1);
  layout.cell_fields = {{"tension", false, false},           {"stress_1", false, false},
                        {"stress_2", false, false},          {"stress_direction_1", true, false},
                        {"stress_direction_2", true, false}, {"strain_1", false, false},
                        {"strain_2", false, false},          {"membrane_state", false, true}};
  u.setZero(3, n);
  v.setZero(3, n);
  x = x0;
}

void Hdf5Writer::Impl::create_results() {
  const Scene& sc = model.scene();
  const hsize_t n_cables = sc.cables.size(), n_membranes = sc.membranes.size();
  const hsize_t n_supports = results.support_nodes().size();
  auto real_series = [](hid_t loc, const char* name, std::vector<hsize_t> inner = {}) {
    return Series(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, std::move(inner));
  };
  // Per output: cable groups, membrane area fractions, reactions.
  cables_group = make_group(file.get(), "/cables");
  cab_t = real_series(cables_group.get(), "t");
  cable_groups_group = make_group(cables_group.get(), "groups");
  for (const auto& g : results.groups()) {
    GroupSeries gs;
    gs.group = make_group(cable_groups_group.get(), g.name);
    const hid_t gg = gs.group.get();
    put_int(gg, "line", g.is_line ? 1 : 0);
    put_real(gg, "peak_tension", 0.0);
    put_real(gg, "peak_time", std::numeric_limits<double>::quiet_NaN());
    write_fixed(gg, "elements", H5T_STD_I32LE, H5T_NATIVE_INT, {g.cables.size()}, g.cables.data());
    gs.max_tension = real_series(gg, "max_tension");
    if (g.is_line) {
      write_fixed(gg, "end_elements", H5T_STD_I32LE, H5T_NATIVE_INT, {g.line_ends.size(), 2},
                  g.line_ends.data());
      if (!g.line_ends.empty()) gs.end_tension = real_series(gg, "end_tension", {2 * g.line_ends.size()});
    }
    put_real(run.get(), std::string(peak_prefix) + "." + g.name, 0.0);
    put_real(run.get(), std::string(peak_prefix) + "_time." + g.name,
             std::numeric_limits<double>::quiet_NaN());
    group_series.push_back(std::move(gs));
  }
  membranes_group = make_group(file.get(), "/membranes");
  mem_t = real_series(membranes_group.get(), "t");
  mem_fraction = real_series(membranes_group.get(), "area_fraction", {3});
  const auto& area = model.membrane_reference_areas();
  write_fixed(membranes_group.get(), "reference_area", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n_membranes},
              area.data());
  reactions_group = make_group(file.get(), "/reactions");
  write_fixed(reactions_group.get(), "nodes", H5T_STD_I32LE, H5T_NATIVE_INT, {n_supports},
              results.support_nodes().data());
  re_t = real_series(reactions_group.get(), "t");
  if (n_supports > 0) re_force = real_series(reactions_group.get(), "force", {n_supports, 3});
  re_sum = real_series(reactions_group.get(), "sum", {3});
  // Per snapshot, scene order.
  const hid_t sg = snapshots_group.get();
  if (n_cables > 0) snap_tension = real_series(sg, "cable_tension", {n_cables});
  if (n_membranes > 0) {
    snap_stress = real_series(sg, "membrane_stress", {n_membranes, 2});
    snap_direction = real_series(sg, "membrane_stress_direction", {n_membranes, 2, 3});
    snap_strain = real_series(sg, "membrane_strain", {n_membranes, 2});
    snap_state = Series(sg, "membrane_state", H5T_STD_I32LE, H5T_NATIVE_INT, {n_membranes});
  }
  stress_buf.resize(2 * n_membranes);
  direction_buf.resize(6 * n_membranes);
  strain_buf.resize(2 * n_membranes);
  state_buf.resize(n_membranes);
  cell_scalar.resize(cell_membrane.size());
  cell_vector.resize(3 * cell_membrane.size());
  cell_int.resize(cell_membrane.size());
  xdmf_group = make_group(file.get(), "/xdmf");
}

void Hdf5Writer::Impl::write_results(const State& s) {
  results.evaluate_cables(s);
  results.evaluate_membranes(s);
  results.evaluate_reactions(s);
  cab_t.append(s.t);
  const auto& groups = results.groups();
  for (std::size_t g = 0; g < groups.size(); ++g) {
    group_series[g].max_tension.append(groups[g].max_tension);
    group_series[g].end_tension.append(static_cast<const void*>(groups[g].end_tension.data()));
    if (groups[g].peak_time == s.t && groups[g].peak_tension > 0) {  // a new peak
      const hid_t gg = group_series[g].group.get();
      put_real(gg, "peak_tension", groups[g].peak_tension);
      put_real(gg, "peak_time", groups[g].peak_time);
      put_real(run.get(), std::string(peak_prefix) + "." + groups[g].name, groups[g].peak_tension);
      put_real(run.get(), std::string(peak_prefix) + "_time." + groups[g].name, groups[g].peak_time);
    }
  }
  mem_t.append(s.t);
  mem_fraction.append(static_cast<const void*>(results.area_fractions().data()));
  re_t.append(s.t);
  re_force.append(static_cast<const void*>(results.reactions().data()));  // 3 × m column-major = m × 3
  re_sum.append(static_cast<const void*>(results.reaction_sum().data()));
}

void Hdf5Writer::Impl::write_snapshot(const State& s, long long output) {
  model.nodal_motion(s.t, s.u, s.v, &u, &v);  // constrained components: their prescribed motion
  x = x0 + u;
  // Column-major 3 × n is row-major n × 3: the rows of the k × n × 3 datasets.
  snap_u.append(static_cast<const void*>(u.data()));
  snap_v.append(static_cast<const void*>(v.data()));
  snap_x.append(static_cast<const void*>(x.data()));
  snap_output.append(output);
  snap_t.append(s.t);
  // Cell fields from this state (the pending last snapshot is not the latest output's).
  results.evaluate_cables(s);
  results.evaluate_membranes(s);
  const auto& mem = results.membranes();
  for (std::size_t e = 0; e < mem.size(); ++e) {
    for (int k = 0; k < 2; ++k) {
      stress_buf[2 * e + k] = mem[e].stress[k];
      strain_buf[2 * e + k] = mem[e].strain[k];
      for (int i = 0; i < 3; ++i) direction_buf[6 * e + 3 * k + i] = mem[e].stress_direction[k][i];
    }
    state_buf[e] = results.membrane_states()[e];
  }
  snap_tension.append(static_cast<const void*>(results.cable_tension().data()));
  snap_stress.append(static_cast<const void*>(stress_buf.data()));
  snap_direction.append(static_cast<const void*>(direction_buf.data()));
  snap_strain.append(static_cast<const void*>(strain_buf.data()));
  snap_state.append(static_cast<const void*>(state_buf.data()));
  write_snapshot_cells(snapshot_times.size());
  snapshot_times.push_back(s.t);
  put_int(run.get(), "snapshots", static_cast<long long>(snapshot_times.size()));
  flush();
  update_sidecar(false);
}

void Hdf5Writer::Impl::write_snapshot_cells(std::size_t index) {
  // /xdmf/I: x, u, v as views of row I of /snapshots/{x,u,v}; the cell fields in cell order
  // (NaN, or -1 for the state, where a field does not apply).
  const h5::Handle g = make_group(xdmf_group.get(), std::to_string(index));
  const hsize_t n = static_cast<hsize_t>(model.n_nodes()), cells = cell_membrane.size();
  for (const char* f : {"x", "u", "v"})
    write_row_view(g.get(), f, std::string("/snapshots/") + f, index, {n, 3});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto& mem = results.membranes();
  const Vec& tension = results.cable_tension();
  auto scalar = [&](const char* name, auto value) {
    for (std::size_t c = 0; c < cells; ++c) cell_scalar[c] = value(c);
    write_fixed(g.get(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {cells}, cell_scalar.data());
  };
  scalar("tension", [&](std::size_t c) { return cell_cable[c] >= 0 ? tension[cell_cable[c]] : nan; });
  for (int k = 0; k < 2; ++k) {
    const std::string suffix = k == 0 ? "_1" : "_2";
    scalar(("stress" + suffix).c_str(),
           [&](std::size_t c) { return cell_membrane[c] >= 0 ? mem[cell_membrane[c]].stress[k] : nan; });
    scalar(("strain" + suffix).c_str(),
           [&](std::size_t c) { return cell_membrane[c] >= 0 ? mem[cell_membrane[c]].strain[k] : nan; });
    for (std::size_t c = 0; c < cells; ++c)
      for (int i = 0; i < 3; ++i)
        cell_vector[3 * c + i] = cell_membrane[c] >= 0 ? mem[cell_membrane[c]].stress_direction[k][i] : nan;
    write_fixed(g.get(), "stress_direction" + suffix, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {cells, 3},
                cell_vector.data());
  }
  for (std::size_t c = 0; c < cells; ++c)
    cell_int[c] = cell_membrane[c] >= 0 ? results.membrane_states()[cell_membrane[c]] : -1;
  write_fixed(g.get(), "membrane_state", H5T_STD_I32LE, H5T_NATIVE_INT, {cells}, cell_int.data());
}

void Hdf5Writer::Impl::update_sidecar(bool force) {
  const std::size_t k = snapshot_times.size();
  if (k == sidecar_grids) return;
  const double now = wall_seconds();
  if (!force && k > 8 && 4 * k < 5 * sidecar_grids && now - sidecar_written_at < 5.0) return;
  write_xdmf(sidecar, layout, snapshot_times);
  sidecar_grids = k;
  sidecar_written_at = now;
}

Hdf5Writer::Hdf5Writer(std::filesystem::path path, RunInfo info, const StructuralModel& model,
                       std::map<std::string, int> probes, SnapshotOptions snapshots, RunFileOptions options) {
  for (const auto& [name, node] : probes) {
    if (name.empty() || name == "." || name.find('/') != std::string::npos)
      throw InputError("run file '" + path.string() + "': bad probe name '" + name +
                       "' (must be non-empty, without '/')");
    if (node < 0 || node >= model.n_nodes())
      throw InputError("run file '" + path.string() + "': probe '" + name + "' refers to node " +
                       std::to_string(node) + " (the model has " + std::to_string(model.n_nodes()) +
                       " nodes)");
  }
  for (const auto& [key, val] : info.parameters) {
    if (key.empty() || reserved(key))
      throw InputError("run file '" + path.string() + "': parameter name '" + key +
                       "' is reserved for the run status attributes of /run");
  }
  if (!(std::isfinite(snapshots.period) && snapshots.period >= 0))
    throw InputError("run file '" + path.string() + "': snapshot period must be >= 0 (got " +
                     format_param(snapshots.period) + ")");
  if (snapshots.every < 0)
    throw InputError("run file '" + path.string() + "': snapshot every must be >= 0 (got " +
                     std::to_string(snapshots.every) + ")");
  for (const double t : snapshots.times)
    if (!std::isfinite(t))
      throw InputError("run file '" + path.string() + "': snapshot times must be finite");
  std::sort(snapshots.times.begin(), snapshots.times.end());
  if (options.free_space_reserve < 0)
    throw InputError("run file '" + path.string() + "': free_space_reserve must be >= 0");
  impl_ = std::make_unique<Impl>(std::move(path), model, std::move(snapshots), options);
  // A file this writer created and could not set up is removed (while still locked: it is ours).
  auto discard = [&] {
    const bool remove = impl_->created_new && impl_->lock_fd >= 0;
    impl_->close_all();
    if (remove) {
      std::error_code ec;
      std::filesystem::remove(impl_->path, ec);
    }
  };
  try {
    impl_->create(info, probes);
  } catch (const InputError&) {
    discard();
    throw;
  } catch (const std::exception& e) {
    discard();
    throw InputError("cannot set up the " + impl_->where() + ": " + e.what());
  }
}

Hdf5Writer::~Hdf5Writer() {
  if (impl_ && !impl_->closed)
    interrupt("the run file was closed before the run ended (an exception or an interruption)");
}

void Hdf5Writer::output(const State& s, const StepResult& last, const StepStats& since,
                        const EnergyLedger& energy) {
  Impl& m = *impl_;
  if (m.closed) throw std::logic_error(m.where() + ": output() after the file was closed");
  const long long index0 = m.outputs;
  bool snapshot_due = m.snap.every > 0 && index0 % m.snap.every == 0;
  {
    const double tol = 1e-12 + 1e-9 * std::abs(s.t);
    if (m.next_time < m.snap.times.size() && m.snap.times[m.next_time] <= s.t + tol) snapshot_due = true;
    if (m.snap.period > 0 && m.next_period_k * m.snap.period <= s.t + tol) snapshot_due = true;
  }
  if (const std::string why = m.space_shortage(snapshot_due); !why.empty()) {
    // Stop while there is still room for the status: the file keeps every output so far.
    const std::string reason = why + "; stopped before the output at t = " + format_time(s.t) + " s";
    bool marked = false;
    try {
      put_string(m.run.get(), "status", "interrupted");
      put_string(m.run.get(), "reason", reason);
      m.flush();
      marked = true;
    } catch (...) {
    }
    if (marked)
      m.close_all();
    else
      m.abandon();
    throw h5::Error(m.where() + ": " + reason);
  }
  try {
    m.model.nodal_motion(s.t, s.u, s.v, &m.u, &m.v);  // constrained components: their prescribed motion
    m.x = m.x0 + m.u;
    m.write_results(s);
    const double t = s.t;
    const long long index = m.outputs;

    for (auto& p : m.probes) {
      p.t.append(t);
      const Vec3 xp = m.x.col(p.node), vp = m.v.col(p.node);
      p.x.append(static_cast<const void*>(xp.data()));
      p.v.append(static_cast<const void*>(vp.data()));
    }

    m.st_t.append(t);
    m.st_dt.append(last.dt_taken);
    for (std::size_t k = 0; k < step_counters().size(); ++k) {
      const CounterSpec& c = step_counters()[k];
      if (c.count)
        m.st_counters[k].append(since.*c.count);
      else
        m.st_counters[k].append(since.*c.value);
    }

    const bool on = energy.started();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    m.en_t.append(t);
    m.en_ke.append(on ? energy.kinetic() : nan);
    m.en_se.append(on ? energy.strain() : nan);
    m.en_ext.append(on ? energy.w_ext() : nan);
    m.en_drag.append(on ? energy.w_drag() : nan);
    m.en_damp.append(on ? energy.w_damp() : nan);
    m.en_act.append(on ? energy.w_act() : nan);
    m.en_balance.append(on ? energy.balance() : nan);
    m.en_error.append(on ? energy.energy_error() : nan);
    if (on) m.max_energy_error = std::max(m.max_energy_error, energy.energy_error());

    ++m.outputs;
    put_real(m.run.get(), "t_final", t);
    put_int(m.run.get(), "outputs", m.outputs);
    put_real(m.run.get(), "max_energy_error", m.max_energy_error);
    if (index == 0) put_string(m.run.get(), "energy", on ? "on" : "off");

    bool take = m.snap.every > 0 && index % m.snap.every == 0;
    const double tol = 1e-12 + 1e-9 * std::abs(t);
    if (m.snap.period > 0 && m.next_period_k * m.snap.period <= t + tol) {
      take = true;  // the next k with k·period after t
      m.next_period_k = std::max(m.next_period_k + 1, std::floor((t + tol) / m.snap.period) + 1);
    }
    while (m.next_time < m.snap.times.size() && m.snap.times[m.next_time] <= t + tol) {
      take = true;
      ++m.next_time;
    }
    if (take) {
      m.pending.valid = false;
      m.write_snapshot(s, index);  // flushes
    } else {
      if (m.snap.last) {
        m.pending.valid = true;
        m.pending.output = index;
        m.pending.state = s;
      }
      m.flush();
    }
  } catch (const h5::Error& e) {
    m.abandon();
    throw h5::Error(m.where() + ": " + e.what() +
                    " (the file was left as the last completed output flushed it)");
  } catch (const std::runtime_error& e) {  // the sidecar
    m.abandon();
    throw std::runtime_error(m.where() + ": " + e.what() +
                             " (the file was left as the last completed output flushed it)");
  }
}

void Hdf5Writer::end(const State& s, const RunSummary& sum, const EnergyLedger& energy) {
  (void)s, (void)energy;
  Impl& m = *impl_;
  if (m.closed) return;
  try {
    std::string reason = sum.reason;
    if (m.pending.valid) {
      if (const std::string why = m.space_shortage(true); why.empty())
        m.write_pending_snapshot();
      else
        reason +=
            std::string(reason.empty() ? "" : "; ") + "the last state was not written as a snapshot: " + why;
    }
    m.update_sidecar(true);
    const hid_t r = m.run.get();
    put_string(r, "status", status_name(sum));
    put_string(r, "reason", reason);
    put_int(r, "steps", sum.steps);
    put_int(r, "rejected", sum.rejected);
    put_real(r, "max_energy_error", sum.max_energy_error);
    put_real(r, "t_final", sum.t_final);
    put_real(r, "min_dt", sum.min_dt);
    put_int(r, "outputs", m.outputs);
    const StepStats& t = sum.totals;
    for (const CounterSpec& c : step_counters()) {
      if (c.merge != CounterSpec::Merge::Sum) continue;
      const std::string name = "total." + std::string(c.name);
      if (c.count)
        put_int(r, name, t.*c.count);
      else
        put_real(r, name, t.*c.value);
    }
    m.flush();
  } catch (const std::exception& e) {
    m.abandon();
    throw h5::Error(m.where() + ": cannot write the run summary: " + e.what());
  }
  if (!m.close_all()) throw h5::Error(m.where() + ": cannot close the file: " + h5::error_stack());
}

namespace {

/// The checkpoint's scalars, by attribute name (docs/run-file.md, /checkpoint).
std::vector<std::pair<std::string, double*>> checkpoint_scalars(RunCheckpoint& cp, double* energy) {
  return {{"t", &cp.state.t},
          {"dt", &cp.dt},
          {"output_every", &cp.output_every},
          {"grid_t0", &cp.grid_t0},
          {"h", &cp.h},
          {"e_in", &cp.e_in},
          {"max_energy_error", &cp.max_energy_error},
          {"min_dt", &cp.min_dt},
          {"peak_energy_ratio", &cp.peak_energy_ratio},
          {"energy", energy},
          {"ledger.e0", &cp.ledger.e0},
          {"ledger.w_ext", &cp.ledger.w_ext},
          {"ledger.w_drag", &cp.ledger.w_drag},
          {"ledger.w_damp", &cp.ledger.w_damp},
          {"ledger.w_act", &cp.ledger.w_act},
          {"ledger.scale", &cp.ledger.scale}};
}

/// A 1-D float64 dataset `name` of `loc` holding `x`: written in place if it exists with that
/// size, else (re)created.
void put_array(hid_t loc, const std::string& name, const std::vector<double>& x) {
  const hsize_t n = x.size();
  if (H5Lexists(loc, name.c_str(), H5P_DEFAULT) > 0) {
    h5::Handle d(h5::check_id(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "cannot open '" + name + "'"),
                 H5Dclose);
    h5::Handle space(h5::check_id(H5Dget_space(d.get()), "H5Dget_space '" + name + "'"), H5Sclose);
    hsize_t dims[1] = {0};
    if (H5Sget_simple_extent_ndims(space.get()) == 1 &&
        H5Sget_simple_extent_dims(space.get(), dims, nullptr) == 1 && dims[0] == n) {
      if (n > 0)
        h5::check_ok(H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data()),
                     "cannot write '" + name + "'");
      return;
    }
    d.reset();
    h5::check_ok(H5Ldelete(loc, name.c_str(), H5P_DEFAULT), "H5Ldelete '" + name + "'");
  }
  write_fixed(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n}, x.data());
}

h5::Handle open_or_create_group(hid_t loc, const std::string& name) {
  if (H5Lexists(loc, name.c_str(), H5P_DEFAULT) > 0)
    return h5::Handle(
        h5::check_id(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), "cannot open group '" + name + "'"), H5Gclose);
  return make_group(loc, name);
}

std::vector<double> as_vector(const Vec& x) {
  return std::vector<double>(x.data(), x.data() + x.size());
}

}  // namespace

void Hdf5Writer::attempt(const StepAttempt& a) {
  Impl& m = *impl_;
  if (m.closed) return;
  try {
    h5::silence_errors();
    if (!m.steps_group.valid()) {
      m.steps_group = make_group(m.file.get(), "/steps");
      const hid_t g = m.steps_group.get();
      m.sp_t = Series(g, "t", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {});
      m.sp_dt = Series(g, "dt", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {});
      m.sp_error = Series(g, "error", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {});
      m.sp_outcome = Series(g, "outcome", H5T_STD_I32LE, H5T_NATIVE_INT, {});
      put_string(g, "outcome",
                 "1 accepted, 0 rejected by the local error test, -1 failed (Newton: the step halved)");
      put_string(g, "error",
                 "the scaled local error E of the attempt (accepted iff E <= 1; NaN: not measured)");
    }
    m.steps_t.push_back(a.t);
    m.steps_dt.push_back(a.dt);
    m.steps_error.push_back(a.error);
    m.steps_outcome.push_back(static_cast<int>(a.outcome));
  } catch (const std::exception& e) {
    m.abandon();
    throw h5::Error(m.where() + ": cannot record a step attempt: " + e.what() +
                    " (the file was left as the last completed output flushed it)");
  }
}

void Hdf5Writer::checkpoint(const RunCheckpoint& given) {
  Impl& m = *impl_;
  if (m.closed) return;
  try {
    h5::silence_errors();
    const long long sequence = m.checkpoints;
    h5::Handle group = open_or_create_group(m.file.get(), "checkpoint");
    h5::Handle slot = open_or_create_group(group.get(), "slot" + std::to_string(sequence % 2));
    put_int(slot.get(), "sequence", -1);  // incomplete until the data below are flushed
    m.flush();
    RunCheckpoint cp = given;
    double energy = cp.energy ? 1 : 0;
    for (const auto& [name, value] : checkpoint_scalars(cp, &energy)) put_real(slot.get(), name, *value);
    for (const CounterSpec& c : step_counters())
      if (c.merge == CounterSpec::Merge::Sum)
        put_real(slot.get(), "total." + std::string(c.name), counter_value(cp.totals, c));
    put_int(slot.get(), "next_output", cp.next_output);
    put_int(slot.get(), "cuts_in_row", cp.cuts_in_row);
    put_int(slot.get(), "good_in_row", cp.good_in_row);
    put_int(slot.get(), "steps_at_h", cp.steps_at_h);
    put_real(slot.get(), "error_prev", cp.error_prev);
    put_int(slot.get(), "error_rejected", cp.error_rejected ? 1 : 0);
    put_int(slot.get(), "steps", cp.steps);
    put_int(slot.get(), "rejected", cp.rejected);
    put_int(slot.get(), "outputs", cp.outputs);
    put_array(slot.get(), "u", as_vector(cp.state.u));
    put_array(slot.get(), "v", as_vector(cp.state.v));
    put_array(slot.get(), "a", as_vector(cp.state.a));
    put_array(slot.get(), "window", cp.window);
    h5::Handle integ = open_or_create_group(slot.get(), "integrator");
    for (const auto& [name, values] : cp.integrator) put_array(integ.get(), name, values);
    m.flush();
    put_int(slot.get(), "sequence", sequence);
    put_int(group.get(), "count", sequence + 1);
    put_real(group.get(), "t", cp.state.t);
    integ.reset();
    slot.reset();
    group.reset();
    m.flush();
    ++m.checkpoints;
  } catch (const std::exception& e) {
    m.abandon();
    throw h5::Error(m.where() + ": cannot write the checkpoint: " + e.what() +
                    " (the file was left as the last completed output flushed it)");
  }
}

std::optional<RunCheckpoint> read_checkpoint(const Hdf5Reader& r) {
  if (!r.exists("/checkpoint")) return std::nullopt;
  std::string best;
  double best_sequence = -1;
  for (const std::string& slot : r.children("/checkpoint")) {
    const std::string g = "/checkpoint/" + slot;
    if (!r.has_attribute(g, "sequence")) continue;
    const double seq = r.attribute_real(g, "sequence");
    if (seq > best_sequence) best_sequence = seq, best = g;
  }
  if (best.empty()) return std::nullopt;
  RunCheckpoint cp;
  double energy = 0;
  for (const auto& [name, value] : checkpoint_scalars(cp, &energy)) *value = r.attribute_real(best, name);
  cp.energy = energy != 0;
  for (const CounterSpec& c : step_counters()) {
    // A counter added after the checkpoint was written starts from 0.
    const std::string name = "total." + std::string(c.name);
    if (c.merge == CounterSpec::Merge::Sum && r.has_attribute(best, name))
      set_counter(cp.totals, c, r.attribute_real(best, name));
  }
  cp.next_output = static_cast<long>(r.attribute_real(best, "next_output"));
  cp.cuts_in_row = static_cast<int>(r.attribute_real(best, "cuts_in_row"));
  cp.good_in_row = static_cast<int>(r.attribute_real(best, "good_in_row"));
  if (r.has_attribute(best, "steps_at_h"))  // absent before grow_hold_max, whose runs did not count
    cp.steps_at_h = static_cast<int>(r.attribute_real(best, "steps_at_h"));
  if (r.has_attribute(best, "error_prev")) {  // absent in checkpoints written before adaptive steps
    cp.error_prev = r.attribute_real(best, "error_prev");
    cp.error_rejected = r.attribute_real(best, "error_rejected") != 0;
  }
  cp.steps = static_cast<long>(r.attribute_real(best, "steps"));
  cp.rejected = static_cast<long>(r.attribute_real(best, "rejected"));
  cp.outputs = static_cast<long>(r.attribute_real(best, "outputs"));
  auto vec = [&](const std::string& name) {
    const std::vector<double> x = r.read(best + "/" + name);
    return Vec(Eigen::Map<const Vec>(x.data(), static_cast<Eigen::Index>(x.size())));
  };
  cp.state.u = vec("u");
  cp.state.v = vec("v");
  cp.state.a = vec("a");
  if (cp.state.v.size() != cp.state.u.size() || cp.state.a.size() != cp.state.u.size())
    throw InputError(r.path().string() + ": " + best + ": u, v and a differ in size");
  cp.window = r.read(best + "/window");
  if (r.exists(best + "/integrator"))
    for (const std::string& name : r.children(best + "/integrator"))
      cp.integrator[name] = r.read(best + "/integrator/" + name);
  return cp;
}

void Hdf5Writer::update_parameters(const ParamSet& parameters) {
  Impl& m = *impl_;
  if (m.closed) return;
  for (const auto& [key, val] : parameters)
    if (key.empty() || reserved(key))
      throw InputError(m.where() + ": parameter name '" + key +
                       "' is reserved for the run status attributes of /run");
  try {
    for (const auto& [key, val] : parameters) put_string(m.run.get(), key, val);
    m.flush();
  } catch (const std::exception& e) {
    m.abandon();
    throw h5::Error(m.where() + ": cannot update the run parameters: " + e.what());
  }
}

bool Hdf5Writer::interrupt(std::string_view reason, std::string_view status) noexcept {
  if (!impl_ || impl_->closed) return false;
  Impl& m = *impl_;
  try {
    if (m.pending.valid && m.space_shortage(true).empty()) m.write_pending_snapshot();
    put_string(m.run.get(), "status", std::string(status));
    put_string(m.run.get(), "reason", std::string(reason));
    m.flush();
  } catch (...) {
    m.abandon();  // a failed write: no further flush
    return false;
  }
  try {
    m.update_sidecar(true);  // a separate file: its failure leaves the run file as it is
  } catch (...) {
  }
  return m.close_all();
}

void Hdf5Writer::write_qois(const std::vector<QoiValue>& qois) {
  Impl& m = *impl_;
  if (m.closed) return;
  try {
    h5::silence_errors();
    const bool exists = H5Lexists(m.file.get(), "qoi", H5P_DEFAULT) > 0;
    h5::Handle g =
        exists
            ? h5::Handle(h5::check_id(H5Gopen2(m.file.get(), "qoi", H5P_DEFAULT), "H5Gopen2 qoi"), H5Gclose)
            : make_group(m.file.get(), "qoi");
    for (const QoiValue& q : qois) {
      put_real(g.get(), q.name, q.value);
      put_string(g.get(), q.name + ".unit", q.unit);
      put_string(g.get(), q.name + ".definition", q.definition);
      if (!std::isnan(q.known)) put_real(g.get(), q.name + ".known", q.known);
    }
    g.reset();
    m.flush();
  } catch (const std::exception& e) {
    m.abandon();  // a failed write: no further flush
    throw h5::Error(m.where() + ": cannot write the quantities of interest: " + e.what());
  }
}

const std::filesystem::path& Hdf5Writer::path() const {
  return impl_->path;
}
std::filesystem::path Hdf5Writer::xdmf_path() const {
  return impl_->sidecar;
}
long Hdf5Writer::outputs() const {
  return static_cast<long>(impl_->outputs);
}
long Hdf5Writer::snapshots() const {
  return static_cast<long>(impl_->snapshot_times.size());
}
bool Hdf5Writer::closed() const {
  return impl_->closed;
}

}  // namespace para
