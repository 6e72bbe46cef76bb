// Reading and writing cellcal datasets (docs/format.md): a directory with cell.yaml, snapshots.csv,
// observations.csv and optionally truth.yaml. Readers validate everything and throw InputError / InputErrors
// naming the file, line and field; writers are atomic (a dataset directory appears whole or not at all).
#pragma once

#include <string>

#include "problems/cell.h"

namespace cellcal {

constexpr int kFormatVersion = 1;

// Reads DIR/cell.yaml and the files it names (without observations.csv when `with_observations` is false, for
// `cellcal detect`, which writes it). Throws InputError or InputErrors.
Dataset ReadDataset(const std::string& dir, bool with_observations = true);
// DIR/cell.yaml alone.
Cell ReadCellOnly(const std::string& dir);
// Where the dataset keeps its observations (cell.yaml files.observations, default observations.csv).
std::string ObservationsPath(const std::string& dir);

// One image of the dataset: which snapshot and camera it belongs to.
struct ImageEntry {
  int snapshot = 0;  // index into Dataset::snapshots
  int camera = 0;
  std::string path;
};
// The images named by cell.yaml `images`: {manifest: FILE} (CSV snapshot,camera,file) or {pattern: P, camera:
// NAME} (P contains {snapshot}, replaced by each snapshot id). Paths are relative to the dataset directory
// unless absolute. Throws InputError(s) for unknown snapshots or cameras, duplicates and missing files.
std::vector<ImageEntry> ReadImageManifest(const std::string& dir, const Dataset& dataset);
// Reads a truth or result file (same schema): frame names, kinds and poses are checked.
Truth ReadTruth(const std::string& path);

// Writes the dataset (and truth.yaml when `truth` is given) into `dir`, replacing a previous dataset there.
// Refuses (InputError) a `dir` holding any file other than those four.
void WriteDataset(const std::string& dir, const Dataset& dataset, const Truth* truth);

// Text of each file, for writers that want them separately (and for tests).
std::string CellYamlText(const Dataset& dataset);
std::string SnapshotsCsvText(const Dataset& dataset);
std::string ObservationsCsvText(const Dataset& dataset);
std::string TruthYamlText(const Truth& truth, const std::string& kind = "truth");

}  // namespace cellcal
