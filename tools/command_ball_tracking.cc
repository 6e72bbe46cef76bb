// The `ball_tracking` scenario of `cellcal simulate` and `cellcal montecarlo` (docs/localisation.md): a
// calibration, the ball's detections and its true trajectory written as a dataset, and the Monte Carlo study
// of the triangulation against the Cramer-Rao bound.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "detect/ball.h"
#include "io/atomic_file.h"
#include "io/csv_reader.h"
#include "io/frame_file.h"
#include "io/localisation_io.h"
#include "io/text_format.h"
#include "problems/errors.h"
#include "problems/images/image_codecs.h"
#include "solver/localise/ball_tracking.h"
#include "solver/parallel.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {
namespace {

// The flags of the cell scenarios that mean nothing here are refused rather than ignored.
void RefuseCellFlags(const std::vector<const char*>& flags) {
  for (const char* f : flags)
    if (FlagGiven(f))
      throw InputError(std::string("--") + f + ": not a parameter of --scenario=ball_tracking");
}

BallTrackingOptions OptionsFromFlags() {
  BallTrackingOptions opt;
  if (FlagGiven("cameras")) opt.cameras = FLAGS_cameras;
  if (FlagGiven("frames")) opt.frames = FLAGS_frames;
  if (FlagGiven("pixel_noise")) opt.pixel_noise_px = FLAGS_pixel_noise;
  if (const std::string e = opt.Check(); !e.empty()) throw InputError("--scenario=ball_tracking: " + e);
  return opt;
}

std::string TrajectoryCsvText(const std::vector<TruePoint>& trajectory) {
  std::ostringstream o;
  o << "id,frame,time_s,x_m,y_m,z_m\n";
  for (const TruePoint& p : trajectory)
    o << p.id << "," << p.frame << "," << FormatDouble(p.time_s) << "," << FormatDouble(p.position_m.x())
      << "," << FormatDouble(p.position_m.y()) << "," << FormatDouble(p.position_m.z()) << "\n";
  return o.str();
}

// Where the ball is in each camera's frame (its clock offset applied), for render.
std::string CameraFramesCsvText(const BallTrackingSimulation& sim) {
  std::ostringstream o;
  o << "camera,frame,x_m,y_m,z_m\n";
  for (size_t c = 0; c < sim.seen_at.size(); ++c)
    for (size_t k = 0; k < sim.seen_at[c].size(); ++k)
      o << sim.truth.cameras[c].name << "," << k << "," << FormatDouble(sim.seen_at[c][k].x()) << ","
        << FormatDouble(sim.seen_at[c][k].y()) << "," << FormatDouble(sim.seen_at[c][k].z()) << "\n";
  return o.str();
}

}  // namespace

int RunSimulateBallTracking() {
  RefuseCellFlags({"robot_noise_mm", "robot_noise_deg", "marker_noise_mm", "marker_noise_deg", "outliers",
                   "snapshots", "intrinsics_sigma_px"});
  BallTrackingOptions opt = OptionsFromFlags();
  if (!FLAGS_time_offset.empty()) {
    // The cameras' clock offsets, as CAM:SECONDS (cam_0, cam_1, ...).
    std::stringstream ss(FLAGS_time_offset);
    for (std::string item; std::getline(ss, item, ',');) {
      const size_t colon = item.find(':');
      const auto v = colon == std::string::npos ? std::nullopt : ParseDouble(item.substr(colon + 1));
      const std::string name = item.substr(0, colon);
      const auto index = name.rfind("cam_", 0) == 0 ? ParseInt(name.substr(4)) : std::nullopt;
      if (!v || !index || *index < 0 || *index >= opt.cameras)
        throw InputError("--time_offset: '" + item + "': expected cam_N:SECONDS with N below --cameras");
      opt.time_offsets_s.resize(opt.cameras, 0.0);
      opt.time_offsets_s[*index] = *v;
    }
    if (const std::string e = opt.Check(); !e.empty()) throw InputError("--time_offset: " + e);
  }
  const BallTrackingSimulation sim = SimulateBallTracking(FLAGS_seed, opt);
  const std::map<std::string, std::string> provenance = {{"scenario", "ball_tracking"},
                                                         {"seed", std::to_string(FLAGS_seed)},
                                                         {"ball_radius_m", FormatDouble(opt.ball_radius_m)}};
  Truth truth;
  truth.provenance = provenance;
  for (const CalibratedCamera& c : sim.truth.cameras) {
    Frame f;
    f.name = CameraFrameName(c.name);
    f.kind = FrameKind::kCamera;
    f.parent = "world";
    f.parent_from_frame = c.mount_from_camera;
    truth.frames.frames.push_back(f);
  }
  const std::map<std::string, std::string> files = {
      {"calibration.yaml", CalibrationYamlText(sim.calibration, provenance)},
      {"truth.yaml", TruthYamlText(truth)},
      {"detections.csv", DetectionsCsvText(sim.calibration, sim.detections)},
      {"trajectory_truth.csv", TrajectoryCsvText(sim.trajectory)},
      {"camera_frames_truth.csv", CameraFramesCsvText(sim)}};
  WriteDirectoryAtomically(
      FLAGS_out, files,
      {"calibration.yaml", "truth.yaml", "detections.csv", "trajectory_truth.csv", "camera_frames_truth.csv"},
      "a ball_tracking dataset");
  std::cout << "simulated ball_tracking (seed " << FLAGS_seed << "): " << opt.cameras << " cameras, "
            << sim.trajectory.size() << " frames, " << sim.detections.size() << " detections -> " << FLAGS_out
            << "\n";
  return kExitOk;
}

