// Fuzzes the robot pose file reader of `cellcal import-poses` (io/pose_file.h), in both of its forms: the
// first input byte picks a matrix YAML (.yaml) or a text file of numbers (.txt), the rest is the file.
#include "io/dataset_io.h"
#include "io/pose_file.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cellcal;
  static const Cell cell = [] {
    fuzz::CopyDatasetFile("eye_in_hand", "cell.yaml");
    return ReadCellOnly(fuzz::WorkDir());
  }();
  if (size == 0) return 0;
  const std::string path = fuzz::WriteInput(data[0] & 1 ? "pose.txt" : "pose.yaml", data + 1, size - 1);
  fuzz::Read([&] { ReadPoseFile(path, cell.robot); });
  return 0;
}
