#pragma once
/// RAII ownership of HDF5 identifiers and the text of HDF5's error stack, shared by the run-file
/// writer and reader. Internal to para_core: it includes <hdf5.h>, which no public header does.
#include <hdf5.h>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace para::h5 {

/// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      close_ = o.close_;
    }
    return *this;
  }
  ~Handle() { reset(); }

  /// Closes the identifier (if any); returns whether the close succeeded.
  bool reset() noexcept {
    bool ok = true;
    if (id_ >= 0 && close_) ok = close_(id_) >= 0;
    id_ = H5I_INVALID_HID;
    return ok;
  }
  /// Gives up the identifier without closing it (a file abandoned after a failed write must not
  /// be flushed again by H5Fclose).
  void release() noexcept { id_ = H5I_INVALID_HID; }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

/// H5dont_atexit(): no HDF5 shutdown at exit. After a failed write (a full disk) HDF5 1.10's
/// shutdown flushes the failed file again and can crash or overwrite its superblock; the writer
/// and the reader close every identifier themselves. It must come before the first other HDF5
/// call (any call starts the library and registers the shutdown), hence at static
/// initialization of every program that includes this header (the inline variable below), and
/// again (harmlessly) before the writer's and the reader's first call.
inline bool prepare_library() noexcept {
  static const bool once = [] {
    H5dont_atexit();  // fails harmlessly if the library was already started
    return true;
  }();
  return once;
}
inline const bool library_prepared = prepare_library();

/// Turns off HDF5's automatic printing of errors to stderr (process-wide): the callers report
/// errors themselves, with the stack text below.
inline void silence_errors() {
  prepare_library();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

/// The current default error stack as text, outermost call first and the innermost (where the
/// system error is) last, the frames between elided ("H5Fflush: unable to flush file's cached
/// information; …; H5FD__sec2_write: file write failed: errno = 27, error message = 'File too
/// large'"); clears the stack. Empty if nothing was recorded.
inline std::string error_stack() {
  std::vector<std::string> frames;
  auto walk = [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
    std::string desc = e->desc ? e->desc : "";
    // A system call's frame: "file write failed: time = …, filename = …, errno = 27, error
    // message = 'File too large', buf = …": keep what failed and the errno.
    if (const auto at = desc.find("errno = "); at != std::string::npos) {
      const auto colon = desc.find(':');
      auto end = desc.find("', ", at);
      end = end == std::string::npos ? desc.size() : end + 1;
      desc = desc.substr(0, colon == std::string::npos ? 0 : colon) + ": " + desc.substr(at, end - at);
    }
    for (char& c : desc)
      if (c == '\n') c = ' ';
    static_cast<std::vector<std::string>*>(data)->push_back(std::string(e->func_name ? e->func_name : "?") +
                                                            ": " + desc);
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, walk, &frames);
  H5Eclear2(H5E_DEFAULT);
  std::string text;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames.size() > 3 && i > 0 && i + 1 < frames.size()) {
      if (i == 1) text += "; …";
      continue;
    }
    text += (text.empty() ? "" : "; ") + frames[i];
  }
  return text;
}

/// An HDF5 call that failed after set-up (mid-run, or reading a file that opened).
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// `id` if valid; otherwise throws Error("`what`: <HDF5 error stack>").
inline hid_t check_id(hid_t id, const std::string& what) {
  if (id < 0) throw Error(what + ": " + error_stack());
  return id;
}

/// Throws Error("`what`: <HDF5 error stack>") if `status` < 0.
inline void check_ok(herr_t status, const std::string& what) {
  if (status < 0) throw Error(what + ": " + error_stack());
}

}  // namespace para::h5
