// Implementation of the result writer (see result_io.h).
#include "io/result_io.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "io/dataset_io.h"
#include "io/frame_file.h"
#include "io/text_format.h"
#include "io/version.h"
#include "problems/errors.h"
#include "problems/kinematic_identifiability.h"
#include "solver/coverage.h"
#include "solver/families/families.h"

namespace cellcal {
namespace {
std::string Stats(const ResidualStats& s) {
  return "{points: " + std::to_string(s.points) + ", rms_px: " + FormatDouble(s.rms_px) + "}";
}
std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s)
    out += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c == '\n' ? ' ' : c);
  return out + "\"";
}
// The drop_influence section (solver/drop_influence.h).
void WriteDropInfluence(const DropInfluence& d, std::ostringstream& o) {
  o << "drop_influence:\n  all_shift_sigmas: " << FormatDouble(d.all_shift_sigmas)
    << "\n  all_moved: " << Quote(d.all_moved) << "\n  sets_not_weighed: " << d.sets_not_weighed
    << "\n  sets:" << (d.sets.empty() ? " []" : "") << "\n";
  for (const DroppedSet& s : d.sets)
    o << "    - {snapshot: " << s.snapshot_id << ", camera: " << s.camera << ", points: " << s.points
      << ", shift_sigmas: " << FormatDouble(s.shift_sigmas) << ", moved: " << Quote(s.moved)
      << ", misfit: " << (s.misfit ? "true" : "false")
      << ", whole_image: " << (s.whole_image ? "true" : "false")
      << ", at_edge: " << (s.at_edge ? "true" : "false") << "}\n";
}

// Frame shifts as a YAML list, one flow map per frame (model_check, target_scale).
void WriteFrameShifts(const std::vector<FrameShift>& frames,
                      const std::string& indent,
                      std::ostringstream& o) {
  auto vec = [](const Eigen::Vector3d& v) {
    return "[" + FormatDouble(v.x()) + ", " + FormatDouble(v.y()) + ", " + FormatDouble(v.z()) + "]";
  };
  for (const FrameShift& f : frames)
    o << indent << "- {frame: " << f.frame << ", translation_mm: " << vec(f.translation_mm)
      << ", rotation_deg: " << vec(f.rotation_deg) << ", sigmas: " << FormatDouble(f.sigmas) << "}\n";
}

// The model_check section (solver/model_check.h): per camera the test, and the shift of every frame.
void WriteModelCheck(const ModelCheck& m, std::ostringstream& o) {
  o << "model_check:\n  intrinsics_refined: " << (m.intrinsics_refined ? "true" : "false")
    << "\n  intrinsics:" << (m.intrinsics.empty() ? " []" : "") << "\n";
  for (const IntrinsicsCandidate& c : m.intrinsics) {
    o << "    - camera: " << c.camera << "\n      model: " << Quote(c.model) << "\n      dof: " << c.dof
      << "\n      statistic: " << FormatDouble(c.statistic)
      << "\n      threshold: " << FormatDouble(c.threshold)
      << "\n      rejected: " << (c.rejected ? "true" : "false")
      << "\n      intrinsics_shift: " << Quote(c.intrinsics_shift)
      << "\n      frames:" << (c.frames.empty() ? " []" : "") << "\n";
    WriteFrameShifts(c.frames, "        ", o);
  }
}

// The target_scale section (solver/target_scale.h): the print scale the data prefer, and the frames' shift.
void WriteTargetScale(const TargetScale& t, std::ostringstream& o) {
  o << "target_scale:\n  determined: " << (t.determined ? "true" : "false") << "\n  note: " << Quote(t.note)
    << "\n  estimated: " << (t.estimated ? "true" : "false")
    << "\n  solved_scale: " << FormatDouble(t.solved_scale) << "\n  scale: " << FormatDouble(t.scale)
    << "\n  sigma: " << FormatDouble(t.sigma) << "\n  z: " << FormatDouble(t.z)
    << "\n  rejected: " << (t.rejected ? "true" : "false") << "\n  solves: " << t.solves
    << "\n  linearised: " << (t.linearised ? "true" : "false")
    << "\n  frames:" << (t.frames.empty() ? " []" : "") << "\n";
  WriteFrameShifts(t.frames, "    ", o);
}

