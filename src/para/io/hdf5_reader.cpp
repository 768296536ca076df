#include "para/io/hdf5_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>

#include "para/io/hdf5_handle.hpp"
#include "para/status.hpp"

namespace para {

namespace {

/// Shortest text that reads back as the same double ("0.1", not "0.10000000000000001").
std::string real_text(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

}  // namespace

struct Hdf5Reader::Impl {
  std::filesystem::path path;
  h5::Handle file;

  std::string where() const { return "run file '" + path.string() + "'"; }

  [[noreturn]] void fail(const std::string& what) const {
    const std::string stack = h5::error_stack();
    throw InputError(where() + ": " + what + (stack.empty() ? "" : " (" + stack + ")"));
  }

  bool exists(std::string_view object) const {
    if (object.empty() || object.front() != '/') return false;
    if (object == "/") return true;
    std::string partial;
    std::size_t pos = 1;
    while (pos <= object.size()) {
      const std::size_t next = std::min(object.find('/', pos), object.size());
      partial = std::string(object.substr(0, next));
      const htri_t l = H5Lexists(file.get(), partial.c_str(), H5P_DEFAULT);
      if (l <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return false;
      }
      pos = next + 1;
    }
    const htri_t o = H5Oexists_by_name(file.get(), partial.c_str(), H5P_DEFAULT);
    H5Eclear2(H5E_DEFAULT);
    return o > 0;
  }

  h5::Handle open_object(std::string_view object) const {
    if (!exists(object)) fail("no object '" + std::string(object) + "'");
    const hid_t id = H5Oopen(file.get(), std::string(object).c_str(), H5P_DEFAULT);
    if (id < 0) fail("cannot open '" + std::string(object) + "'");
    return h5::Handle(id, H5Oclose);
  }

  h5::Handle open_dataset(std::string_view name) const {
    if (!exists(name)) fail("no dataset '" + std::string(name) + "'");
    const hid_t id = H5Dopen2(file.get(), std::string(name).c_str(), H5P_DEFAULT);
    if (id < 0) fail("'" + std::string(name) + "' is not a dataset");
    return h5::Handle(id, H5Dclose);
  }

  std::vector<std::size_t> shape(hid_t dset, std::string_view name) const {
    h5::Handle space(H5Dget_space(dset), H5Sclose);
    if (!space.valid()) fail("cannot get the dataspace of '" + std::string(name) + "'");
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) fail("cannot get the rank of '" + std::string(name) + "'");
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    return {dims.begin(), dims.end()};
  }

