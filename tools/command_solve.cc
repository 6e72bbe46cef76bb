// `cellcal solve --dataset=DIR --out=FILE`: the joint bundle adjustment from no initial guess. Writes the
// result only when Ceres reports a usable solution (else exit 4); an ill-posed problem is refused (exit 3)
// with reasons.
#include <glog/logging.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "io/dataset_io.h"
#include "io/report.h"
#include "io/result_io.h"
#include "io/text_format.h"
#include "problems/errors.h"
#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"
#include "solver/cross_validation.h"
#include "solver/verdict.h"
#include "tools/commands.h"
#include "tools/flags.h"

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

SolveOptions OptionsFromFlags() {
  SolveOptions opt;
  opt.noise = NoiseFromFlag();
  if (FLAGS_loss == "none")
    opt.loss = SolveOptions::Loss::kNone;
  else if (FLAGS_loss == "huber")
    opt.loss = SolveOptions::Loss::kHuber;
  else if (FLAGS_loss == "cauchy")
    opt.loss = SolveOptions::Loss::kCauchy;
  else
    throw InputError("--loss=" + FLAGS_loss + ": expected none, huber or cauchy");
  opt.loss_scale = FLAGS_loss_scale_px;
  opt.loss_scale_unit = SolveOptions::LossScaleUnit::kPixels;
  opt.outlier_sigma = FLAGS_outlier_sigma;
  opt.max_iterations = FLAGS_max_iterations;
  opt.threads = FLAGS_threads;
  opt.progress = !FLAGS_quiet;
  opt.progress_line = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  opt.refine_intrinsics = FLAGS_refine_intrinsics;
  if (const std::string e = opt.Check(); !e.empty()) throw InputError("solve: " + e);
  return opt;
}