// The uncertainty section: how the covariance was scaled and widened, the strong correlations, the part of
// the fixed intrinsics.
void WriteUncertainty(const CovarianceReport* cov, const ResultExtras& extras, std::ostringstream& o) {
  o << "uncertainty:\n  variance_factor: " << FormatDouble(cov->variance_factor) << "\n  scaled_by: "
    << (cov->variance_factor == 1.0 ? "the noise model" : "a-posteriori variance factor s0^2")
    << "\n  inflated_by_cross_validation: " << FormatDouble(extras.covariance_inflation)
    << "\n  seconds: " << FormatDouble(cov->seconds)
    << "\n  strong_correlations:" << (cov->strong.empty() ? " []" : "") << "\n";
  for (const auto& s : cov->strong)
    o << "    - {a: " << s.a << ", b: " << s.b << ", rho: " << FormatDouble(s.rho) << "}\n";
  o << "  learned_noise:" << (cov->learned_noise.empty() ? " []" : "") << "\n";
  for (const LearnedNoiseWidening& w : cov->learned_noise)
    o << "    - {group: " << Quote(w.group) << ", dof: " << FormatDouble(w.dof)
      << ", factor: " << FormatDouble(w.factor) << "}\n";
  o << "  intrinsics_considered: " << (cov->intrinsics_considered ? "true" : "false") << "\n";
  if (cov->intrinsics_considered) {
    o << "  from_intrinsics:\n";
    for (const BlockCovariance& b : cov->blocks)
      if (!b.per_snapshot)
        o << "    - {frame: " << b.name
          << ", translation_share: " << FormatDouble(b.intrinsics_share_translation())
          << ", rotation_share: " << FormatDouble(b.intrinsics_share_rotation()) << "}\n";
  }
}

// The unknowns residual families add beyond the frames and the intrinsics (a kind of their own: a view's own
// effect, a family's parameter).
void WriteUnknowns(const SolveResult& r, const CovarianceReport* cov, std::ostringstream& o) {
  bool any_unknown = false;
  for (const ParameterBlock& b : r.parameters.blocks()) {
    if (b.kind == kPoseKind || b.kind == kIntrinsicsKind) continue;
    if (!any_unknown) o << "unknowns:\n";
    any_unknown = true;
    const auto index = r.parameters.Find(b.kind, b.owner);
    o << "  - {label: " << Quote(b.label) << ", kind: " << Quote(b.kind) << ", owner: " << b.owner
      << ", values: [";
    const std::vector<double> values = r.parameters.Values(*index);
    for (size_t i = 0; i < values.size(); ++i) o << (i ? ", " : "") << FormatDouble(values[i]);
    o << "]";
    if (const ParameterCovariance* c = cov ? cov->Find(b.kind, b.owner) : nullptr) {
      o << ", rows: [";
      for (size_t i = 0; i < c->row_names.size(); ++i) o << (i ? ", " : "") << c->row_names[i];
      o << "], sigma: [";
      for (int i = 0; i < c->covariance.rows(); ++i)
        o << (i ? ", " : "") << FormatDouble(std::sqrt(std::max(0.0, c->covariance(i, i))));
      o << "]";
    }
    o << "}\n";
  }
}

// The kinematic_calibration section: every DH parameter's nominal and calibrated value, its correction and
// sigma (mm for lengths, deg for angles), whether it was estimated and, where held, what it aliases.
void WriteKinematicCalibration(const SolveResult& r,
                               const KinematicModel& calibrated,
                               const CovarianceReport* cov,
                               std::ostringstream& o) {
  const KinematicModel& nominal = *r.problem->cell().robot.kinematics;
  const std::vector<double> before = nominal.DhParameters(), after = calibrated.DhParameters();
  const std::optional<KinematicIdentifiability> id = AnalyseKinematics(*r.problem);
  const ParameterCovariance* c = cov ? cov->Find(kKinematicsKind, 0) : nullptr;
  o << "kinematic_calibration:\n";
  for (size_t i = 0; i < before.size(); ++i) {
    const bool length = IsDhLength(static_cast<int>(i) % kDhParametersPerJoint);
    const double unit = length ? 1e3 : RadToDeg(1.0);
    const KinematicParameter* p = id ? &id->parameters[i] : nullptr;
    o << "  - {parameter: " << Quote(nominal.ParameterName(static_cast<int>(i)))
      << ", unit: " << (length ? "mm" : "deg") << ", nominal: " << FormatDouble(before[i] * unit)
      << ", calibrated: " << FormatDouble(after[i] * unit)
      << ", correction: " << FormatDouble((after[i] - before[i]) * unit);
    if (c) o << ", sigma: " << FormatDouble(std::sqrt(std::max(0.0, c->covariance(i, i))) * unit);
    o << ", estimated: " << (p && p->estimated ? "true" : "false");
    if (p && !p->aliases.empty()) o << ", aliases: " << Quote(p->aliases);
    o << "}\n";
  }
}

