// Fuzzes the cell.yaml reader (io/dataset_io.h ReadCellOnly): cameras, robot, targets, objects, noise.
#include "io/dataset_io.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cellcal;
  fuzz::WriteInput("cell.yaml", data, size);
  fuzz::Read([] { ReadCellOnly(fuzz::WorkDir()); });
  return 0;
}
