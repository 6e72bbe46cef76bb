// Reading the dataset's tables (docs/format.md): snapshots.csv (snapshot ids, sessions and the robot's
// reported flange poses in the declared units and rotation convention) and observations.csv (one detected
// point per row). Every value is checked against cell.yaml; errors name the file, line and column.
#pragma once

#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

std::vector<std::string> SnapshotHeader(const Robot& robot);
std::vector<Snapshot> ReadSnapshots(const std::string& path, const Cell& cell);
std::vector<Observation> ReadObservations(const std::string& path, const Dataset& dataset);

}  // namespace cellcal
