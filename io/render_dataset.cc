// The images of a simulated dataset (io/render_dataset.h).
#include "io/render_dataset.h"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>

#include "detect/ball.h"
#include "io/atomic_file.h"
#include "io/csv_reader.h"
#include "io/dataset_io.h"
#include "io/frame_file.h"
#include "io/localisation_io.h"
#include "io/text_format.h"
#include "problems/errors.h"
#include "problems/images/image_codecs.h"
#include "problems/parallel.h"
#include "problems/simulation/render.h"

namespace cellcal {
namespace fs = std::filesystem;
namespace {

struct ImageJob {
  int snapshot, camera;
  std::string file;  // relative to the dataset
};

// images.csv, and cell.yaml's `images` pointed at it unless it names images already.
void WriteManifest(const fs::path& dir, const Dataset& d, const std::vector<ImageJob>& jobs) {
  std::string manifest = "snapshot,camera,file\n";
  for (const ImageJob& j : jobs)
    manifest += std::to_string(d.snapshots[j.snapshot].id) + "," + d.cell.cameras[j.camera].name + "," +
                j.file + "\n";
  WriteFileAtomically((dir / "images.csv").string(), manifest);
  const std::string cell_path = (dir / "cell.yaml").string();
  std::ifstream cell_in(cell_path);
  std::string cell((std::istreambuf_iterator<char>(cell_in)), std::istreambuf_iterator<char>());
  if (cell.find("\nimages:") == std::string::npos)
    WriteFileAtomically(cell_path, cell + "images: {manifest: images.csv}\n");
}

// camera -> frame -> the ball's centre in that camera's frame (camera_frames_truth.csv).
std::map<std::string, std::map<long, Eigen::Vector3d>> BallCentres(const std::string& file) {
  std::map<std::string, std::map<long, Eigen::Vector3d>> seen;
  ErrorCollector errors;
  ForEachRow(LoadText(file), {"camera", "frame", "x_m", "y_m", "z_m"}, &errors,
             [&](int line, const std::vector<std::string_view>& f) {
               const auto frame = ParseInt(f[1]);
               const auto x = ParseDouble(f[2]), y = ParseDouble(f[3]), z = ParseDouble(f[4]);
               if (!frame || *frame < 0 || !x || !y || !z)
                 throw InputError(file, line, "", "expected a frame index and three numbers");
               seen[std::string(f[0])][static_cast<long>(*frame)] = Eigen::Vector3d(*x, *y, *z);
             });
  errors.ThrowIfAny();
  return seen;
}

}  // namespace

bool IsBallTrackingDataset(const std::string& dir) {
  return fs::exists(fs::path(dir) / "trajectory_truth.csv");
}

RenderedImages RenderDataset(const std::string& dataset_dir, uint64_t seed, int threads) {
  const fs::path dir(dataset_dir);
  const Dataset d = ReadDataset(dataset_dir);
  const CellProblem problem(d, CellProblem::Frames::kAll);
  const std::string truth_path = (dir / "truth.yaml").string();
  if (!fs::exists(truth_path))
    throw InputError(truth_path, 0, "", "missing: rendering needs the true poses of a simulated dataset");
  RenderOptions opt;
  opt.seed = seed;
  const Renderer renderer(problem, problem.PosesFrom(ReadTruth(truth_path).frames), opt);
  // A folder per camera, as `init` and `images: {per_camera: ...}` read them; the names sort in snapshot
  // order.
  std::vector<ImageJob> jobs;
  for (size_t c = 0; c < d.cell.cameras.size(); ++c) {
    fs::create_directories(dir / "images" / d.cell.cameras[c].name);
    for (size_t k = 0; k < d.snapshots.size(); ++k) {
      char name[40];
      std::snprintf(name, sizeof(name), "/snapshot_%04d.png", d.snapshots[k].id);
      jobs.push_back({static_cast<int>(k), static_cast<int>(c), "images/" + d.cell.cameras[c].name + name});
    }
  }
  std::atomic<bool> failed{false};
  ParallelFor(jobs.size(), threads, [&](size_t i) {
    const CameraIntrinsics& in = d.cell.cameras[jobs[i].camera].intrinsics;
    std::vector<unsigned char> px = renderer.Render(jobs[i].snapshot, jobs[i].camera);
    const cv::Mat img(in.height_px, in.width_px, CV_8U, px.data());
    if (!WriteImageFile((dir / jobs[i].file).string(), img)) failed = true;
  });
  if (failed) throw InputError((dir / "images").string(), 0, "", "cannot write the images");
  WriteManifest(dir, d, jobs);
  return {jobs.size(), (dir / "images").string()};
}

RenderedImages RenderBallTrackingDataset(const std::string& dataset_dir, uint64_t seed, int threads) {
  const fs::path dir(dataset_dir);
  const Truth truth = ReadTruth((dir / "truth.yaml").string());
  const Calibration cal = ReadCalibration((dir / "calibration.yaml").string());
  const auto radius = truth.provenance.find("ball_radius_m");
  if (radius == truth.provenance.end())
    throw InputError((dir / "truth.yaml").string() +
                     ": provenance.ball_radius_m: missing (the ball's radius)");
  const double radius_m = std::stod(radius->second);
  auto seen = BallCentres((dir / "camera_frames_truth.csv").string());
  struct Job {
    const CalibratedCamera* camera;
    const Pose* world_from_camera;
    Eigen::Vector3d centre;
    std::string file;
  };
  std::vector<Job> jobs;
  for (const CalibratedCamera& c : cal.cameras) {
    const Frame* f = truth.frames.Find(CameraFrameName(c.name));
    if (!f) throw InputError((dir / "truth.yaml").string() + ": frames: no frame " + CameraFrameName(c.name));
    fs::create_directories(dir / "images" / c.name);
    for (const auto& [frame, centre] : seen[c.name]) {
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%04ld.png", frame);
      jobs.push_back({&c, &f->parent_from_frame, centre, (dir / "images" / c.name / name).string()});
    }
  }
  std::atomic<bool> failed{false};
  ParallelFor(jobs.size(), threads, [&](size_t i) {
    const Job& j = jobs[i];
    const cv::Mat image = RenderBallFrame(j.camera->intrinsics, *j.world_from_camera, j.centre, radius_m,
                                          BallAppearance(), seed * 1000003 + i);
    if (!WriteImageFile(j.file, image)) failed = true;
  });
  if (failed) throw InputError((dir / "images").string() + ": cannot write the frames");
  return {jobs.size(), (dir / "images").string()};
}

}  // namespace cellcal
