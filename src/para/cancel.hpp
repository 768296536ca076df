#pragma once
/// A cancellation request polled by long computations: the run loop before every step attempt,
/// Newton before every iteration. The caller decides what it means (a signal, a deadline); an
/// empty check is never cancelled. It must be cheap and must not throw.
#include <functional>

namespace para {

using CancelCheck = std::function<bool()>;

/// Whether `c` is set and asks to stop.
inline bool cancel_requested(const CancelCheck& c) {
  return c && c();
}

}  // namespace para