// The residual_structure section (solver/residual_structure.h).
void WriteResidualStructure(const SolveResult& r, std::ostringstream& o) {
  o << "residual_structure:" << (r.residual_structure.empty() ? " []" : "") << "\n";
  for (const CameraResidualStructure& c : r.residual_structure)
    o << "  - {camera: " << Quote(r.problem->cell().cameras[c.camera].name) << ", views: " << c.views
      << ", ratio: " << FormatDouble(c.ratio) << ", threshold_ratio: " << FormatDouble(c.threshold / c.dof)
      << ", shared_rms_px: " << FormatDouble(c.shared_rms_px)
      << ", rotation_rms_deg: " << FormatDouble(RadToDeg(c.rotation_rms_rad))
      << ", translation_rms_mm: " << FormatDouble(c.translation_rms_m * 1e3) << ", temporal_correlation: "
      << (std::isfinite(c.temporal_correlation) ? FormatDouble(c.temporal_correlation) : std::string("null"))
      << ", significant: " << (c.significant ? "true" : "false")
      << ", modelled: " << (c.modelled ? "true" : "false") << "}\n";
}

// The solver section: how the solve went.
void WriteSolver(const SolveResult& r, std::ostringstream& o) {
  o << "solver:\n"
    << "  usable: " << (r.usable ? "true" : "false") << "\n"
    << "  termination: " << Quote(r.termination) << "\n"
    << "  initial_cost: " << FormatDouble(r.initial_cost) << "\n"
    << "  final_cost: " << FormatDouble(r.final_cost) << "\n"
    << "  iterations: " << r.iterations << "\n"
    << "  rounds: " << r.rounds << "\n"
    << "  seconds: " << FormatDouble(r.seconds) << "\n"
    << "  residuals: " << r.num_residuals << "\n"
    << "  sigma0: " << FormatDouble(r.sigma0) << "\n"
    << "  parameters: " << r.num_parameters << "\n"
    << "  linear_solver: " << r.linear_solver << "\n";
}

// 1-sigma of every intrinsics entry of camera c: estimated when refined, else the declared uncertainty
// (carried into the extrinsics, uncertainty.from_intrinsics); nothing when there is neither.
void WriteIntrinsicsSigma(const SolveResult& r,
                          const CovarianceReport* cov,
                          size_t c,
                          std::ostringstream& o) {
  const int n = 4 + static_cast<int>(r.intrinsics[c].distortion.size());
  Eigen::VectorXd sigma;
  const char* source = nullptr;
  if (r.intrinsics_refined && cov && cov->Find(kIntrinsicsKind, static_cast<int>(c))) {
    sigma = cov->Intrinsics(static_cast<int>(c)).diagonal().head(n).cwiseMax(0.0).cwiseSqrt();
    source = "estimated";
  } else if (const auto declared = IntrinsicsCovariance(r.problem->cell().cameras[c])) {
    sigma = declared->diagonal().cwiseMax(0.0).cwiseSqrt();
    source = "declared";
  }
  if (!source) return;
  o << ", sigma: {source: " << source << ", fx_px: " << FormatDouble(sigma[0])
    << ", fy_px: " << FormatDouble(sigma[1]) << ", cx_px: " << FormatDouble(sigma[2])
    << ", cy_px: " << FormatDouble(sigma[3]) << ", distortion: [";
  for (int i = 4; i < n; ++i) o << (i > 4 ? ", " : "") << FormatDouble(sigma[i]);
  o << "]}";
}

// The intrinsics section: every camera's intrinsics as the solve used them, with their sigma.
void WriteIntrinsics(const SolveResult& r, const CovarianceReport* cov, std::ostringstream& o) {
  o << "intrinsics:\n  refined: " << (r.intrinsics_refined ? "true" : "false") << "\n  cameras:\n";
  for (size_t c = 0; c < r.intrinsics.size(); ++c) {
    const std::string& name = r.problem->cell().cameras[c].name;
    const CameraIntrinsics& in = r.intrinsics[c];
    o << "    " << name << ": {width_px: " << in.width_px << ", height_px: " << in.height_px
      << ", fx_px: " << FormatDouble(in.fx_px) << ", fy_px: " << FormatDouble(in.fy_px)
      << ", cx_px: " << FormatDouble(in.cx_px) << ", cy_px: " << FormatDouble(in.cy_px) << ", distortion: [";
    for (size_t i = 0; i < in.distortion.size(); ++i) o << (i ? ", " : "") << FormatDouble(in.distortion[i]);
    o << "]";
    WriteIntrinsicsSigma(r, cov, c, o);
    o << "}\n";
  }
}

