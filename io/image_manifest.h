// The images of a dataset (docs/format.md, cell.yaml `images`): a manifest file (CSV snapshot,camera,file) or
// a file name pattern for one camera ({snapshot} replaced by each snapshot id). Paths are relative to the
// dataset directory unless absolute.
#pragma once

#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

// One image of the dataset: which snapshot and camera it belongs to.
struct ImageEntry {
  int snapshot = 0;  // index into Dataset::snapshots
  int camera = 0;
  std::string path;
};

// Throws InputError(s) for unknown snapshots or cameras, duplicates and missing files.
std::vector<ImageEntry> ReadImageManifest(const std::string& dir, const Dataset& dataset);

}  // namespace cellcal
