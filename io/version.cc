// Implementation of the version string (see version.h): CELLCAL_VERSION is defined for this file alone
// (io/CMakeLists.txt) and CELLCAL_GIT_DESCRIBE by the header generated at every build, so that a new commit
// recompiles nothing else.
#include "io/version.h"

#include "git_describe.h"

namespace cellcal {

std::string CellcalVersion() {
  const std::string git = CELLCAL_GIT_DESCRIBE;
  return git.empty() ? std::string(CELLCAL_VERSION) : std::string(CELLCAL_VERSION) + " (" + git + ")";
}

}  // namespace cellcal