  template <class T>
  std::vector<T> read(std::string_view name, hid_t mem_type) const {
    const h5::Handle d = open_dataset(name);
    std::size_t count = 1;
    for (const std::size_t n : shape(d.get(), name)) count *= n;
    std::vector<T> out(count);
    if (count > 0 && H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
      fail("cannot read '" + std::string(name) + "'");
    return out;
  }

  std::string attribute(std::string_view object, std::string_view name) const {
    const h5::Handle obj = open_object(object);
    const std::string aname(name);
    if (H5Aexists(obj.get(), aname.c_str()) <= 0)
      fail("'" + std::string(object) + "' has no attribute '" + aname + "'");
    const h5::Handle attr(H5Aopen(obj.get(), aname.c_str(), H5P_DEFAULT), H5Aclose);
    if (!attr.valid()) fail("cannot open attribute '" + aname + "' of '" + std::string(object) + "'");
    return attribute_text(attr.get(), std::string(object) + "@" + aname);
  }

  std::string attribute_text(hid_t attr, const std::string& label) const {
    const h5::Handle type(H5Aget_type(attr), H5Tclose);
    const h5::Handle space(H5Aget_space(attr), H5Sclose);
    if (!type.valid() || !space.valid()) fail("cannot inspect attribute " + label);
    if (H5Sget_simple_extent_npoints(space.get()) != 1) fail("attribute " + label + " is not a scalar");
    switch (H5Tget_class(type.get())) {
      case H5T_STRING: {
        if (H5Tis_variable_str(type.get()) > 0) {
          const h5::Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
          H5Tset_size(mem.get(), H5T_VARIABLE);
          H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
          char* p = nullptr;
          if (H5Aread(attr, mem.get(), &p) < 0) fail("cannot read attribute " + label);
          std::string s = p ? p : "";
          H5free_memory(p);
          return s;
        }
        const std::size_t n = H5Tget_size(type.get());
        std::string s(n, '\0');
        const h5::Handle mem(H5Tcopy(type.get()), H5Tclose);
        if (H5Aread(attr, mem.get(), s.data()) < 0) fail("cannot read attribute " + label);
        s.resize(s.find('\0') == std::string::npos ? n : s.find('\0'));
        return s;
      }
      case H5T_INTEGER: {
        long long v = 0;
        if (H5Aread(attr, H5T_NATIVE_LLONG, &v) < 0) fail("cannot read attribute " + label);
        return std::to_string(v);
      }
      case H5T_FLOAT: {
        double v = 0;
        if (H5Aread(attr, H5T_NATIVE_DOUBLE, &v) < 0) fail("cannot read attribute " + label);
        return real_text(v);
      }
      default:
        fail("attribute " + label + " is neither text nor a number");
    }
  }
};

Hdf5Reader::Hdf5Reader(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  h5::silence_errors();
  impl_->path = path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError("run file '" + path.string() + "' does not exist");
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw InputError("cannot open the run file '" + path.string() + "': " + h5::error_stack());
  impl_->file = h5::Handle(f, H5Fclose);
}

Hdf5Reader::~Hdf5Reader() = default;
Hdf5Reader::Hdf5Reader(Hdf5Reader&&) noexcept = default;
Hdf5Reader& Hdf5Reader::operator=(Hdf5Reader&&) noexcept = default;

const std::filesystem::path& Hdf5Reader::path() const {
  return impl_->path;
}

bool Hdf5Reader::exists(std::string_view object) const {
  return impl_->exists(object);
}

bool Hdf5Reader::is_dataset(std::string_view object) const {
  if (!impl_->exists(object)) return false;
  H5O_info_t info;
  const herr_t s = H5Oget_info_by_name(impl_->file.get(), std::string(object).c_str(), &info, H5P_DEFAULT);
  H5Eclear2(H5E_DEFAULT);
  return s >= 0 && info.type == H5O_TYPE_DATASET;
}

std::vector<std::string> Hdf5Reader::children(std::string_view group) const {
  if (!impl_->exists(group)) impl_->fail("no group '" + std::string(group) + "'");
  const h5::Handle g(H5Gopen2(impl_->file.get(), std::string(group).c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) impl_->fail("'" + std::string(group) + "' is not a group");
  std::vector<std::string> names;
  auto visit = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  hsize_t idx = 0;
  if (H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, visit, &names) < 0)
    impl_->fail("cannot list '" + std::string(group) + "'");
  return names;
}

std::vector<std::size_t> Hdf5Reader::shape(std::string_view dataset) const {
  const h5::Handle d = impl_->open_dataset(dataset);
  return impl_->shape(d.get(), dataset);
}

std::vector<double> Hdf5Reader::read(std::string_view dataset) const {
  return impl_->read<double>(dataset, H5T_NATIVE_DOUBLE);
}

std::vector<long long> Hdf5Reader::read_int(std::string_view dataset) const {
  return impl_->read<long long>(dataset, H5T_NATIVE_LLONG);
}

MatX Hdf5Reader::matrix(std::string_view dataset) const {
  const std::vector<std::size_t> dims = shape(dataset);
  if (dims.size() != 1 && dims.size() != 2)
    impl_->fail("'" + std::string(dataset) + "' has rank " + std::to_string(dims.size()) + ", not 1 or 2");
  const std::vector<double> v = read(dataset);
  const auto rows = static_cast<Eigen::Index>(dims[0]);
  const auto cols = static_cast<Eigen::Index>(dims.size() == 2 ? dims[1] : 1);
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(v.data(),
                                                                                                  rows, cols);
}

MatX Hdf5Reader::slice(std::string_view dataset, std::size_t i) const {
  const h5::Handle d = impl_->open_dataset(dataset);
  const std::vector<std::size_t> dims = impl_->shape(d.get(), dataset);
  if (dims.size() != 3) impl_->fail("'" + std::string(dataset) + "' is not a 3-D dataset");
  if (i >= dims[0])
    impl_->fail("'" + std::string(dataset) + "' has " + std::to_string(dims[0]) + " entries, no index " +
                std::to_string(i));
  const h5::Handle space(H5Dget_space(d.get()), H5Sclose);
  const hsize_t start[3] = {i, 0, 0}, count[3] = {1, dims[1], dims[2]};
  if (H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0)
    impl_->fail("cannot select entry " + std::to_string(i) + " of '" + std::string(dataset) + "'");
  const h5::Handle mem(H5Screate_simple(3, count, nullptr), H5Sclose);
  std::vector<double> v(dims[1] * dims[2]);
  if (!v.empty() && H5Dread(d.get(), H5T_NATIVE_DOUBLE, mem.get(), space.get(), H5P_DEFAULT, v.data()) < 0)
    impl_->fail("cannot read entry " + std::to_string(i) + " of '" + std::string(dataset) + "'");
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      v.data(), static_cast<Eigen::Index>(dims[1]), static_cast<Eigen::Index>(dims[2]));
}

bool Hdf5Reader::has_attribute(std::string_view object, std::string_view name) const {
  if (!impl_->exists(object)) return false;
  const htri_t e = H5Aexists_by_name(impl_->file.get(), std::string(object).c_str(),
                                     std::string(name).c_str(), H5P_DEFAULT);
  H5Eclear2(H5E_DEFAULT);
  return e > 0;
}

std::string Hdf5Reader::attribute(std::string_view object, std::string_view name) const {
  return impl_->attribute(object, name);
}

double Hdf5Reader::attribute_real(std::string_view object, std::string_view name) const {
  const std::string text = attribute(object, name);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size())
    impl_->fail("attribute '" + std::string(name) + "' of '" + std::string(object) + "' is not a number ('" +
                text + "')");
  return v;
}

ParamSet Hdf5Reader::attributes(std::string_view object) const {
  const h5::Handle obj = impl_->open_object(object);
  // Names first (no exception may cross HDF5's C callback), then each value.
  std::vector<std::string> names;
  auto visit = [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  hsize_t idx = 0;
  if (H5Aiterate2(obj.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, visit, &names) < 0)
    impl_->fail("cannot list the attributes of '" + std::string(object) + "'");
  ParamSet out;
  for (const std::string& name : names) {
    const h5::Handle attr(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
    if (!attr.valid()) impl_->fail("cannot open attribute '" + name + "' of '" + std::string(object) + "'");
    out[name] = impl_->attribute_text(attr.get(), std::string(object) + "@" + name);
  }
  return out;
}

ParamSet read_run_attributes(const std::filesystem::path& path) {
  return Hdf5Reader(path).attributes("/run");
}

}  // namespace para