// The frames of a ball_tracking dataset: DIR/images/CAM/frame_NNNN.png, the ball where it is in that camera's
// frame (camera_frames_truth.csv), seen by the true camera (truth.yaml) with the calibration's intrinsics.
int RunRenderBallTracking() {
  namespace fs = std::filesystem;
  const fs::path dir(FLAGS_dataset);
  const Truth truth = ReadTruth((dir / "truth.yaml").string());
  const Calibration cal = ReadCalibration((dir / "calibration.yaml").string());
  const auto radius = truth.provenance.find("ball_radius_m");
  if (radius == truth.provenance.end())
    throw InputError((dir / "truth.yaml").string() +
                     ": provenance.ball_radius_m: missing (the ball's radius)");
  const double radius_m = std::stod(radius->second);
  // camera -> frame -> the ball's centre in that camera's frame.
  std::map<std::string, std::map<long, Eigen::Vector3d>> seen;
  ErrorCollector errors;
  const std::string frames_file = (dir / "camera_frames_truth.csv").string();
  ForEachRow(LoadText(frames_file), {"camera", "frame", "x_m", "y_m", "z_m"}, &errors,
             [&](int line, const std::vector<std::string_view>& f) {
               const auto frame = ParseInt(f[1]);
               const auto x = ParseDouble(f[2]), y = ParseDouble(f[3]), z = ParseDouble(f[4]);
               if (!frame || *frame < 0 || !x || !y || !z)
                 throw InputError(frames_file, line, "", "expected a frame index and three numbers");
               seen[std::string(f[0])][static_cast<long>(*frame)] = Eigen::Vector3d(*x, *y, *z);
             });
  errors.ThrowIfAny();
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
  ForEachOnAllCores(jobs.size(), [&](size_t i) {
    const Job& j = jobs[i];
    const cv::Mat image = RenderBallFrame(j.camera->intrinsics, *j.world_from_camera, j.centre, radius_m,
                                          BallAppearance(), FLAGS_seed * 1000003 + i);
    if (!WriteImageFile(j.file, image)) failed = true;
  });
  if (failed) throw InputError((dir / "images").string() + ": cannot write the frames");
  std::printf("rendered %zu frames into %s (one folder per camera)\n", jobs.size(),
              (dir / "images").string().c_str());
  return kExitOk;
}

int RunMonteCarloBallTracking() {
  RefuseCellFlags({"robot_noise_mm", "robot_noise_deg", "snapshots", "declare_pixel_noise",
                   "declare_robot_noise_mm", "declare_robot_noise_deg", "baseline", "from_images", "noise",
                   "intrinsics_sigma_px", "refine_intrinsics"});
  BallTrackingOptions opt = OptionsFromFlags();
  opt.threads = FLAGS_threads;
  const BallTrackingMonteCarlo mc = RunBallTrackingMonteCarlo(opt, FLAGS_trials, FLAGS_seed);
  auto json_of = [](const LocalisationStatistics& s) {
    return nlohmann::json{{"points", s.points},
                          {"rays", s.rays},
                          {"failed", s.failed},
                          {"rmse_mm", s.rmse_mm},
                          {"crlb_mm", s.crb_mm},
                          {"predicted_mm", s.predicted_mm},
                          {"rmse_over_crlb", s.rmse_mm / s.crb_mm},
                          {"anees_per_dof", s.anees_per_dof},
                          {"anees_interval", {s.anees_low, s.anees_high}},
                          {"anees_dof", s.anees_dof},
                          {"baseline_rmse_mm", s.baseline_rmse_mm},
                          {"baseline_over_rmse", s.baseline_rmse_mm / s.rmse_mm}};
  };
  if (FLAGS_json) {
    nlohmann::json j{{"scenario", "ball_tracking"},
                     {"trials", mc.trials},
                     {"cameras", opt.cameras},
                     {"frames", opt.frames},
                     {"pixel_noise_px", opt.pixel_noise_px},
                     {"known_cameras", json_of(mc.known_cameras)},
                     {"uncertain_cameras", json_of(mc.uncertain_cameras)}};
    std::cout << JsonText(j) << "\n";
  } else {
    std::printf("ball_tracking: %d trials, %d cameras, %d frames, pixel noise %g px\n", mc.trials,
                opt.cameras, opt.frames, opt.pixel_noise_px);
    std::printf("%-18s %8s %9s %17s %9s %9s %9s %11s %12s\n", "cameras", "points", "ANEES/dof",
                "95% interval", "RMSE mm", "pred mm", "CRLB mm", "RMSE/CRLB", "pairwise mm");
    for (const auto& [name, s] :
         {std::make_pair("known", mc.known_cameras), std::make_pair("uncertain", mc.uncertain_cameras)})
      std::printf("%-18s %8ld %9.3f   [%6.3f, %6.3f] %9.3f %9.3f %9.3f %11.3f %12.3f\n", name, s.points,
                  s.anees_per_dof, s.anees_low, s.anees_high, s.rmse_mm, s.predicted_mm, s.crb_mm,
                  s.rmse_mm / s.crb_mm, s.baseline_rmse_mm);
  }
  return kExitOk;
}

}  // namespace cellcal
