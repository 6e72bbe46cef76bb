// Fuzzes the reader of truth.yaml and result files (io/frame_file.h ReadTruth), which `compare` and `render`
// use on files users pass.
#include "io/frame_file.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cellcal;
  const std::string path = fuzz::WriteInput("result.yaml", data, size);
  fuzz::Read([&] { ReadTruth(path); });
  return 0;
}
