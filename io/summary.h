// What a dataset holds, for `cellcal validate`: counts per camera, per target and per session, and warnings
// about things that read fine but will not help a calibration (an unseen camera, a repeated static image).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "problems/cell_problem.h"

namespace cellcal {

struct DatasetSummary {
  nlohmann::json
      json;          // keys: cameras, targets, objects, sessions, snapshots, observations (counts) + details
  std::string text;  // the same for people
};

DatasetSummary Summarize(const CellProblem& problem);

}  // namespace cellcal
