// Fuzzes the camera intrinsics file reader (io/intrinsics_io.h): OpenCV FileStorage YAML/XML or ROS
// camera_info, chosen from the content as `cellcal` does.
#include <optional>

#include "io/intrinsics_io.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cellcal;
  const std::string path = fuzz::WriteInput("camera.yml", data, size);
  fuzz::Read([&] {
    std::optional<Eigen::MatrixXd> covariance;
    ReadIntrinsicsFile(path, IntrinsicsFormat::kAuto, path, &covariance);
  });
  return 0;
}
