// Reading the dataset's tables (docs/format.md): snapshots.csv (snapshot ids, sessions and the robot's
// reported flange poses in the declared units and rotation convention) and observations.csv (one detected
// point per row). Every value is checked against cell.yaml; errors name the file, line and column.
#pragma once

#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

std::vector<std::string> SnapshotHeader(const Robot& robot);
// The optional joint columns of snapshots.csv for a kinematic model: q_<joint name>, base to flange.
std::vector<std::string> JointColumns(const KinematicModel& model);
std::vector<Snapshot> ReadSnapshots(const std::string& path, const Cell& cell);
std::vector<Observation> ReadObservations(const std::string& path, const Dataset& dataset);

}  // namespace cellcal
