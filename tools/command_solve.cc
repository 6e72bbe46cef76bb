// `cellcal solve --dataset=DIR --out=FILE`: the joint bundle adjustment from no initial guess, with its
// covariance, cross-validation and verdict (solver/solve_cell.h). Writes the result only when Ceres reports a
// usable solution (else exit 4); an ill-posed problem is refused (exit 3) with reasons.
#include <glog/logging.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "io/atomic_file.h"
#include "io/dataset_io.h"
#include "io/report.h"
#include "io/result_io.h"
#include "io/solve_summary.h"
#include "io/text_format.h"
#include "problems/errors.h"
#include "problems/kinematic_identifiability.h"
#include "solver/clock_offsets.h"
#include "solver/families/families.h"
#include "solver/solve_cell.h"
#include "tools/commands.h"
#include "tools/flags.h"

DEFINE_string(loss, "none", "robust loss on each point: none, huber or cauchy");
DEFINE_double(loss_scale_px, 1.0, "robust loss scale, px");
DEFINE_double(outlier_sigma,
              5.0,
              "after convergence drop points whose reprojection error exceeds this many sigmas and solve "
              "again; 0 keeps all");
DEFINE_int32(max_iterations, 200, "Ceres iterations per solve");
DEFINE_bool(noise_known,
            false,
            "scale the covariance by the declared noise instead of the a-posteriori variance factor s0^2");
DEFINE_bool(covariance, true, "compute the covariance of every estimated frame and propagate it to points");
DEFINE_string(point_in_object,
              "",
              "a point x,y,z in metres in each object's frame (e.g. a weld start) whose world position and "
              "uncertainty are reported");
DEFINE_int32(
    cross_validate,
    -1,
    "held-out validation: --cross_validate alone leaves one snapshot out at a time (up to 50 folds), "
    "--cross_validate=K uses K folds over the snapshots; off when not given");
DEFINE_bool(
    inflate_covariance,
    false,
    "scale the reported covariance by the square of the cross-validation's calibration factor when it "
    "is above 1 (implies --cross_validate)");
DEFINE_bool(
    strict,
    false,
    "for scripts: a result whose verdict is \"not trustworthy\" is refused (exit 4, nothing written)");
DEFINE_string(view_effect,
              "auto",
              "errors shared by all corners of a view (a camera that saw a moving board at another moment, a "
              "rolling shutter): auto models them as a per-view effect for the cameras whose residuals show "
              "them (with the noise estimated), on for every camera with such views, off never");
DEFINE_string(
    learn_on_subset,
    "auto",
    "auto: a large cell's noise, first outliers and view effects are learned on an evenly spread "
    "subset of its snapshots (every camera keeps 4000 corners, at least 150 snapshots, every frame 4 "
    "views), then solved once more over every observation; off: learned on every snapshot");
DEFINE_string(
    refine_intrinsics_of,
    "",
    "refine the intrinsics of these cameras only (names, comma-separated; implies --refine_intrinsics); "
    "the others keep theirs, except one declared with an uncertainty, refined under it");
DEFINE_string(model_check,
              "auto",
              "check the held intrinsics against refining them, camera by camera (a score test and the shift "
              "it would cause; a rejected camera's shift is a model term of the uncertainty): auto up to 500 "
              "snapshots, on always, off never");
DEFINE_string(
    target_scale_check,
    "auto",
    "check the targets' declared sizes against the robot's translations (a profile of the cost over "
    "one print scale of every target): auto up to 500 snapshots with a robot, on always, off never");
DEFINE_bool(estimate_target_scale,
            false,
            "solve with every target at the print scale the robot's translations give (its sigma in the "
            "frames' covariance), where the data determine it");
DEFINE_string(
    clock_offsets,
    "auto",
    "each camera's clock offset from a board seen moving by several cameras: auto where snapshots.csv "
    "has time_s, on also by the snapshot ids (offsets in snapshot intervals), off never");
