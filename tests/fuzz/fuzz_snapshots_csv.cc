// Fuzzes the snapshots.csv reader (io/table_reader.h ReadSnapshots) against the bundled paper cell's
// cell.yaml.
#include "io/dataset_io.h"
#include "io/table_reader.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cellcal;
  static const Cell cell = [] {
    fuzz::CopyDatasetFile("paper_cell", "cell.yaml");
    return ReadCellOnly(fuzz::WorkDir());
  }();
  const std::string path = fuzz::WriteInput("snapshots.csv", data, size);
  fuzz::Read([&] { ReadSnapshots(path, cell); });
  return 0;
}
