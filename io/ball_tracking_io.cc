// The ball_tracking scenario as files (io/ball_tracking_io.h).
#include "io/ball_tracking_io.h"

#include <map>
#include <sstream>

#include "io/atomic_file.h"
#include "io/frame_file.h"
#include "io/localisation_io.h"
#include "io/text_format.h"

namespace cellcal {
namespace {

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

// The true cameras as frames on the world.
Truth TrueCameras(const BallTrackingSimulation& sim, const std::map<std::string, std::string>& provenance) {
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
  return truth;
}

}  // namespace

void WriteBallTrackingDataset(const std::string& dir, const BallTrackingSimulation& sim, uint64_t seed) {
  const std::map<std::string, std::string> provenance = {
      {"scenario", "ball_tracking"},
      {"seed", std::to_string(seed)},
      {"ball_radius_m", FormatDouble(sim.options.ball_radius_m)}};
  const std::map<std::string, std::string> files = {
      {"calibration.yaml", CalibrationYamlText(sim.calibration, provenance)},
      {"truth.yaml", TruthYamlText(TrueCameras(sim, provenance))},
      {"detections.csv", DetectionsCsvText(sim.calibration, sim.detections)},
      {"trajectory_truth.csv", TrajectoryCsvText(sim.trajectory)},
      {"camera_frames_truth.csv", CameraFramesCsvText(sim)}};
  WriteDirectoryAtomically(
      dir, files,
      {"calibration.yaml", "truth.yaml", "detections.csv", "trajectory_truth.csv", "camera_frames_truth.csv"},
      "a ball_tracking dataset");
}

}  // namespace cellcal
