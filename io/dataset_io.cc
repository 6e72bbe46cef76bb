// Reading a dataset directory (docs/format.md): cell.yaml and the tables it names.
#include "io/dataset_io.h"

#include <filesystem>

#include "io/cell_reader.h"
#include "io/table_reader.h"
#include "io/yaml_field.h"

namespace cellcal {
namespace fs = std::filesystem;

Dataset ReadDataset(const std::string& dir, bool with_observations) {
  if (!fs::is_directory(dir))
    throw InputError(dir, 0, "", "not a directory (expected a dataset directory holding cell.yaml)");
  Dataset d;
  CellFiles files;
  d.cell = ReadCell(dir, &files);
  d.snapshots = ReadSnapshots((fs::path(dir) / files.snapshots).string(), d.cell);
  if (with_observations) d.observations = ReadObservations((fs::path(dir) / files.observations).string(), d);
  return d;
}

Cell ReadCellOnly(const std::string& dir) {
  if (!fs::is_directory(dir))
    throw InputError(dir, 0, "", "not a directory (expected a dataset directory holding cell.yaml)");
  CellFiles files;
  return ReadCell(dir, &files);
}

std::string ObservationsPath(const std::string& dir) {
  CellFiles files;
  const YamlField root =
      YamlField::Load((fs::path(dir) / "cell.yaml").string(), (fs::path(dir) / "cell.yaml").string());
  if (auto f = root.Find("files"))
    if (auto o = f->Find("observations")) files.observations = o->AsString();
  return (fs::path(dir) / files.observations).string();
}

}  // namespace cellcal
