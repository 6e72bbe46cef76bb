// Implementation of the ball_tracking scenario and its Monte Carlo study (see ball_tracking.h).
#include "solver/localise/ball_tracking.h"

#include <cmath>
#include <map>
#include <vector>

#include "problems/errors.h"
#include "problems/parallel.h"
#include "problems/random.h"
#include "problems/statistics.h"

namespace cellcal {
namespace {

constexpr double kGravity = 9.81;  // m/s^2, along -z of the world

// Cameras on a circle of radius 2.4 m at 1.6 m height, spread over 130 degrees, facing the middle of the
// throw.
Pose CameraPose(int index, int count) {
  const double a = DegToRad(-65.0 + 130.0 * index / std::max(1, count - 1));
  const Eigen::Vector3d position(2.4 * std::sin(a), -2.4 * std::cos(a), 1.6);
  return LookAt(position, Eigen::Vector3d(0, 0, 0.8), Eigen::Vector3d(0, 0, 1));
}

// The throw: from (-0.6, -0.2, 0.35) m at (1.3, 0.4, 4.4) m/s, for 0.9 s.
Eigen::Vector3d BallAt(double t) {
  return Eigen::Vector3d(-0.6 + 1.3 * t, -0.2 + 0.4 * t, 0.35 + 4.4 * t - 0.5 * kGravity * t * t);
}

}  // namespace

std::string BallTrackingOptions::Check() const {
  if (cameras < 2 || cameras > 4) return "cameras: expected 2 to 4, got " + std::to_string(cameras);
  if (frames < 1 || frames > 100000) return "frames: expected 1 to 100000, got " + std::to_string(frames);
  if (!(fps > 0) || !std::isfinite(fps)) return "fps: expected a positive frame rate";
  if (static_cast<int>(time_offsets_s.size()) > cameras) return "time offsets: more than there are cameras";
  for (double o : time_offsets_s)
    if (!std::isfinite(o) || std::abs(o) > 10) return "time offsets: expected within 10 s";
  if (!(pixel_noise_px >= 0) || !std::isfinite(pixel_noise_px)) return "pixel noise: expected >= 0 px";
  if (!(camera_translation_sigma_mm >= 0) || !(camera_rotation_sigma_deg >= 0))
    return "camera calibration sigmas: expected >= 0";
  return "";
}

CameraIntrinsics ReportCamera() {
  CameraIntrinsics in;
  in.width_px = 640;
  in.height_px = 480;
  in.fx_px = 595.4996;
  in.fy_px = 596.40136;
  in.cx_px = 310.64632;
  in.cy_px = 236.42889;
  in.distortion = {-0.419815, 0.170359, 0.002695, 0.000189, 0};
  return in;
}

BallTrackingSimulation SimulateBallTracking(uint64_t seed, const BallTrackingOptions& opt) {
  if (const std::string e = opt.Check(); !e.empty()) throw InputError("ball_tracking: " + e);
  BallTrackingSimulation sim;
  sim.options = opt;
  Rng rng(seed);
  const double sr = DegToRad(opt.camera_rotation_sigma_deg), st = opt.camera_translation_sigma_mm * 1e-3;
  for (int c = 0; c < opt.cameras; ++c) {
    CalibratedCamera cam;
    cam.name = "cam_" + std::to_string(c);
    cam.mount_from_camera = CameraPose(c, opt.cameras);
    cam.intrinsics = ReportCamera();
    cam.pixel_noise_px = opt.pixel_noise_px;
    cam.covariance.diagonal() << sr * sr, sr * sr, sr * sr, st * st, st * st, st * st;
    cam.has_covariance = sr > 0 || st > 0;
    sim.truth.cameras.push_back(cam);
    // As calibrated: R' = Exp(theta) R, t' = t + dt (docs/uncertainty.md §2).
    const Eigen::Vector3d theta = rng.Normal3(sr);
    const Eigen::Vector3d dt = rng.Normal3(st);
    CalibratedCamera est = cam;
    est.mount_from_camera = Pose(QuaternionFromRotationVector(theta) * cam.mount_from_camera.rotation,
                                 cam.mount_from_camera.translation + dt);
    sim.calibration.cameras.push_back(est);
  }
  sim.truth.source = "truth";
  sim.calibration.source = "calibration";
  sim.seen_at.assign(opt.cameras, std::vector<Eigen::Vector3d>(opt.frames));
  for (int f = 0; f < opt.frames; ++f) {
    const double t = f / opt.fps;
    TruePoint p{"ball", f, t, BallAt(t)};
    sim.trajectory.push_back(p);
    for (int c = 0; c < opt.cameras; ++c) {
      const CalibratedCamera& cam = sim.truth.cameras[c];
      const double offset = c < static_cast<int>(opt.time_offsets_s.size()) ? opt.time_offsets_s[c] : 0.0;
      Eigen::Vector2d uv;
      sim.seen_at[c][f] = BallAt(t + offset);
      const bool seen = Project(cam.intrinsics, cam.mount_from_camera.Inverse() * sim.seen_at[c][f], &uv);
      uv += Eigen::Vector2d(rng.Normal(), rng.Normal()) * opt.pixel_noise_px;
      if (!seen || uv.x() < 0 || uv.y() < 0 || uv.x() > cam.intrinsics.width_px - 1 ||
          uv.y() > cam.intrinsics.height_px - 1)
        continue;
      Detection d;
      d.id = p.id;
      d.frame = f;
      d.time_s = t;
      d.camera = c;
      d.uv_px = uv;
      sim.detections.push_back(d);
    }
  }
  return sim;
}

std::optional<Eigen::Vector3d> PairwiseRayIntersection(const std::vector<TriangulationView>& views) {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> rays;  // origin, unit direction
  for (const TriangulationView& v : views) {
    const auto xy = UnprojectPixel(*v.intrinsics, v.uv_px);
    if (!xy) continue;
    rays.emplace_back(v.world_from_camera.translation,
                      (v.world_from_camera.rotation * Eigen::Vector3d((*xy)[0], (*xy)[1], 1)).normalized());
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int pairs = 0;
  for (size_t i = 0; i < rays.size(); ++i)
    for (size_t j = i + 1; j < rays.size(); ++j) {
      const auto& [o1, d1] = rays[i];
      const auto& [o2, d2] = rays[j];
      const double b = d1.dot(d2), denom = 1 - b * b;
      if (denom < 1e-12) continue;  // parallel
      const Eigen::Vector3d w = o1 - o2;
      const double s = (b * d2.dot(w) - d1.dot(w)) / denom, u = (d2.dot(w) - b * d1.dot(w)) / denom;
      sum += 0.5 * ((o1 + s * d1) + (o2 + u * d2));
      ++pairs;
    }
  if (pairs == 0) return std::nullopt;
  return Eigen::Vector3d(sum / pairs);
}

namespace {

// One trial's sums of the localisation against the truth (and of the pairwise-ray baseline).
struct Sums {
  long points = 0, rays = 0, failed = 0;
  double err2 = 0, crb = 0, predicted = 0, nees = 0, baseline_err2 = 0;
  long baseline_points = 0;
};

// One frame's ball triangulated from its detections under `cal`, against the truth and its bound, into `s`.
void AddFrame(const BallTrackingSimulation& sim,
              const TruePoint& truth,
              const std::vector<const Detection*>& detections,
              const Calibration& cal,
              const LocalisationOptions& lo,
              bool with_cameras,
              Sums* s) {
  const std::vector<TriangulationView> views = ViewsOf(cal, detections, lo);
  TriangulationOptions to;
  to.weight_by_calibration = with_cameras;
  const TriangulatedPoint p = TriangulatePoint(views, to);
  if (p.status == TriangulatedPoint::Status::kRay) {
    ++s->rays;
    return;
  }
  if (p.status != TriangulatedPoint::Status::kPoint) {
    ++s->failed;
    return;
  }
  // The bound at the truth: the true cameras, with the calibration's covariance when it is uncertain.
  std::vector<TriangulationView> true_views = ViewsOf(sim.truth, detections, lo);
  if (!with_cameras)
    for (TriangulationView& v : true_views) v.pose_covariance.setZero();
  const Eigen::Matrix3d bound = TriangulationBound(true_views, truth.position_m, with_cameras);
  const Eigen::Vector3d e = p.position_m - truth.position_m;
  ++s->points;
  s->err2 += e.squaredNorm();
  s->crb += bound.trace();
  s->predicted += p.covariance_m2.trace();
  s->nees += e.dot(p.covariance_m2.inverse() * e);
  if (const auto b = PairwiseRayIntersection(views)) {
    s->baseline_err2 += (*b - truth.position_m).squaredNorm();
    ++s->baseline_points;
  }
}

// Every frame of one simulated throw, with the true cameras known exactly or with the calibration and its
// covariance (`with_cameras`).
Sums LocaliseTrial(const BallTrackingSimulation& sim, bool with_cameras) {
  Calibration cal = with_cameras ? sim.calibration : sim.truth;
  if (!with_cameras)
    for (CalibratedCamera& c : cal.cameras) c.covariance.setZero(), c.has_covariance = false;
  LocalisationOptions lo;
  lo.camera_uncertainty = with_cameras;
  Sums s;
  std::map<long, std::vector<const Detection*>> by_frame;
  for (const Detection& d : sim.detections) by_frame[d.frame].push_back(&d);
  for (const TruePoint& truth : sim.trajectory) {
    const auto g = by_frame.find(truth.frame);
    if (g != by_frame.end()) AddFrame(sim, truth, g->second, cal, lo, with_cameras, &s);
  }
  return s;
}

// The trials' sums as statistics. With the calibration's error common to every point of a trial
// (`common_error`), the trials are the independent samples of the NEES; with known cameras every point is.
LocalisationStatistics Reduce(const std::vector<Sums>& per_trial, bool common_error) {
  Sums t;
  for (const Sums& s : per_trial) {
    t.points += s.points, t.rays += s.rays, t.failed += s.failed;
    t.err2 += s.err2, t.crb += s.crb, t.predicted += s.predicted, t.nees += s.nees;
    t.baseline_err2 += s.baseline_err2, t.baseline_points += s.baseline_points;
  }
  LocalisationStatistics st;
  st.points = t.points, st.rays = t.rays, st.failed = t.failed;
  if (t.points == 0) return st;
  st.rmse_mm = 1e3 * std::sqrt(t.err2 / t.points);
  st.crb_mm = 1e3 * std::sqrt(t.crb / t.points);
  st.predicted_mm = 1e3 * std::sqrt(t.predicted / t.points);
  st.anees_per_dof = t.nees / (3.0 * t.points);
  st.anees_dof = 3.0 * (common_error ? per_trial.size() : t.points);
  st.anees_low = ChiSquareQuantile(0.025, st.anees_dof) / st.anees_dof;
  st.anees_high = ChiSquareQuantile(0.975, st.anees_dof) / st.anees_dof;
  if (t.baseline_points > 0) st.baseline_rmse_mm = 1e3 * std::sqrt(t.baseline_err2 / t.baseline_points);
  return st;
}

}  // namespace

BallTrackingMonteCarlo RunBallTrackingMonteCarlo(const BallTrackingOptions& opt, int trials, uint64_t seed) {
  if (trials < 1) throw InputError("--trials=" + std::to_string(trials) + ": expected at least 1");
  std::vector<Sums> known(trials), uncertain(trials);
  ParallelFor(static_cast<size_t>(trials), opt.threads, [&](size_t i) {
    const BallTrackingSimulation sim = SimulateBallTracking(seed + i, opt);
    known[i] = LocaliseTrial(sim, false);
    uncertain[i] = LocaliseTrial(sim, true);
  });
  BallTrackingMonteCarlo mc;
  mc.trials = trials;
  mc.known_cameras = Reduce(known, false);
  mc.uncertain_cameras = Reduce(uncertain, true);
  return mc;
}

}  // namespace cellcal
