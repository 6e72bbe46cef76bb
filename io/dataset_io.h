// Reading and writing cellcal datasets (docs/format.md): a directory with cell.yaml, snapshots.csv,
// observations.csv and optionally truth.yaml. Readers validate everything and throw InputError / InputErrors
// naming the file, line and field; writers are atomic (a dataset directory appears whole or not at all).
// Frame files (truth, results) are io/frame_file.h, image manifests io/image_manifest.h.
#pragma once

#include <string>

#include "io/frame_file.h"
#include "problems/cell.h"

namespace cellcal {

// Reads DIR/cell.yaml and the files it names (without observations.csv when `with_observations` is false, for
// `cellcal detect`, which writes it). Throws InputError or InputErrors.
Dataset ReadDataset(const std::string& dir, bool with_observations = true);
// DIR/cell.yaml alone.
Cell ReadCellOnly(const std::string& dir);
// Where the dataset keeps its observations (cell.yaml files.observations, default observations.csv).
std::string ObservationsPath(const std::string& dir);

// Writes the dataset (and truth.yaml when `truth` is given) into `dir`, replacing a previous dataset there.
// Refuses (InputError) a `dir` holding any file other than those four.
void WriteDataset(const std::string& dir, const Dataset& dataset, const Truth* truth);

// Text of each file, for writers that want them separately (and for tests).
std::string CellYamlText(const Dataset& dataset);
// An arm's kinematic model as cell.yaml's robot.kinematics holds it, each line after `indent` (lengths in
// m, angles in rad; the estimate lists and prior sigmas where set).
std::string KinematicsYaml(const KinematicModel& model, AngleUnit joint_unit, const std::string& indent);
// `as_read`: the robot's values written with 15 significant digits where that is the computed value to a
// few units in the last place (an imported "-2.69624" stays that, not -2.6962400000000004 from its unit
// conversion); otherwise every value's shortest exact form.
std::string SnapshotsCsvText(const Dataset& dataset, bool as_read = false);
std::string ObservationsCsvText(const Dataset& dataset);

}  // namespace cellcal
