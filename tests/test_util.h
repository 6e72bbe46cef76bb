// Helpers shared by the tests: temporary directories, running the cellcal binary, comparing datasets.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "problems/cell.h"
#include "problems/random.h"
#include "problems/simulation/simulator.h"

namespace cellcal::test {

// A fresh directory under the system temp folder, removed when the object goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "cellcal_test_XXXXXX").string();
    path_ = mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string operator/(const std::string& rel) const {
    return (std::filesystem::path(path_) / rel).string();
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// The cellcal binary the tests run: the build's, or CELLCAL_TEST_BINARY from the environment (the regression
// guard stores its outputs with the binary of before a refactor).
inline std::string CellcalBinary() {
  const char* binary = std::getenv("CELLCAL_TEST_BINARY");
  return binary && *binary ? binary : CELLCAL_BINARY;
}

// Runs `cellcal ARGS` (ARGS already shell-quoted where needed), capturing stdout and stderr.
inline RunResult RunCellcal(const std::string& args) {
  TempDir tmp;
  const std::string cmd =
      CellcalBinary() + " " + args + " >" + (tmp / "out") + " 2>" + (tmp / "err") + " </dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  r.out = slurp(tmp / "out");
  r.err = slurp(tmp / "err");
  return r;
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

inline void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// The image `cellcal render` writes of `camera` at snapshot `id` of dataset `ds` (a folder per camera).
inline std::string RenderedImage(const std::string& ds, const std::string& camera, int id) {
  char name[40];
  std::snprintf(name, sizeof(name), "/snapshot_%04d.png", id);
  return ds + "/images/" + camera + name;
}

// Replaces the one occurrence of `from` in the file; false when it is absent or not unique.
inline bool EditFile(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = ReadFile(path);
  const size_t at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos) return false;
  text.replace(at, from.size(), to);
  WriteFile(path, text);
  return true;
}

// The real robot data of ../shared (Franka Panda, ViSP's eye-in-hand set) as a cellcal dataset in `dir`:
// cell.yaml with the camera's published intrinsics and `robot_noise` ("{translation_mm: .., rotation_deg:
// ..}"), the robot poses imported and the chessboard detected. Empty when it worked, else why not (the shared
// data absent, or a command failed).
inline std::string MakeVispDataset(const std::string& dir, const std::string& robot_noise) {
  const std::string visp = std::string(CELLCAL_SHARED_DIR) + "/datasets/real/visp_eye_in_hand";
  if (!std::filesystem::exists(visp)) return "shared real data not found at " + visp;
  std::filesystem::create_directories(dir);
  // Intrinsics from franka_camera.xml (px, py, u0, v0; no distortion).
  WriteFile(
      dir + "/cell.yaml",
      "format: 1\nrobot:\n  noise: " + robot_noise +
          "\n  poses: {length_unit: m, rotation: rotation_vector_rad}\n"
          "cameras:\n  - {name: arm, mount: flange, pixel_noise_px: 0.3,\n"
          "     intrinsics: {width_px: 640, height_px: 480, fx_px: 607.5931396484375, fy_px: "
          "607.574951171875, cx_px: 323.46282958984375, cy_px: 243.25529479980469}}\n"
          "targets:\n  - {name: chessboard, kind: chessboard, cols: 9, rows: 6, square_m: 0.0236, mount: "
          "world}\n"
          "images: {pattern: \"" +
          visp + "/franka_image-{snapshot}.png\", camera: arm}\n");
  const RunResult poses =
      RunCellcal("import-poses --dataset=" + dir + " --pattern=" + visp + "/franka_pose_rPe_{snapshot}.yaml");
  if (poses.exit_code != 0) return "import-poses failed: " + poses.err;
  const RunResult det = RunCellcal("detect --quiet --dataset=" + dir);
  if (det.exit_code != 0) return "detect failed: " + det.err;
  return "";
}

// OpenCV's stereo pair of ../shared (opencv_chessboard: 13 left and right images of a 9x6 chessboard with 25
// mm squares) as a cellcal dataset in `dir`: each camera's intrinsics by `cellcal intrinsics`, left fixed as
// world, the board free in every snapshot, the corners detected. Empty when it worked, else why not.
inline std::string MakeStereoDataset(const std::string& dir) {
  const std::string real = std::string(CELLCAL_SHARED_DIR) + "/datasets/real/opencv_chessboard";
  if (!std::filesystem::exists(real)) return "shared real data not found at " + real;
  std::filesystem::create_directories(dir);
  for (const std::string side : {"left", "right"}) {
    const RunResult r = RunCellcal("intrinsics --images='" + real + "/" + side +
                                   "*.jpg' --target=chessboard:9x6:0.025 --out=" + dir + "/" + side + ".yml");
    if (r.exit_code != 0) return "intrinsics failed: " + r.err;
  }
  WriteFile(
      dir + "/cell.yaml",
      "format: 1\nsessions: [s]\nboards: [board]\ncameras:\n"
      "  - {name: left, mount: world, intrinsics_file: {path: left.yml, format: opencv}, pixel_noise_px: "
      "0.3,\n"
      "     extrinsics: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}, fixed: true}\n"
      "  - {name: right, mount: world, intrinsics_file: {path: right.yml, format: opencv}, "
      "pixel_noise_px: 0.3}\n"
      "targets:\n"
      "  - {name: chess, kind: chessboard, mount: board/board, cols: 9, rows: 6, square_m: 0.025,\n"
      "     offset: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}, offset_prior: fixed}\n"
      "images: {manifest: images.csv}\n");
  std::string snapshots = "snapshot,session\n", images = "snapshot,camera,file\n";
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
    char n[8];
    std::snprintf(n, sizeof(n), "%02d", i);
    snapshots += std::to_string(i) + ",s\n";
    images += std::to_string(i) + ",left," + real + "/left" + n + ".jpg\n" + std::to_string(i) + ",right," +
              real + "/right" + n + ".jpg\n";
  }
  WriteFile(dir + "/snapshots.csv", snapshots);
  WriteFile(dir + "/images.csv", images);
  const RunResult det = RunCellcal("detect --quiet --dataset=" + dir);
  if (det.exit_code != 0) return "detect failed: " + det.err;
  return "";
}

// The eye_in_hand cell with its robot poses replaced by a degenerate set ("translation": pure translations;
// "one_axis": rotations about one axis), the chessboard's pixels simulated again from the truth with
// `pixel_noise_px` of Gaussian noise (and the robot's reported poses exact). `truth`, when given, receives
// the true frames (the flanges at their new poses).
inline Dataset EyeInHandWithMotions(const std::string& motion,
                                    double pixel_noise_px = 0.0,
                                    FrameSet* truth = nullptr) {
  Simulation sim = Simulate("eye_in_hand", 5, {});
  Dataset& d = sim.dataset;
  const Pose world_from_board = sim.truth.frames.Find("target/chessboard")->parent_from_frame;
  const Pose hand_eye = sim.truth.frames.Find("camera/arm")->parent_from_frame;
  const Pose base = *d.snapshots[0].measured_world_from_flange;
  Rng rng(17);
  d.observations.clear();
  for (size_t k = 0; k < d.snapshots.size(); ++k) {
    Pose flange = base;
    const double a = 0.05 * static_cast<double>(k) - 0.4;
    if (motion == "translation")
      flange.translation +=
          Eigen::Vector3d(0.03 * std::sin(1.3 * k), 0.03 * std::cos(0.7 * k), 0.02 * std::sin(0.9 * k));
    if (motion == "one_axis")
      flange = base * Pose(Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())),
                           Eigen::Vector3d(0.02 * std::sin(1.3 * k), 0.02 * std::cos(0.7 * k), 0));
    d.snapshots[k].measured_world_from_flange = flange;
    d.snapshots[k].reported_values.clear();
    for (Frame& f : sim.truth.frames.frames)
      if (f.name == FlangeFrameName(d.snapshots[k].id)) f.parent_from_frame = flange;
    const Pose camera_from_board = (flange * hand_eye).Inverse() * world_from_board;
    for (const auto& p : d.cell.targets[0].geometry.Points()) {
      Eigen::Vector2d uv;
      if (!Project(d.cell.cameras[0].intrinsics, camera_from_board * p.position_m, &uv)) continue;
      uv += pixel_noise_px * Eigen::Vector2d(rng.Normal(), rng.Normal());
      const CameraIntrinsics& in = d.cell.cameras[0].intrinsics;
      if (uv.x() < 0 || uv.y() < 0 || uv.x() > in.width_px - 1 || uv.y() > in.height_px - 1) continue;
      d.observations.push_back({static_cast<int>(k), 0, 0, p.id, uv.x(), uv.y()});
    }
  }
  if (truth) *truth = sim.truth.frames;
  return d;
}

inline void ExpectPoseNear(const Pose& a, const Pose& b, double tol, const std::string& what) {
  EXPECT_LT((a.translation - b.translation).norm(), tol) << what;
  EXPECT_LT(std::abs(a.rotation.angularDistance(b.rotation)), tol) << what;
}

}  // namespace cellcal::test
