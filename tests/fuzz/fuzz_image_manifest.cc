// Fuzzes the image manifest reader (io/image_manifest.h) against the bundled paper cell: the input is the
// cell.yaml `images` section, a NUL byte, then the manifest CSV (images.csv) it may name. Image files
// img0.png and img1.png exist (empty) so that names can resolve.
#include <algorithm>
#include <fstream>

#include "io/dataset_io.h"
#include "io/image_manifest.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cellcal;
  static const std::string cell_text = [] {
    fuzz::CopyDatasetFile("paper_cell", "cell.yaml");
    fuzz::CopyDatasetFile("paper_cell", "snapshots.csv");
    std::ofstream(fuzz::WorkDir() + "/img0.png");
    std::ofstream(fuzz::WorkDir() + "/img1.png");
    std::ifstream in(fuzz::WorkDir() + "/cell.yaml");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  static const Dataset dataset = ReadDataset(fuzz::WorkDir(), /*with_observations=*/false);
  const uint8_t* nul = std::find(data, data + size, uint8_t{0});
  const std::string images(reinterpret_cast<const char*>(data), nul - data);
  std::ofstream(fuzz::WorkDir() + "/cell.yaml", std::ios::trunc) << cell_text << "images:\n"
                                                                 << images << "\n";
  if (nul != data + size) fuzz::WriteInput("images.csv", nul + 1, data + size - nul - 1);
  fuzz::Read([&] { ReadImageManifest(fuzz::WorkDir(), dataset); });
  return 0;
}
