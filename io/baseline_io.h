// The result file of `cellcal baseline`: the averaging baseline's frames in the schema of a solve's result
// (io/frame_file.h), then its own section: the coarse (global) object poses, the empirical spread of every
// average, and its notes.
#pragma once

#include <string>

#include "solver/baseline.h"

namespace cellcal {

// `method` is written into the provenance as "baseline METHOD".
std::string BaselineYamlText(const BaselineResult& result,
                             const std::string& dataset,
                             const std::string& method);

}  // namespace cellcal
