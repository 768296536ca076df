#pragma once
/// Reads a run file back (tests, studies, tools): datasets as flat row-major vectors or Eigen
/// matrices, attributes as text. The file is opened read-only; a run that is still being
/// written (or was killed) can be read up to its last flush. Layout: docs/run-file.md.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "para/params.hpp"  // ParamSet
#include "para/types.hpp"

namespace para {

class Hdf5Reader {
 public:
  /// Opens `path` read-only. Throws InputError naming the path if it is missing or not HDF5.
  explicit Hdf5Reader(const std::filesystem::path& path);
  ~Hdf5Reader();
  Hdf5Reader(Hdf5Reader&&) noexcept;
  Hdf5Reader& operator=(Hdf5Reader&&) noexcept;

  /// The file that was opened.
  const std::filesystem::path& path() const;
  /// Whether an absolute object path ("/probes/payload/x") names a group or a dataset.
  bool exists(std::string_view object) const;
  /// Whether `object` exists and is a dataset.
  bool is_dataset(std::string_view object) const;
  /// Names of the links in a group, sorted. Throws InputError if it is not a group.
  std::vector<std::string> children(std::string_view group) const;
  /// Dimensions of a dataset (empty for a scalar). Throws InputError if it is not a dataset.
  std::vector<std::size_t> shape(std::string_view dataset) const;
  /// Every value of a numeric dataset, row-major, converted to double.
  std::vector<double> read(std::string_view dataset) const;
  /// Every value of an integer dataset, row-major.
  std::vector<long long> read_int(std::string_view dataset) const;
  /// A 1-D dataset as a k × 1 matrix, a 2-D one as rows × cols.
  MatX matrix(std::string_view dataset) const;
  /// Entry `i` of the first dimension of a 3-D dataset k × n × m, as an n × m matrix.
  MatX slice(std::string_view dataset, std::size_t i) const;

  /// Whether `object` has the attribute `name`.
  bool has_attribute(std::string_view object, std::string_view name) const;
  /// An attribute as text: strings as stored, integers in decimal, reals in the shortest
  /// text that reads back as the same value.
  /// Throws InputError naming the object and attribute if it is missing.
  std::string attribute(std::string_view object, std::string_view name) const;
  /// A numeric attribute (or a string attribute that parses as a number).
  double attribute_real(std::string_view object, std::string_view name) const;
  /// Every attribute of `object` as text.
  ParamSet attributes(std::string_view object = "/run") const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Every attribute of /run of the run file at `path` (status, reason, parameters, versions).
ParamSet read_run_attributes(const std::filesystem::path& path);

}  // namespace para
