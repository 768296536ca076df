#pragma once
/// Outcomes of physics evaluations and solves, and the exception used for bad input.
#include <stdexcept>
#include <string>
#include <string_view>

namespace para {

/// Result of a physics evaluation, a solve or a step.
/// Recoverable: "retry with a smaller step" (non-finite value, inverted element, Newton diverged).
/// Fatal: stop the run. Maps to SUNDIALS' 0 / +1 / -1.
enum class Status { Ok = 0, Recoverable = 1, Fatal = 2 };

constexpr std::string_view to_string(Status s) {
  switch (s) {
    case Status::Ok:
      return "ok";
    case Status::Recoverable:
      return "recoverable";
    case Status::Fatal:
      return "fatal";
  }
  return "?";
}

/// The worse of two statuses (Fatal > Recoverable > Ok).
constexpr Status worst(Status a, Status b) {
  return static_cast<int>(a) >= static_cast<int>(b) ? a : b;
}

/// Set-up or configuration error: bad parameter, bad mesh, bad scene. The message names
/// what and where (file, line, element, parameter). Never thrown mid-run.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace para
