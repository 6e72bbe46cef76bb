// The observation model of the simulator (see simulator.h): a scenario's scene becomes a dataset. Every point
// of every target is projected into every camera at every snapshot, kept when a real camera would detect it,
// and given pixel noise and outliers; the robot's reports get its repeatability. A fixed camera sees a static
// target once per session (its corner errors would repeat in every further image of the same scene).
#include "problems/simulation/simulator.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "problems/cell_problem.h"
#include "problems/errors.h"
#include "problems/simulation/scene.h"

namespace cellcal {
namespace {

using simulation::ScenarioDef;
using simulation::Scenarios;
using simulation::Scene;
using simulation::Settings;

void CheckOverride(const std::optional<double>& v, const char* flag, double lo, double hi) {
  if (v && !(std::isfinite(*v) && *v >= lo && *v <= hi)) {
    std::ostringstream m;
    m << "--" << flag << "=" << *v << ": expected a number in [" << lo << ", " << hi << "]";
    throw InputError(m.str());
  }
}

// Projects, filters, adds noise and outliers; fills dataset.observations and truth.outliers.
void Observe(const Scene& s, Rng* rng, double outlier_fraction, Dataset* d, Truth* truth) {
  const Cell& cell = s.cell;
  std::vector<int> first_shot_of_session(cell.sessions.size(), -1);
  for (size_t k = 0; k < s.shots.size(); ++k)
    if (first_shot_of_session[s.shots[k].session] < 0)
      first_shot_of_session[s.shots[k].session] = static_cast<int>(k);
  for (size_t k = 0; k < s.shots.size(); ++k) {
    const Scene::Shot& shot = s.shots[k];
    for (size_t c = 0; c < cell.cameras.size(); ++c) {
      const Camera& cam = cell.cameras[c];
      // Visible targets of this image first, so that a swapped id goes to a marker not in the image.
      std::vector<std::vector<std::pair<int, Eigen::Vector2d>>> seen(cell.targets.size());
      for (size_t t = 0; t < cell.targets.size(); ++t) {
        const Target& tg = cell.targets[t];
        const bool static_scene = cam.mount.kind == MountKind::kWorld && tg.mount.IsStatic();
        if (static_scene && first_shot_of_session[shot.session] != static_cast<int>(k)) continue;
        seen[t] = simulation::SeenPoints(s, static_cast<int>(c), shot, static_cast<int>(t));
      }
      const double sigma = s.pixel_noise_px[c];
      const int w = cam.intrinsics.width_px, h = cam.intrinsics.height_px;
      // Outliers: a marker seen in this image may be reported under the id of a marker that is not in it
      // (each such id used once per image); every other point may be a wrong pixel. Both together make about
      // `outlier_fraction` of the points.
      std::vector<bool> label_used(cell.targets.size(), false);
      for (size_t t = 0; t < cell.targets.size(); ++t) label_used[t] = !seen[t].empty();
      for (size_t t = 0; t < cell.targets.size(); ++t) {
        if (seen[t].empty()) continue;
        int label = static_cast<int>(t);
        std::vector<int> candidates;
        if (outlier_fraction > 0 && cell.targets[t].geometry.kind == TargetKind::kMarker)
          for (size_t u = 0; u < cell.targets.size(); ++u)
            if (!label_used[u] && cell.targets[u].geometry.kind == TargetKind::kMarker &&
                cell.targets[u].geometry.dictionary == cell.targets[t].geometry.dictionary)
              candidates.push_back(static_cast<int>(u));
        double pixel_fraction = outlier_fraction;
        if (!candidates.empty()) {
          pixel_fraction = (outlier_fraction / 2) / (1 - outlier_fraction / 2);
          if (rng->Uniform() < outlier_fraction / 2) {
            label = candidates[rng->Index(static_cast<int>(candidates.size()))];
            label_used[label] = true;
          }
        }
        for (const auto& [id, uv_true] : seen[t]) {
          // One draw per statement, v first: the order GCC gave the bundled datasets.
          const double nv = rng->Normal(), nu = rng->Normal();
          Eigen::Vector2d uv = uv_true + Eigen::Vector2d(nu, nv) * sigma;
          std::string outlier_kind = label != static_cast<int>(t) ? "swapped_id" : "";
          if (outlier_kind.empty() && pixel_fraction > 0 && rng->Uniform() < pixel_fraction) {
            for (int attempt = 0; attempt < 20 && outlier_kind.empty(); ++attempt) {
              const double r = rng->Uniform(10, 50), a = rng->Uniform(0, 2 * kPi);
              const Eigen::Vector2d moved = uv + r * Eigen::Vector2d(std::cos(a), std::sin(a));
              if (moved.x() > 0 && moved.x() < w - 1 && moved.y() > 0 && moved.y() < h - 1)
                uv = moved, outlier_kind = "wrong_pixel";
            }
          }
          // Pixels are written with 6 decimals; keep exactly what a reader will get back.
          uv.x() = std::round(uv.x() * 1e6) / 1e6;
          uv.y() = std::round(uv.y() * 1e6) / 1e6;
          if (!(uv.x() >= -0.5 && uv.x() <= w - 0.5 && uv.y() >= -0.5 && uv.y() <= h - 0.5)) continue;
          Observation o;
          o.snapshot = static_cast<int>(k);
          o.camera = static_cast<int>(c);
          o.target = label;
          o.point = id;
          o.u_px = uv.x();
          o.v_px = uv.y();
          d->observations.push_back(o);
          if (!outlier_kind.empty())
            truth->outliers.push_back({shot.id, cam.name, cell.targets[label].name, id, outlier_kind});
        }
      }
    }
  }
}

std::string Num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// The model errors of a moving-board scene, which the engine does not model (0: absent), and its frame rate.
void MotionProvenance(const Scene& s, Truth* truth) {
  if (!s.world_from_board_at) return;
  for (size_t c = 0; c < s.cell.cameras.size(); ++c)
    truth->provenance["clock_offset_ms/" + s.cell.cameras[c].name] =
        Num(s.clock_offset_s.empty() ? 0.0 : s.clock_offset_s[c] * 1e3);
  truth->provenance["line_time_us"] = Num(s.line_time_s * 1e6);
  truth->provenance["frame_interval_s"] = Num(s.frame_interval_s);
}

}  // namespace

const std::vector<std::string>& ScenarioNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& d : Scenarios()) v.push_back(d.name);
    return v;
  }();
  return names;
}

