#pragma once
/// RAII owners of SUNDIALS 6.4 objects and the error plumbing shared by the IDA and KINSOL
/// adapters. Model callbacks return Status, mapped to SUNDIALS' 0 / +1 / −1 (Ok / Recoverable /
/// Fatal); C++ exceptions never unwind through SUNDIALS frames: a callback parks them here and
/// the adapter rethrows after the SUNDIALS call returns (after deal.II's
/// call_and_possibly_capture_exception).
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nvector.h>

#include <exception>
#include <memory>
#include <string>

#include "para/status.hpp"

namespace para::sundials {

struct ContextDeleter {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
using Context = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using Vector = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using Matrix = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;

inline Context make_context() {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || !ctx) throw InputError("SUNDIALS: SUNContext_Create failed");
  return Context(ctx);
}

/// SUNDIALS error handler (KINErrHandlerFn / IDAErrHandlerFn signature): keeps the last message
/// in the std::string at `data` instead of printing it; adapters add it to their notes.
inline void keep_message(int, const char* module, const char* function, char* msg, void* data) {
  *static_cast<std::string*>(data) = std::string(module) + " " + function + ": " + msg;
}

/// Status → SUNDIALS callback return value.
constexpr int to_sundials(Status s) {
  return s == Status::Ok ? 0 : (s == Status::Recoverable ? 1 : -1);
}

/// Runs `f` (returning Status) inside a SUNDIALS callback: exceptions are parked in `slot` and
/// reported to SUNDIALS as an unrecoverable failure.
template <class F>
int guarded(std::exception_ptr& slot, F&& f) noexcept {
  try {
    return to_sundials(f());
  } catch (...) {
    if (!slot) slot = std::current_exception();
    return -1;
  }
}

/// Rethrows a parked exception, if any (call right after the SUNDIALS call returns).
inline void rethrow_parked(std::exception_ptr& slot) {
  if (slot) {
    std::exception_ptr e = slot;
    slot = nullptr;
    std::rethrow_exception(e);
  }
}

}  // namespace para::sundials
