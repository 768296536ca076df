#include "para/version.hpp"

#include "para/version_stamp.hpp"  // generated at build time (cmake/version_stamp.cmake)

namespace para {

const char* const kVersion = PARA_VERSION_STRING;
const char* const kGitRevision = PARA_GIT_REVISION_STRING;

}  // namespace para
