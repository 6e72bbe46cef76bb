// Gauge and solvability checks made before solving: a problem whose frames are not all fixed by measurements,
// priors or a named reference is refused with the reason and the fix, never solved silently (MODEL.md,
// Gauge).
#pragma once

#include <string>
#include <vector>

#include "problems/cell_problem.h"

namespace cellcal {

// Reasons the gauge is not fixed (empty when it is): no robot and no fixed camera or world target to define
// `world`; an object or a board none of whose targets has a CAD prior or a fixed offset; a camera with no
// observations.
std::vector<std::string> GaugeProblems(const CellProblem& problem);

}  // namespace cellcal
