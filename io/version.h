// The version of cellcal: the project's version (CMakeLists.txt) and, when built from a git checkout, the
// commit it was configured at (`git describe --always --dirty`). Printed by `cellcal --version` and written
// into result files, so that a result says which build made it.
#pragma once

#include <string>

namespace cellcal {

// "0.1.0 (5de5fcb)", or "0.1.0" without git.
std::string CellcalVersion();

}  // namespace cellcal