// The coverage section: how much of each image the kept points cover.
void WriteCoverage(const SolveResult& r, std::ostringstream& o) {
  o << "coverage:\n";
  const std::vector<ImageCoverage> coverage = MeasureCoverage(*r.problem, r.intrinsics, r.dropped);
  for (size_t c = 0; c < coverage.size(); ++c)
    o << "  " << r.problem->cell().cameras[c].name << ": {cells_seen: " << coverage[c].cells_seen
      << ", cells: " << coverage[c].cells << ", min_radius: " << FormatDouble(coverage[c].min_radius)
      << ", max_radius: " << FormatDouble(coverage[c].max_radius) << "}\n";
}

// The reprojection_rms_px section: overall, per camera, per target, per snapshot.
void WriteReprojectionRms(const SolveResult& r, std::ostringstream& o) {
  o << "reprojection_rms_px:\n  overall: " << Stats(r.overall) << "\n  per_camera:\n";
  for (const auto& [k, s] : r.per_camera) o << "    " << k << ": " << Stats(s) << "\n";
  o << "  per_target:\n";
  for (const auto& [k, s] : r.per_target) o << "    " << k << ": " << Stats(s) << "\n";
  o << "  per_snapshot:\n";
  for (const auto& [k, s] : r.per_snapshot) o << "    " << k << ": " << Stats(s) << "\n";
}

// The noise section: every noise group, declared against estimated.
void WriteNoise(const SolveResult& r, std::ostringstream& o) {
  o << "noise:\n  mode: " << (r.options.noise == SolveOptions::Noise::kEstimate ? "estimated" : "declared")
    << "\n  variance_iterations: " << r.variance_iterations;
  // A large cell's noise, first outliers and view effects learned on a subset of its snapshots.
  if (const auto& on = r.learned_on)
    o << "\n  learned_on: {snapshots: " << on->snapshots << ", of_snapshots: " << on->of_snapshots
      << ", observations: " << on->observations << ", of_observations: " << on->of_observations << "}";
  o << "\n  groups:" << (r.noise_estimates.empty() ? " []" : "") << "\n";
  for (const NoiseGroupEstimate& g : r.noise_estimates) {
    o << "    - {name: " << Quote(g.name) << ", unit: " << Quote(g.unit)
      << ", declared: " << FormatDouble(g.declared) << ", estimated: " << FormatDouble(g.estimated)
      << ", used: " << FormatDouble(g.used)
      << ", agrees_with_declared: " << (g.agrees_with_declared ? "true" : "false")
      << ", sigma_of_estimate: " << FormatDouble(g.estimated_sigma)
      << ", redundancy: " << FormatDouble(g.redundancy) << ", residuals: " << g.residuals
      << ", estimable: " << (g.estimable ? "true" : "false");
    if (g.kind == NoiseGroupKind::kCameraPixels || g.kind == NoiseGroupKind::kCameraStaticScenes)
      o << ", oblique_px: " << FormatDouble(g.oblique_px) << ", frame_px: " << FormatDouble(g.frame_px);
    o << "}\n";
  }
}

// The robot corrections and what the solve dropped: snapshots, images, observations.
void WriteCorrectionsAndDrops(const SolveResult& r, std::ostringstream& o) {
  o << "robot_corrections:" << (r.robot_corrections.empty() ? " []" : "") << "\n";
  for (const auto& c : r.robot_corrections)
    o << "  - {snapshot: " << c.snapshot_id << ", translation_mm: " << FormatDouble(c.translation_mm)
      << ", rotation_deg: " << FormatDouble(c.rotation_deg) << "}\n";
  o << "dropped_fraction: " << FormatDouble(r.dropped_fraction) << "\n";
  o << "dropped_snapshots: [";
  for (size_t i = 0; i < r.dropped_snapshots.size(); ++i) o << (i ? ", " : "") << r.dropped_snapshots[i];
  o << "]\ndropped_images:" << (r.dropped_images.empty() ? " []" : "") << "\n";
  for (const auto& [id, camera] : r.dropped_images)
    o << "  - {snapshot: " << id << ", camera: " << camera << "}\n";
  o << "dropped:" << (r.dropped_observations.empty() ? " []" : "") << "\n";
  for (const auto& d : r.dropped_observations)
    o << "  - {snapshot: " << d.snapshot_id << ", camera: " << d.camera << ", target: " << d.target
      << ", point: " << d.point << ", error_px: " << FormatDouble(d.error_px) << "}\n";
}

