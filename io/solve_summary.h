// The summary of `cellcal solve --json` for scripts (docs/cli.md): the verdict, the solver's figures, the
// reprojection RMS per camera and per target, the noise groups (declared, estimated, used), what was
// dropped, the uncertainty of every static frame, the cross-validation and where the time went.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "solver/solve_cell.h"

namespace cellcal {

// `dataset` and `result_file` as the command was given them.
nlohmann::json SolveSummaryJson(const CellSolution& solution,
                                const std::string& dataset,
                                const std::string& result_file);

}  // namespace cellcal
