#pragma once
/// The software's version and the source revision it was built from (one generated source file,
/// src/para/version.cpp.in, so that a new revision recompiles that file only).
namespace para {

extern const char* const kVersion;      ///< PROJECT_VERSION of the build
extern const char* const kGitRevision;  ///< `git rev-parse --short=12 HEAD` at configure time, or "unknown"

}  // namespace para