namespace {

// The scenario of that name; throws InputError naming the scenarios there are.
const ScenarioDef& FindScenario(const std::string& scenario) {
  const ScenarioDef* def = nullptr;
  for (const auto& d : Scenarios())
    if (d.name == scenario) def = &d;
  if (!def) {
    std::string names;
    for (const auto& n : ScenarioNames()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("--scenario=" + scenario + ": unknown scenario (expected one of " + names + ")");
  }
  return *def;
}

// Throws InputError for an override out of its range, in the order of the flags.
void CheckOverrides(const SimulationOverrides& ov) {
  CheckOverride(ov.pixel_noise_px, "pixel_noise", 0, 100);
  CheckOverride(ov.robot_noise_mm, "robot_noise_mm", 0, 100);
  CheckOverride(ov.robot_noise_deg, "robot_noise_deg", 0, 10);
  CheckOverride(ov.marker_noise_mm, "marker_noise_mm", 0, 100);
  CheckOverride(ov.marker_noise_deg, "marker_noise_deg", 0, 10);
  CheckOverride(ov.outliers, "outliers", 0, 0.5);
  CheckOverride(ov.intrinsics_sigma_px, "intrinsics_sigma_px", 0, 100);
  if (ov.snapshots && (*ov.snapshots < 1 || *ov.snapshots > 100000))
    throw InputError("--snapshots=" + std::to_string(*ov.snapshots) + ": expected an integer in [1, 100000]");
}

// The scene's settings: the overrides, else the defaults.
Settings SettingsFrom(const SimulationOverrides& ov, const ScenarioDef& def) {
  Settings st;
  st.pixel_noise_px = ov.pixel_noise_px;
  st.robot_noise_mm = ov.robot_noise_mm.value_or(0.1);
  st.robot_noise_deg = ov.robot_noise_deg.value_or(0.01);
  st.marker_noise_mm = ov.marker_noise_mm.value_or(0.5);
  st.marker_noise_deg = ov.marker_noise_deg.value_or(0.3);
  st.outliers = ov.outliers.value_or(0.0);
  st.snapshots = ov.snapshots.value_or(def.default_snapshots);
  return st;
}

// The snapshots with the robot's measurements: the truth perturbed by the repeatability, in the flange frame.
void AddSnapshots(const Scene& s, const Settings& st, uint64_t seed, Dataset* d) {
  Rng robot_rng(seed * 0x9e3779b97f4a7c15ULL + 17);
  for (const Scene::Shot& shot : s.shots) {
    Snapshot snap;
    snap.id = shot.id;
    snap.session = shot.session;
    if (s.frame_interval_s > 0) snap.time_s = shot.time_s;  // a recording: every frame has its time
    if (!shot.joint_angles_rad.empty()) {
      // The controller reports its nominal model's pose; the repeatability is in the truth already.
      snap.joint_angles_rad = shot.joint_angles_rad;
      snap.measured_world_from_flange = ForwardKinematics(*s.cell.robot.kinematics, shot.joint_angles_rad);
    } else if (s.cell.robot.present) {
      Vector6d e;
      e.head<3>() = robot_rng.Normal3(DegToRad(st.robot_noise_deg));
      e.tail<3>() = robot_rng.Normal3(st.robot_noise_mm * 1e-3);
      snap.measured_world_from_flange = shot.world_from_flange * ExpPose(e);
    }
    d->snapshots.push_back(snap);
  }
}

// Truth frames: every frame the cell and its snapshots define, labelled as results label them.
FrameSet TrueFrames(const Scene& s, const Dataset& d) {
  const CellProblem frames(d, CellProblem::Frames::kAll);
  std::vector<Pose> true_poses;
  for (const FrameInfo& f : frames.frames()) {
    switch (f.kind) {
      case FrameKind::kCamera:
      case FrameKind::kHandEye:
        true_poses.push_back(s.mount_from_camera[f.camera]);
        break;
      case FrameKind::kTarget:
        true_poses.push_back(s.mount_from_target[f.target]);
        break;
      case FrameKind::kObject:
        true_poses.push_back(s.world_from_object[f.object][f.session]);
        break;
      case FrameKind::kFlange:
        true_poses.push_back(s.shots[f.snapshot].world_from_flange);
        break;
      case FrameKind::kBoard:
        true_poses.push_back(s.shots[f.snapshot].world_from_board[f.board]);
        break;
    }
  }
  return frames.ToFrameSet(true_poses);
}

// Declared intrinsics off the truth (after the pixels, which the true ones made; a stream of their own so
// that every other draw stays as it was).
void DeclareIntrinsics(const SimulationOverrides& ov, uint64_t seed, const Scene& s, Simulation* sim) {
  for (size_t c = 0; c < s.cell.cameras.size(); ++c) {
    const auto lens = s.true_lens.find(static_cast<int>(c));
    sim->intrinsics.push_back(lens != s.true_lens.end() ? lens->second : s.cell.cameras[c].intrinsics);
  }
  if (!(ov.intrinsics_sigma_px && *ov.intrinsics_sigma_px > 0)) return;
  const double sigma = *ov.intrinsics_sigma_px, sigma_distortion = 1e-3;
  Rng intrinsics_rng(seed * 0x9e3779b97f4a7c15ULL + 29);
  for (Camera& cam : sim->dataset.cell.cameras) {
    CameraIntrinsics& in = cam.intrinsics;
    in.fx_px += sigma * intrinsics_rng.Normal(), in.fy_px += sigma * intrinsics_rng.Normal();
    in.cx_px += sigma * intrinsics_rng.Normal(), in.cy_px += sigma * intrinsics_rng.Normal();
    for (double& k : in.distortion) k += sigma_distortion * intrinsics_rng.Normal();
    cam.intrinsics_sigma =
        Camera::IntrinsicsSigma{sigma, sigma, std::vector<double>(in.distortion.size(), sigma_distortion)};
  }
  sim->truth.provenance["intrinsics_sigma_px"] = Num(sigma);
}

// The run's scenario, seed and settings in the truth's provenance.
void SettingsProvenance(const std::string& scenario, uint64_t seed, const Settings& st, Truth* truth) {
  truth->provenance["scenario"] = scenario;
  truth->provenance["seed"] = std::to_string(seed);
  truth->provenance["snapshots"] = std::to_string(st.snapshots);
  truth->provenance["robot_noise_mm"] = Num(st.robot_noise_mm);
  truth->provenance["robot_noise_deg"] = Num(st.robot_noise_deg);
  truth->provenance["marker_noise_mm"] = Num(st.marker_noise_mm);
  truth->provenance["marker_noise_deg"] = Num(st.marker_noise_deg);
  truth->provenance["outliers"] = Num(st.outliers);
}

}  // namespace

Simulation Simulate(const std::string& scenario, uint64_t seed, const SimulationOverrides& ov) {
  const ScenarioDef& def = FindScenario(scenario);
  CheckOverrides(ov);
  const Settings st = SettingsFrom(ov, def);
  Rng rng(seed);
  Scene s = def.build(&rng, st);
  Simulation sim;
  Dataset& d = sim.dataset;
  Truth& truth = sim.truth;
  d.cell = s.cell;
  AddSnapshots(s, st, seed, &d);
  truth.frames = TrueFrames(s, d);
  for (size_t c = 0; c < s.cell.cameras.size(); ++c)
    truth.pixel_noise_px[s.cell.cameras[c].name] = s.pixel_noise_px[c];
  Observe(s, &rng, st.outliers, &d, &truth);
  DeclareIntrinsics(ov, seed, s, &sim);
  if (!s.model_error.empty()) truth.provenance["model_error"] = s.model_error;
  SettingsProvenance(scenario, seed, st, &truth);
  MotionProvenance(s, &truth);
  sim.world_from_board_at = s.world_from_board_at;
  sim.true_kinematics = s.true_kinematics;
  sim.held_out_joint_angles = s.held_out_joint_angles;
  sim.tool_point_in_flange = s.tool_point_in_flange;
  if (s.true_kinematics) truth.kinematics = s.true_kinematics->LabelledParameters();
  return sim;
}

}  // namespace cellcal