void PrintSummary(const SolveResult& r,
                  const CovarianceReport* cov,
                  const std::vector<PointUncertainty>& points) {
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
  if (!r.noise_estimates.empty()) {
    std::printf("\nnoise (declared -> estimated from the data, 1 sigma):");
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
  std::printf("\ndropped as outliers: %zu points\n", r.dropped_observations.size());
  if (!cov) return;
  std::printf("uncertainty (1 sigma, largest axis; %s):\n",
              FLAGS_noise_known ? "the noise model as is" : "scaled by s0^2");
  for (const BlockCovariance& b : cov->blocks) {
    if (b.per_snapshot || b.kind == FrameKind::kTarget) continue;
    std::printf("  %-28s %8.3f mm %8.4f deg", b.name.c_str(), b.sigma_translation_mm().maxCoeff(),
                b.sigma_rotation_deg().maxCoeff());
    if (cov->intrinsics_considered)
      std::printf("   (from the intrinsics: %.0f %% of the translation variance, %.0f %% of the rotation's)",
                  100 * b.intrinsics_share_translation(), 100 * b.intrinsics_share_rotation());
    std::printf("\n");
  }
  if (r.intrinsics_refined)
    for (size_t c = 0; c < r.intrinsics.size(); ++c)
      if (cov->intrinsics_offset.size() > c && cov->intrinsics_offset[c] >= 0) {
        const Matrix18d k = cov->Intrinsics(static_cast<int>(c));
        const CameraIntrinsics& in = r.intrinsics[c];
        std::printf(
            "  intrinsics/%-17s fx %.2f +- %.2f  fy %.2f +- %.2f  cx %.2f +- %.2f  cy %.2f +- %.2f px\n",
            r.problem->cell().cameras[c].name.c_str(), in.fx_px, std::sqrt(k(0, 0)), in.fy_px,
            std::sqrt(k(1, 1)), in.cx_px, std::sqrt(k(2, 2)), in.cy_px, std::sqrt(k(3, 3)));
      }
  for (const PointUncertainty& p : points)
    if (p.name.find(":point") != std::string::npos && p.name.rfind("object/", 0) == 0) {
      const Eigen::Vector3d s = p.sigma_mm(), e = p.ellipsoid95_semi_axes_mm();
      std::printf(
          "  %s at (%.4f, %.4f, %.4f) m in world: sigma (%.3f, %.3f, %.3f) mm, 95%% ellipsoid semi-axes "
          "(%.3f, "
          "%.3f, %.3f) mm\n",
          p.name.c_str(), p.position_m.x(), p.position_m.y(), p.position_m.z(), s.x(), s.y(), s.z(), e.x(),
          e.y(), e.z());
    }
  if (!cov->strong.empty())
    std::printf("  %zu strongly correlated parameter pairs (|rho| > 0.95) listed in the result\n",
                cov->strong.size());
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

// The summary for scripts (docs/cli.md): what the text summary says, as JSON.
nlohmann::json SummaryJson(const SolveResult& r,
                           const CovarianceReport* cov,
                           const std::optional<CrossValidationResult>& cv,
                           const Verdict& verdict) {
  auto stats = [](const ResidualStats& s) {
    return nlohmann::json{{"points", s.points}, {"rms_px", s.rms_px}};
  };
  nlohmann::json j;
  j["dataset"] = FLAGS_dataset;
  j["result"] = FLAGS_out;
  j["verdict"] = {{"rating", RatingName(verdict.rating)},
                  {"suspect", verdict.suspect},
                  {"reasons", nlohmann::json::array()}};
  for (const VerdictReason& v : verdict.reasons)
    j["verdict"]["reasons"].push_back(
        {{"severity", v.severity == Rating::kGood ? "note" : RatingName(v.severity)},
         {"finding", v.finding},
         {"advice", v.advice}});
  j["solver"] = {{"seconds", r.seconds},
                 {"rounds", r.rounds},
                 {"iterations", r.iterations},
                 {"residuals", r.num_residuals},
                 {"parameters", r.num_parameters},
                 {"linear_solver", r.linear_solver},
                 {"sigma0", r.sigma0},
                 {"termination", r.termination}};
  j["reprojection_rms_px"] = {{"overall", stats(r.overall)},
                              {"per_camera", nlohmann::json::object()},
                              {"per_target", nlohmann::json::object()}};
  for (const auto& [name, s] : r.per_camera) j["reprojection_rms_px"]["per_camera"][name] = stats(s);
  for (const auto& [name, s] : r.per_target) j["reprojection_rms_px"]["per_target"][name] = stats(s);
  j["noise"] = {{"mode", r.options.noise == SolveOptions::Noise::kEstimate ? "estimated" : "declared"},
                {"groups", nlohmann::json::array()}};
  for (const NoiseGroupEstimate& g : r.noise_estimates)
    j["noise"]["groups"].push_back({{"name", g.name},
                                    {"unit", g.unit.empty() ? "x" : g.unit},
                                    {"declared", g.declared},
                                    {"estimated", g.estimated},
                                    {"used", g.used},
                                    {"agrees_with_declared", g.agrees_with_declared},
                                    {"sigma_of_estimate", g.estimated_sigma},
                                    {"redundancy", g.redundancy},
                                    {"estimable", g.estimable}});
  j["dropped"] = {{"points", r.dropped_observations.size()},
                  {"fraction", r.dropped_fraction},
                  {"snapshots", r.dropped_snapshots},
                  {"images", nlohmann::json::array()}};
  for (const auto& [snapshot, camera] : r.dropped_images)
    j["dropped"]["images"].push_back({{"snapshot", snapshot}, {"camera", camera}});
  j["uncertainty"] = nlohmann::json::array();
  if (cov)
    for (const BlockCovariance& b : cov->blocks) {
      if (b.per_snapshot) continue;
      const Eigen::Vector3d t = b.sigma_translation_mm(), q = b.sigma_rotation_deg();
      j["uncertainty"].push_back({{"frame", b.name},
                                  {"sigma_translation_mm", {t.x(), t.y(), t.z()}},
                                  {"sigma_rotation_deg", {q.x(), q.y(), q.z()}}});
    }
  if (cv && cv->applicable())
    j["cross_validation"] = {{"folds", cv->folds},
                             {"points", cv->points},
                             {"rms_px", cv->rms_px},
                             {"rms_mm", cv->rms_mm},
                             {"calibration_factor", cv->calibration_factor}};
  j["timing_s"] = nlohmann::json::array();
  for (const auto& [phase, seconds] : r.phase_seconds)
    j["timing_s"].push_back({{"phase", phase}, {"seconds", seconds}});
  return j;
}

}  // namespace

int RunSolve() {
  RequireFlags({"dataset", "out"}, "cellcal solve --dataset=DIR --out=FILE");
  CheckOutputFile(FLAGS_out, "--out");
  if (!FLAGS_report.empty()) CheckOutputFile(FLAGS_report, "--report"), FindReportLibraries();
  const SolveOptions opt = OptionsFromFlags();
  const std::vector<Eigen::Vector3d> points_in_object = PointsInObject();
  std::vector<int> unobserved;
  const auto problem = CellProblem::Make(WithoutUnobservedSnapshots(ReadDataset(FLAGS_dataset), &unobserved));
  if (!unobserved.empty() && !FLAGS_quiet)
    std::fprintf(stderr, "note: %zu snapshot(s) that no camera observes left out (first: %d)\n",
                 unobserved.size(), unobserved.front());
  SolveResult r = SolveBundleAdjustment(problem, opt);
  for (const auto& [phase, seconds] : r.phase_seconds) VLOG(1) << "time: " << phase << " " << seconds << " s";
  if (!r.usable) throw NotUsableError("the solver found no usable solution: " + r.termination);
  CovarianceReport cov;
  std::vector<PointUncertainty> points;
  std::optional<CrossValidationResult> cv;
  if (FLAGS_cross_validate >= 0 || FLAGS_inflate_covariance) {
    CrossValidationOptions co;
    co.folds = std::max(0, FLAGS_cross_validate);
    co.threads = FLAGS_threads;
    cv = CrossValidate(r, co);
  }
  double inflation = 1.0;
  if (FLAGS_inflate_covariance && cv && cv->applicable() && cv->calibration_factor > 1.0)
    inflation = cv->calibration_factor;
  if (FLAGS_covariance) {
    CovarianceOptions copt;
    copt.noise_known = FLAGS_noise_known;
    cov = ComputeCovariance(r, copt);
    if (!cov.observable) {
      std::vector<std::string> reasons = {"the problem is rank deficient (nothing written):"};
      reasons.insert(reasons.end(), cov.unobservable.begin(), cov.unobservable.end());
      throw UnsolvableError(reasons);
    }
    // Inflated by the held-out calibration factor: sigmas scale by it, covariances by its square.
    const double f2 = inflation * inflation;
    cov.static_covariance *= f2;
    for (BlockCovariance& b : cov.blocks) b.covariance *= f2;
    for (int i = 0; i < problem->num_frames(); ++i)
      if (const BlockCovariance* b = cov.Find(FrameId(i))) r.frames.frames[i].covariance = b->covariance;
    points = PropagateToPoints(*problem, r.poses, cov, points_in_object);
  }
  const Verdict verdict = AssessSolution(r, FLAGS_covariance ? &cov : nullptr, cv ? &*cv : nullptr);
  ResultExtras extras;
  extras.covariance = FLAGS_covariance ? &cov : nullptr;
  extras.points = FLAGS_covariance ? &points : nullptr;
  extras.cross_validation = cv ? &*cv : nullptr;
  extras.covariance_inflation = inflation;
  extras.verdict = &verdict;
  WriteFileAtomically(FLAGS_out, ResultYamlText(r, FLAGS_dataset, extras));
  if (!FLAGS_report.empty()) WriteFileAtomically(FLAGS_report, ReportHtml(FLAGS_dataset, FLAGS_out));
  if (FLAGS_json) {
    std::cout << JsonText(SummaryJson(r, FLAGS_covariance ? &cov : nullptr, cv, verdict)) << "\n";
    return kExitOk;
  }
  PrintSummary(r, FLAGS_covariance ? &cov : nullptr, points);
  if (cv) PrintCrossValidation(*cv, inflation);
  PrintVerdict(verdict);
  std::printf("result written to %s\n", FLAGS_out.c_str());
  return kExitOk;
}

}  // namespace cellcal