DEFINE_string(rolling_shutter,
              "auto",
              "with the clock offsets: auto also estimates each camera's line time (a rolling shutter: every "
              "point seen at its row's time), off takes every view at one time");
DEFINE_string(
    kinematics,
    "auto",
    "the arm's kinematic model (cell.yaml robot.kinematics) with the joint angles of snapshots.csv: "
    "auto where both are given, each flange pose predicted by the model with its DH corrections "
    "estimated; on requires them; off uses the reported flange poses");
DEFINE_string(report, "", "also write the HTML report of the solve to this file (docs/report.md)");

namespace cellcal {
namespace {

// --point_in_object=x,y,z (metres); throws InputError naming the flag.
std::vector<Eigen::Vector3d> PointsInObject() {
  if (FLAGS_point_in_object.empty()) return {};
  std::vector<double> v;
  const std::string& s = FLAGS_point_in_object;
  for (size_t start = 0; start <= s.size();) {
    const size_t comma = std::min(s.find(',', start), s.size());
    const auto x = ParseDouble(std::string_view(s).substr(start, comma - start));
    if (!x || !std::isfinite(*x)) break;
    v.push_back(*x);
    start = comma + 1;
  }
  if (v.size() != 3)
    throw InputError("--point_in_object=" + FLAGS_point_in_object +
                     ": expected three numbers x,y,z in metres");
  return {Eigen::Vector3d(v[0], v[1], v[2])};
}

SolveOptions::Loss LossFromFlag() {
  if (FLAGS_loss == "none") return SolveOptions::Loss::kNone;
  if (FLAGS_loss == "huber") return SolveOptions::Loss::kHuber;
  if (FLAGS_loss == "cauchy") return SolveOptions::Loss::kCauchy;
  throw InputError("--loss=" + FLAGS_loss + ": expected none, huber or cauchy");
}

SolveOptions::ViewEffect ViewEffectFromFlag() {
  if (FLAGS_view_effect == "auto") return SolveOptions::ViewEffect::kAuto;
  if (FLAGS_view_effect == "on") return SolveOptions::ViewEffect::kOn;
  if (FLAGS_view_effect == "off") return SolveOptions::ViewEffect::kOff;
  throw InputError("--view_effect=" + FLAGS_view_effect + ": expected auto, on or off");
}

SolveOptions::ClockOffsets ClockOffsetsFromFlag() {
  if (FLAGS_clock_offsets == "auto") return SolveOptions::ClockOffsets::kAuto;
  if (FLAGS_clock_offsets == "on") return SolveOptions::ClockOffsets::kOn;
  if (FLAGS_clock_offsets == "off") return SolveOptions::ClockOffsets::kOff;
  throw InputError("--clock_offsets=" + FLAGS_clock_offsets + ": expected auto, on or off");
}

SolveOptions::Kinematics KinematicsFromFlag() {
  if (FLAGS_kinematics == "auto") return SolveOptions::Kinematics::kAuto;
  if (FLAGS_kinematics == "on") return SolveOptions::Kinematics::kOn;
  if (FLAGS_kinematics == "off") return SolveOptions::Kinematics::kOff;
  throw InputError("--kinematics=" + FLAGS_kinematics + ": expected auto, on or off");
}

CellSolveOptions OptionsFromFlags() {
  CellSolveOptions opt;
  SolveOptions& s = opt.solve;
  s.noise = NoiseFromFlag();
  s.loss = LossFromFlag();
  s.loss_scale = FLAGS_loss_scale_px;
  s.loss_scale_unit = SolveOptions::LossScaleUnit::kPixels;
  s.outlier_sigma = FLAGS_outlier_sigma;
  s.max_iterations = FLAGS_max_iterations;
  s.threads = ThreadsFromFlag();
  s.progress = !FLAGS_quiet;
  // Progress that fits the run's length: nothing for a solve under a second, then at most a line a second.
  s.progress_line = [start = std::chrono::steady_clock::now(),
                     last = std::chrono::steady_clock::time_point()](const std::string& line) mutable {
    const auto now = std::chrono::steady_clock::now();
    if (now - start < std::chrono::seconds(1) || now - last < std::chrono::seconds(1)) return;
    last = now;
    std::fprintf(stderr, "%s\n", line.c_str());
  };
  s.refine_intrinsics = FLAGS_refine_intrinsics;
  s.view_effect = ViewEffectFromFlag();
  s.clock_offsets = ClockOffsetsFromFlag();
  s.kinematics = KinematicsFromFlag();
  s.kinematics_stages = KinematicsStagesFromFlag();
  if (FLAGS_learn_on_subset != "auto" && FLAGS_learn_on_subset != "off")
    throw InputError("--learn_on_subset=" + FLAGS_learn_on_subset + ": expected auto or off");
  s.subsample.enabled = FLAGS_learn_on_subset == "auto";
  if (FLAGS_rolling_shutter != "auto" && FLAGS_rolling_shutter != "off")
    throw InputError("--rolling_shutter=" + FLAGS_rolling_shutter + ": expected auto or off");
  s.rolling_shutter = FLAGS_rolling_shutter == "off" ? SolveOptions::RollingShutter::kOff
                                                     : SolveOptions::RollingShutter::kAuto;
  if (const std::string e = s.Check(); !e.empty()) throw InputError("solve: " + e);
  opt.covariance = FLAGS_covariance;
  opt.covariance_options.noise_known = FLAGS_noise_known;
  if (FLAGS_cross_validate >= 0 || FLAGS_inflate_covariance) {
    opt.cross_validation = CrossValidationOptions();
    opt.cross_validation->folds = std::max(0, FLAGS_cross_validate);
    opt.cross_validation->threads = s.threads;
  }
  opt.inflate_covariance = FLAGS_inflate_covariance;
  if (FLAGS_model_check != "auto" && FLAGS_model_check != "on" && FLAGS_model_check != "off")
    throw InputError("--model_check=" + FLAGS_model_check + ": expected auto, on or off");
  if (FLAGS_model_check == "off") opt.model_check.reset();
  if (opt.model_check) opt.model_check->always = FLAGS_model_check == "on";
  if (FLAGS_target_scale_check != "auto" && FLAGS_target_scale_check != "on" &&
      FLAGS_target_scale_check != "off")
    throw InputError("--target_scale_check=" + FLAGS_target_scale_check + ": expected auto, on or off");
  if (FLAGS_target_scale_check == "off") opt.target_scale.reset();
  if (opt.target_scale) opt.target_scale->always = FLAGS_target_scale_check == "on";
  opt.estimate_target_scale = FLAGS_estimate_target_scale;
  if (opt.estimate_target_scale && !opt.target_scale)
    throw InputError(
        "--estimate_target_scale needs the target scale check (--target_scale_check=auto or on)");
  opt.points_in_object = PointsInObject();
  return opt;
}

// The cameras of --refine_intrinsics_of, by index; InputError naming the flag for one the cell lacks.
std::vector<int> RefinedCameras(const Cell& cell) {
  std::vector<int> out;
  if (FLAGS_refine_intrinsics_of.empty()) return out;
  std::string names;
  for (const Camera& c : cell.cameras) names += (names.empty() ? "" : ", ") + c.name;
  size_t from = 0;
  while (from <= FLAGS_refine_intrinsics_of.size()) {
    const size_t comma = FLAGS_refine_intrinsics_of.find(',', from);
    const std::string name = FLAGS_refine_intrinsics_of.substr(from, comma - from);
    int index = -1;
    for (size_t i = 0; i < cell.cameras.size(); ++i)
      if (cell.cameras[i].name == name) index = static_cast<int>(i);
    if (index < 0)
      throw InputError("--refine_intrinsics_of=" + FLAGS_refine_intrinsics_of + ": no camera '" + name +
                       "' in cell.yaml (its cameras: " + names + ")");
    out.push_back(index);
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return out;
}

void PrintNoise(const SolveResult& r) {
  std::printf("\nnoise (declared -> estimated from the data, 1 sigma):");
  if (const auto& on = r.learned_on)
    std::printf(
        "\n  learned, with the first outliers and the view effects, on %d of the %d snapshots (%ld of %ld "
        "observations); the final solve, outliers and covariance on all of them",
        on->snapshots, on->of_snapshots, on->observations, on->of_observations);
  for (const NoiseGroupEstimate& g : r.noise_estimates) {
    std::printf("\n  %-58s %10.4g -> ", g.name.c_str(), g.declared);
    if (g.estimable) {
      std::printf("%.4g +- %.2g %s (redundancy %.0f)", g.estimated, g.estimated_sigma, g.unit.c_str(),
                  g.redundancy);
      if (g.agrees_with_declared)
        std::printf(", agrees: declared kept");
      else if (g.estimated > 2 * g.declared || g.estimated < 0.5 * g.declared)
        std::printf(", %.1fx the declared value: the estimate is used", g.estimated / g.declared);
      else
        std::printf(", the estimate is used");
    } else
      std::printf("kept as declared (redundancy %.1f, too little to estimate)", g.redundancy);
    if (g.oblique_px > 0) std::printf(", oblique part %.3g px", g.oblique_px);
    if (g.frame_px > 0) std::printf(", per frame %.3g px", g.frame_px);
  }
}

void PrintResidualStructure(const SolveResult& r) {
  if (r.residual_structure.empty()) return;
  std::printf(
      "\nerrors shared within views of a moving target (the part a pose shift per view fits; 1x = "
      "independent noise):");
  for (const CameraResidualStructure& c : r.residual_structure) {
    std::printf("\n  camera/%-24s %4d views %6.2fx %7.3f px RMS, next-snapshot correlation %5.2f: %s",
                r.problem->cell().cameras[c.camera].name.c_str(), c.views, c.ratio, c.shared_rms_px,
                c.temporal_correlation,
                c.modelled      ? "modelled as a per-view effect"
                : c.significant ? "beyond noise, not modelled"
                                : "within noise");
  }
}

void PrintSolve(const SolveResult& r) {
  int cameras = 0, hand_eye = 0, targets = 0, objects = 0;
  for (const Frame& f : r.frames.frames) {
    cameras += f.kind == FrameKind::kCamera;
    hand_eye += f.kind == FrameKind::kHandEye;
    targets += f.kind == FrameKind::kTarget;
    objects += f.kind == FrameKind::kObject;
  }
  std::printf("solved %s in %.2f s (%d rounds, %d iterations, %s): %ld residuals, %ld parameters\n",
              FLAGS_dataset.c_str(), r.seconds, r.rounds, r.iterations, r.linear_solver.c_str(),
              r.num_residuals, r.num_parameters);
  std::printf(
      "estimated: %d global camera pose(s), %d hand-eye transform(s), %d target offset(s), %d object "
      "pose(s), %zu "
      "robot pose(s)\n",
      cameras, hand_eye, targets, objects, r.robot_corrections.size());
  std::printf("reprojection RMS per axis: %.3f px overall", r.overall.rms_px);
  for (const auto& [name, s] : r.per_camera) std::printf(", %s %.3f px", name.c_str(), s.rms_px);
  std::printf("\na-posteriori sigma0 %.3f (1 = residuals as large as the noise model)", r.sigma0);
  if (!r.noise_estimates.empty()) PrintNoise(r);
  PrintResidualStructure(r);
  std::printf("\ndropped as outliers: %zu points\n", r.dropped_observations.size());
}

// The calibrated frames, parent_from_frame (docs/conventions.md): translation in mm and rotation vector in
// degrees, each +- its 1-sigma per axis of the parent frame. Targets beyond a dozen are left to the result.
void PrintFrames(const SolveResult& r) {
  constexpr int kMaxTargets = 12;
  const std::vector<const Frame*> frames = CalibratedFrames(r);
  int targets = 0;
  for (const Frame* f : frames) targets += f->kind == FrameKind::kTarget;
  std::printf(
      "calibrated frames (parent_from_frame; translation mm and rotation vector deg, +- 1 sigma per axis of "
      "the "
      "parent):\n");
  for (const Frame* f : frames) {
    if (f->kind == FrameKind::kTarget && targets > kMaxTargets) continue;
    const FrameReading v = ReadingOf(*f);
    const Eigen::Vector3d &t = v.translation_mm, &w = v.rotation_vector_deg, &st = v.sigma_translation_mm,
                          &sw = v.sigma_rotation_deg;
    if (!f->covariance) {  // held (a fixed frame; a staged solve's first-stage answer)
      std::printf("  %-26s in %-14s t (%9.2f %9.2f %9.2f) mm, held\n", f->name.c_str(), f->parent.c_str(),
                  t.x(), t.y(), t.z());
      std::printf("  %-26s    %-14s r (%9.3f %9.3f %9.3f) deg, held\n", "", "", w.x(), w.y(), w.z());
      continue;
    }
    std::printf("  %-26s in %-14s t (%9.2f %9.2f %9.2f) +- (%.2f %.2f %.2f) mm\n", f->name.c_str(),
                f->parent.c_str(), t.x(), t.y(), t.z(), st.x(), st.y(), st.z());
    std::printf("  %-26s    %-14s r (%9.3f %9.3f %9.3f) +- (%.3f %.3f %.3f) deg\n", "", "", w.x(), w.y(),
                w.z(), sw.x(), sw.y(), sw.z());
  }
  if (targets > kMaxTargets) std::printf("  (%d target frames: in the result file and in --json)\n", targets);
}

void PrintIntrinsics(const SolveResult& r, const CovarianceReport& cov) {
  for (size_t c = 0; c < r.intrinsics.size(); ++c)
    if (cov.Find(kIntrinsicsKind, static_cast<int>(c))) {
      const Matrix18d k = cov.Intrinsics(static_cast<int>(c));
      const CameraIntrinsics& in = r.intrinsics[c];
      std::printf(
          "  intrinsics/%-17s fx %.2f +- %.2f  fy %.2f +- %.2f  cx %.2f +- %.2f  cy %.2f +- %.2f px\n",
          r.problem->cell().cameras[c].name.c_str(), in.fx_px, std::sqrt(k(0, 0)), in.fy_px,
          std::sqrt(k(1, 1)), in.cx_px, std::sqrt(k(2, 2)), in.cy_px, std::sqrt(k(3, 3)));
    }
}

void PrintClockOffsets(const SolveResult& r, const CovarianceReport& cov) {
  const std::vector<ClockOffsetEstimate> offsets = ClockOffsetEstimates(*r.problem, r.parameters, &cov);
  if (offsets.empty()) return;
  const auto& cameras = r.problem->cell().cameras;
  std::printf("  clock offsets (from the board's motion between snapshots; + = later than camera/%s):\n",
              cameras[offsets.front().reference].name.c_str());
  for (const ClockOffsetEstimate& e : offsets) {
    const double scale = e.by_index ? 1.0 : 1e3;
    const char* unit = e.by_index ? "snapshot intervals" : "ms";
    std::printf("    camera/%-20s %+9.3f +- %.3f %s", cameras[e.camera].name.c_str(), scale * e.offset,
                scale * e.sigma, unit);
    if (e.line_time_sigma > 0)
      std::printf(", line time %+.3f +- %.3f %s per 1000 rows", 1e3 * scale * e.line_time,
                  1e3 * scale * e.line_time_sigma, unit);
    std::printf("\n");
  }
}

// The DH corrections of a solve with the arm's kinematics, each with its sigma, then what the
// identifiability analysis held and why, and the high correlations.
void PrintKinematics(const SolveResult& r, const CovarianceReport& cov) {
  const std::optional<KinematicModel> arm = CalibratedKinematics(*r.problem, r.parameters);
  if (!arm) {
    const std::string reason = KinematicsNotUsedReason(*r.problem);
    if (r.problem->cell().robot.kinematics && !reason.empty())
      std::printf("  the declared kinematic model is not used: %s\n", reason.c_str());
    return;
  }
  const KinematicModel& nominal = *r.problem->cell().robot.kinematics;
  const std::vector<double> before = nominal.DhParameters(), after = arm->DhParameters();
  const std::optional<KinematicIdentifiability> id = AnalyseKinematics(*r.problem);
  const ParameterCovariance* c = cov.Find(kKinematicsKind, 0);
  std::printf(
      "  kinematic calibration (corrections to the declared DH parameters, +- 1 sigma; %d of %zu "
      "estimated):\n",
      id ? id->NumEstimated() : 0, before.size());
  for (size_t i = 0; i < before.size(); ++i) {
    if (!id || !id->parameters[i].estimated) continue;
    const bool length = IsDhLength(static_cast<int>(i) % kDhParametersPerJoint);
    const double unit = length ? 1e3 : RadToDeg(1.0);
    const double sigma = c ? std::sqrt(std::max(0.0, c->covariance(i, i))) * unit : 0.0;
    std::printf("    %-28s %+9.4f +- %.4f %s\n", nominal.ParameterName(static_cast<int>(i)).c_str(),
                (after[i] - before[i]) * unit, sigma, length ? "mm" : "deg");
  }
  if (id)
    for (const std::string& f : id->findings) std::printf("    %s\n", f.c_str());
}

// ", FRAME 2.19 mm / 0.44 deg (3.4 sigma)": the first (largest) of a model check's or scale check's shifts.
void PrintLargestShift(const std::vector<FrameShift>& frames) {
  if (frames.empty()) return;
  const FrameShift& f = frames.front();
  std::printf(", %s %.3g mm / %.3g deg (%.1f sigma)", f.frame.c_str(), f.translation_mm.norm(),
              f.rotation_deg.norm(), f.sigmas);
}

void PrintModelCheck(const ModelCheck& m) {
  if (!m.run) {
    if (m.note_for_user) std::printf("  held intrinsics %s\n", m.note.c_str());
    return;
  }
  std::printf(
      "  held intrinsics against refining them (score test at 99.9 %%; the largest shift it causes):\n");
  for (const IntrinsicsCandidate& c : m.intrinsics) {
    std::printf("    %-20s chi-square %8.3g against %6.3g on %d directions: %s", c.camera.c_str(),
                c.statistic, c.threshold, c.dof, c.rejected ? "rejected" : "fits");
    if (c.rejected) PrintLargestShift(c.frames);
    std::printf("\n");
  }
}

// The targets' declared size against the robot's translations.
void PrintTargetScale(const TargetScale& t) {
  if (!t.run) return;
  if (!t.determined) {
    std::printf("  targets' size against the robot's translations: %s\n", t.note.c_str());
    return;
  }
  if (t.estimated) {
    std::printf(
        "  targets' print scale, estimated from the robot's translations: true/declared = %.4f +- %.4f "
        "(every "
        "target solved at that size; its sigma in the frames')\n",
        t.scale, t.sigma);
    return;
  }
  std::printf(
      "  targets' size against the robot's translations: true/declared = %.4f +- %.4f (%.1f sigma from 1): "
      "%s",
      t.scale, t.sigma, std::abs(t.z), t.rejected ? "rejected" : "fits");
  if (t.rejected) PrintLargestShift(t.frames);
  std::printf("\n");
}

void PrintUncertainty(const CellSolution& s) {
  const CovarianceReport& cov = *s.covariance;
  std::printf("uncertainty (1 sigma, largest axis; %s):\n",
              FLAGS_noise_known ? "the noise model as is" : "scaled by s0^2");
  for (const BlockCovariance& b : cov.blocks) {
    if (b.per_snapshot || b.kind == FrameKind::kTarget) continue;
    std::printf("  %-28s %8.3f mm %8.4f deg", b.name.c_str(), b.sigma_translation_mm().maxCoeff(),
                b.sigma_rotation_deg().maxCoeff());
    if (const FrameShift m = s.model_check.ModelTerm(b.name); m.sigmas > 0)
      std::printf("   + model term %.3f mm %.4f deg", m.translation_mm.maxCoeff(), m.rotation_deg.maxCoeff());
    if (cov.intrinsics_considered)
      std::printf("   (from the intrinsics: %.0f %% of the translation variance, %.0f %% of the rotation's)",
                  100 * b.intrinsics_share_translation(), 100 * b.intrinsics_share_rotation());
    std::printf("\n");
  }
  for (const LearnedNoiseWidening& w : cov.learned_noise)
    std::printf("  (%s learned from %.0f degrees of freedom: its part of the covariance x %.2f)\n",
                w.group.c_str(), w.dof, w.factor);
  if (s.result.intrinsics_refined) PrintIntrinsics(s.result, cov);
  PrintModelCheck(s.model_check);
  PrintTargetScale(s.target_scale);
  PrintClockOffsets(s.result, cov);
  PrintKinematics(s.result, cov);
  for (const PointUncertainty& p : s.points)
    if (p.name.find(":point") != std::string::npos && p.name.rfind("object/", 0) == 0) {
      const Eigen::Vector3d sd = p.sigma_mm(), e = p.ellipsoid95_semi_axes_mm();
      std::printf(
          "  %s at (%.4f, %.4f, %.4f) m in world: sigma (%.3f, %.3f, %.3f) mm, 95%% ellipsoid semi-axes "
          "(%.3f, "
          "%.3f, %.3f) mm\n",
          p.name.c_str(), p.position_m.x(), p.position_m.y(), p.position_m.z(), sd.x(), sd.y(), sd.z(), e.x(),
          e.y(), e.z());
    }
  if (!cov.strong.empty())
    std::printf("  %zu strongly correlated parameter pairs (|rho| > 0.95) listed in the result\n",
                cov.strong.size());
}

void PrintCrossValidation(const CrossValidationResult& cv, double inflation) {
  if (!cv.applicable()) {
    std::printf("cross-validation: no held-out point could be predicted (%d folds)\n", cv.folds);
    return;
  }
  std::printf(
      "cross-validation (%d folds, %ld held-out points): prediction error %.3f px, %.3f mm at the target "
      "(RMS "
      "per axis); calibration factor %.2f (1 = honest sigmas)%s\n",
      cv.folds, cv.points, cv.rms_px, cv.rms_mm, cv.calibration_factor,
      inflation > 1.0 ? "; the covariance is inflated by it" : "");
}

void PrintVerdict(const Verdict& v) {
  std::printf("verdict: %s%s\n", RatingName(v.rating), v.suspect ? " (suspect: observations dropped)" : "");
  for (const VerdictReason& r : v.reasons) {
    std::printf("  - %s%s\n",
                r.severity == Rating::kGood ? "" : (std::string("[") + RatingName(r.severity) + "] ").c_str(),
                r.finding.c_str());
    if (!r.advice.empty()) std::printf("      -> %s\n", r.advice.c_str());
  }
}

int Run() {
  CheckOutputFile(FLAGS_out, "--out");
  if (!FLAGS_report.empty()) CheckOutputFile(FLAGS_report, "--report"), FindReportLibraries();
  CellSolveOptions opt = OptionsFromFlags();
  std::vector<int> unobserved;
  const auto problem = CellProblem::Make(WithoutUnobservedSnapshots(ReadDataset(FLAGS_dataset), &unobserved));
  opt.solve.refined_cameras = RefinedCameras(problem->cell());
  if (!opt.solve.refined_cameras.empty()) opt.solve.refine_intrinsics = true;
  if (!unobserved.empty() && !FLAGS_quiet)
    std::fprintf(stderr, "note: %zu snapshot(s) that no camera observes left out (first: %d)\n",
                 unobserved.size(), unobserved.front());
  const CellSolution s = SolveCell(problem, opt);
  for (const auto& [phase, seconds] : s.result.phase_seconds)
    VLOG(1) << "time: " << phase << " " << seconds << " s";
  if (FLAGS_strict && s.verdict.rating == Rating::kNotTrustworthy) {
    std::fprintf(stderr, "error: --strict: the verdict is \"not trustworthy\"; nothing written\n");
    for (const VerdictReason& r : s.verdict.reasons)
      if (r.severity == Rating::kNotTrustworthy)
        std::fprintf(stderr, "  - %s\n      -> %s\n", r.finding.c_str(), r.advice.c_str());
    return kExitNotUsable;
  }
  ResultExtras extras;
  extras.covariance = s.covariance ? &*s.covariance : nullptr;
  extras.points = s.covariance ? &s.points : nullptr;
  extras.cross_validation = s.cross_validation ? &*s.cross_validation : nullptr;
  extras.covariance_inflation = s.covariance_inflation;
  extras.verdict = &s.verdict;
  extras.drops = &s.drops;
  extras.model_check = &s.model_check;
  extras.target_scale = &s.target_scale;
  WriteFileAtomically(FLAGS_out, ResultYamlText(s.result, FLAGS_dataset, extras));
  if (!FLAGS_report.empty()) WriteFileAtomically(FLAGS_report, ReportHtml(FLAGS_dataset, FLAGS_out));
  if (FLAGS_json) {
    std::cout << JsonText(SolveSummaryJson(s, FLAGS_dataset, FLAGS_out)) << "\n";
    return kExitOk;
  }
  PrintSolve(s.result);
  PrintFrames(s.result);
  if (s.covariance) PrintUncertainty(s);
  if (s.cross_validation) PrintCrossValidation(*s.cross_validation, s.covariance_inflation);
  if (const auto& c = s.noise_choice)
    std::printf(
        "  %s: log score %.3f against %.3f nats per point (lower predicts better), prediction error %.3f px, "
        "calibration factor %.2f; its answer %.1f sigma from this one%s\n",
        c->model.c_str(), c->cross_validation.log_score, s.cross_validation->log_score,
        c->cross_validation.rms_px, c->cross_validation.calibration_factor, c->largest_shift.sigmas,
        c->largest_shift.frame.empty()
            ? ""
            : (" (" + c->largest_shift.frame + "." + c->largest_shift.axis + ")").c_str());
  PrintVerdict(s.verdict);
  std::printf("result written to %s\n", FLAGS_out.c_str());
  return kExitOk;
}

}  // namespace

Command SolveCommand() {
  return {"solve",
          "joint bundle adjustment of a dataset, from no initial guess; writes the result file",
          {DatasetFlag(),
           OutFlag("=FILE", "the result file to write (YAML, docs/format.md §7)"),
           NoiseFlag(),
           Flag("loss", "=none|huber|cauchy"),
           Flag("loss_scale_px", "=PX"),
           Flag("outlier_sigma", "=K"),
           Flag("max_iterations", "=N"),
           Flag("view_effect", "=auto|on|off"),
           Flag("clock_offsets", "=auto|on|off"),
           Flag("kinematics", "=auto|on|off"),
           Flag("kinematics_stages", "=joint|staged"),
           Flag("model_check", "=auto|on|off"),
           Flag("target_scale_check", "=auto|on|off"),
           Flag("estimate_target_scale"),
           Flag("refine_intrinsics_of", "=CAMERA[,CAMERA]"),
           Flag("rolling_shutter", "=auto|off"),
           Flag("learn_on_subset", "=auto|off"),
           ThreadsFlag("threads (0 = all cores)"),
           RefineIntrinsicsFlag(),
           Flag("noise_known"),
           Flag("covariance"),
           Flag("point_in_object", "=X,Y,Z"),
           Flag("cross_validate", "[=K]").Alone("0"),
           Flag("inflate_covariance"),
           QuietFlag(),
           JsonFlag("print the summary as JSON instead of text (the result file is written as always)"),
           Flag("report", "=FILE.html"),
           Flag("strict")},
          Run};
}

}  // namespace cellcal