// The points section: every point's position, sigma, 95 % ellipsoid and covariance.
void WritePoints(const std::vector<PointUncertainty>& points, std::ostringstream& o) {
  o << "points:" << (points.empty() ? " []" : "") << "\n";
  for (const auto& p : points) {
    const Eigen::Vector3d s = p.sigma_mm(), e = p.ellipsoid95_semi_axes_mm();
    o << "  - {name: " << Quote(p.name) << ", position_m: [" << FormatDouble(p.position_m.x()) << ", "
      << FormatDouble(p.position_m.y()) << ", " << FormatDouble(p.position_m.z()) << "], sigma_mm: ["
      << FormatDouble(s.x()) << ", " << FormatDouble(s.y()) << ", " << FormatDouble(s.z())
      << "], ellipsoid95_semi_axes_mm: [" << FormatDouble(e.x()) << ", " << FormatDouble(e.y()) << ", "
      << FormatDouble(e.z()) << "], covariance_mm2: [";
    for (int i = 0; i < 9; ++i) o << (i ? ", " : "") << FormatDouble(p.covariance(i / 3, i % 3) * 1e6);
    o << "]}\n";
  }
}

// The cross_validation section: the held-out residuals, overall and per snapshot.
void WriteCrossValidation(const CrossValidationResult& cv, std::ostringstream& o) {
  o << "cross_validation:\n  folds: " << cv.folds << "\n  points: " << cv.points
    << "\n  unpredictable_points: " << cv.unpredictable
    << "\n  static_scene_points: " << cv.static_scene_points << "\n  failed_folds: " << cv.failed_folds
    << "\n  calibration_factor: " << FormatDouble(cv.calibration_factor)
    << "\n  rms_px: " << FormatDouble(cv.rms_px) << "\n  rms_mm: " << FormatDouble(cv.rms_mm)
    << "\n  snapshots:" << (cv.snapshots.empty() ? " []" : "") << "\n";
  for (const HeldOutSnapshot& h : cv.snapshots)
    o << "    - {snapshot: " << h.snapshot_id << ", fold: " << h.fold << ", points: " << h.points
      << ", rms_px: " << FormatDouble(h.rms_px) << ", rms_mm: " << FormatDouble(h.rms_mm)
      << ", calibration_factor: " << FormatDouble(h.calibration_factor) << "}\n";
}

// The verdict section: the rating and its reasons.
void WriteVerdict(const Verdict& v, std::ostringstream& o) {
  o << "verdict:\n  rating: " << Quote(RatingName(v.rating))
    << "\n  suspect: " << (v.suspect ? "true" : "false") << "\n  reasons:" << (v.reasons.empty() ? " []" : "")
    << "\n";
  for (const VerdictReason& reason : v.reasons)
    o << "    - {severity: " << Quote(reason.severity == Rating::kGood ? "note" : RatingName(reason.severity))
      << ", finding: " << Quote(reason.finding) << ", advice: " << Quote(reason.advice) << "}\n";
}

}  // namespace

std::string ResultYamlText(const SolveResult& r, const std::string& dataset_dir, const ResultExtras& extras) {
  const CovarianceReport* cov = extras.covariance;
  Truth t;
  t.frames = r.frames;
  t.provenance["dataset"] = dataset_dir;
  t.provenance["cellcal_version"] = CellcalVersion();
  const std::optional<KinematicModel> arm = CalibratedKinematics(*r.problem, r.parameters);
  if (arm) t.kinematics = arm->LabelledParameters();
  std::string text = TruthYamlText(t, "result");
  // TruthYamlText ends with the (empty) outliers list; the solver's report follows.
  std::ostringstream o;
  WriteSolver(r, o);
  WriteIntrinsics(r, cov, o);
  WriteUnknowns(r, cov, o);
  if (arm) {
    WriteKinematicCalibration(r, *arm, cov, o);
    o << "kinematic_model:\n" << KinematicsYaml(*arm, r.problem->cell().robot.joint_unit, "  ");
  }
  WriteCoverage(r, o);
  WriteReprojectionRms(r, o);
  WriteNoise(r, o);
  WriteCorrectionsAndDrops(r, o);
  if (extras.drops && extras.drops->weighed) WriteDropInfluence(*extras.drops, o);
  if (extras.model_check && extras.model_check->run) WriteModelCheck(*extras.model_check, o);
  if (extras.target_scale && extras.target_scale->run) WriteTargetScale(*extras.target_scale, o);
  WriteResidualStructure(r, o);
  if (cov) WriteUncertainty(cov, extras, o);
  if (extras.points) WritePoints(*extras.points, o);
  if (const CrossValidationResult* cv = extras.cross_validation) WriteCrossValidation(*cv, o);
  if (const Verdict* v = extras.verdict) WriteVerdict(*v, o);
  return text + o.str();
}

}  // namespace cellcal
