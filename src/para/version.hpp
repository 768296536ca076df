#pragma once
/// The software's version and the source revision it was built from (a header generated at build
/// time, para/version_stamp.hpp, included by version.cpp only, so that a new revision recompiles
/// that file only).
namespace para {

extern const char* const kVersion;  ///< PROJECT_VERSION of the build
extern const char* const
    kGitRevision;  ///< `git rev-parse --short=12 HEAD` at build time (+ "-dirty"), or "unknown"

}  // namespace para
