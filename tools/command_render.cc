// `cellcal render --dataset=DIR`: draws every image of a simulated dataset (each camera at each snapshot,
// every marker and board at its true pose from truth.yaml, through the lens distortion, with blur and noise)
// into DIR/images/, writes DIR/images.csv and points cell.yaml's `images` at it, for `cellcal detect`.
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "io/dataset_io.h"
#include "io/result_io.h"
#include "problems/errors.h"
#include "problems/images/image_codecs.h"
#include "problems/simulation/render.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {

int RunRender() {
  namespace fs = std::filesystem;
  RequireFlags({"dataset"}, "cellcal render --dataset=DIR");
  if (fs::exists(fs::path(FLAGS_dataset) / "trajectory_truth.csv")) return RunRenderBallTracking();
  const Dataset d = ReadDataset(FLAGS_dataset);
  const CellProblem problem(d, CellProblem::Frames::kAll);
  const std::string truth_path = (fs::path(FLAGS_dataset) / "truth.yaml").string();
  if (!fs::exists(truth_path))
    throw InputError(truth_path, 0, "", "missing: rendering needs the true poses of a simulated dataset");
  const std::vector<Pose> truth = problem.PosesFrom(ReadTruth(truth_path).frames);
  RenderOptions opt;
  opt.seed = FLAGS_seed;
  const Renderer renderer(problem, truth, opt);
  const fs::path dir = fs::path(FLAGS_dataset) / "images";
  fs::create_directories(dir);
  struct Job {
    int snapshot, camera;
    std::string file;
  };
  std::vector<Job> jobs;
  for (size_t k = 0; k < d.snapshots.size(); ++k)
    for (size_t c = 0; c < d.cell.cameras.size(); ++c)
      jobs.push_back({static_cast<int>(k), static_cast<int>(c),
                      "images/" + d.cell.cameras[c].name + "_" + std::to_string(d.snapshots[k].id) + ".png"});
  std::atomic<size_t> next{0};
  std::vector<std::thread> pool;
  const int workers =
      std::max(1, FLAGS_threads > 0 ? FLAGS_threads : static_cast<int>(std::thread::hardware_concurrency()));
  std::atomic<bool> failed{false};
  for (int w = 0; w < workers; ++w)
    pool.emplace_back([&] {
      for (size_t i = next++; i < jobs.size(); i = next++) {
        const CameraIntrinsics& in = d.cell.cameras[jobs[i].camera].intrinsics;
        std::vector<unsigned char> px = renderer.Render(jobs[i].snapshot, jobs[i].camera);
        const cv::Mat img(in.height_px, in.width_px, CV_8U, px.data());
        if (!WriteImageFile((fs::path(FLAGS_dataset) / jobs[i].file).string(), img)) failed = true;
      }
    });
  for (auto& t : pool) t.join();
  if (failed) throw InputError(dir.string(), 0, "", "cannot write the images");
  std::string manifest = "snapshot,camera,file\n";
  for (const Job& j : jobs)
    manifest += std::to_string(d.snapshots[j.snapshot].id) + "," + d.cell.cameras[j.camera].name + "," +
                j.file + "\n";
  WriteFileAtomically((fs::path(FLAGS_dataset) / "images.csv").string(), manifest);
  const std::string cell_path = (fs::path(FLAGS_dataset) / "cell.yaml").string();
  std::ifstream cell_in(cell_path);
  std::string cell((std::istreambuf_iterator<char>(cell_in)), std::istreambuf_iterator<char>());
  if (cell.find("\nimages:") == std::string::npos)
    WriteFileAtomically(cell_path, cell + "images: {manifest: images.csv}\n");
  std::printf("rendered %zu images into %s (manifest images.csv; cell.yaml images points at it)\n",
              jobs.size(), dir.string().c_str());
  return kExitOk;
}

}  // namespace cellcal
