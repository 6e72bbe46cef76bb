// Fuzzes the observations.csv reader (io/table_reader.h ReadObservations) against the bundled paper cell's
// cell.yaml and snapshots.csv.
#include "io/dataset_io.h"
#include "io/table_reader.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cellcal;
  static const Dataset dataset = [] {
    fuzz::CopyDatasetFile("paper_cell", "cell.yaml");
    fuzz::CopyDatasetFile("paper_cell", "snapshots.csv");
    return ReadDataset(fuzz::WorkDir(), /*with_observations=*/false);
  }();
  const std::string path = fuzz::WriteInput("observations.csv", data, size);
  fuzz::Read([&] { ReadObservations(path, dataset); });
  return 0;
}
