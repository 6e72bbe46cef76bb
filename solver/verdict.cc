// Implementation of the verdict (see verdict.h).
#include "solver/verdict.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "solver/clock_offsets.h"
#include "solver/closed_form.h"
#include "solver/coverage.h"
#include "solver/families/families.h"
#include "solver/model_residuals.h"

namespace cellcal {
namespace {

std::string Format(const char* fmt, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c, d);
  return buf;
}

std::string Join(const std::vector<std::string>& v, size_t max = 8) {
  std::string s;
  for (size_t i = 0; i < v.size() && i < max; ++i) s += (i ? ", " : "") + v[i];
  if (v.size() > max) s += " and " + std::to_string(v.size() - max) + " more";
  return s;
}

void NoiseReasons(const SolveResult& r, Verdict* v) {
  if (r.options.noise == SolveOptions::Noise::kDeclared) {
    if (r.sigma0 > 1.5 || (r.sigma0 > 0 && r.sigma0 < 0.67))
      v->reasons.push_back({Rating::kUseWithCaution,
                            Format("the residuals are %.2f times the declared noise (sigma0) and the noise "
                                   "was taken as declared",
                                   r.sigma0),
                            "solve with --noise=estimate (the default), or correct the declared noise"});
    return;
  }
  for (const NoiseGroupEstimate& g : r.noise_estimates) {
    // A camera that declares no noise has nothing for the estimate to disagree with.
    if (!g.estimable || g.agrees_with_declared || !(g.declared > 0) || g.undeclared) continue;
    const double ratio = g.estimated / g.declared;
    if (ratio <= kNoiseRatioNoted && ratio >= 1.0 / kNoiseRatioNoted) continue;
    const bool larger = ratio > 1;
    std::string advice;
    switch (g.kind) {
      case NoiseGroupKind::kCameraPixels:
      case NoiseGroupKind::kCameraStaticScenes:
        advice = larger ? "check this camera's intrinsics (--refine_intrinsics, or calibrate it again), its "
                          "focus and its detections (detect --annotate); or declare its pixel_noise_px"
                        : "declare the smaller pixel_noise_px";
        break;
      case NoiseGroupKind::kRobotRotation:
      case NoiseGroupKind::kRobotTranslation:
      case NoiseGroupKind::kRobot:
        advice = larger ? "the robot errs more than declared: what counts here is its accuracy over the "
                          "workspace, not its repeatability; declare robot.noise from these estimates, or "
                          "calibrate the robot's kinematics"
                        : "declare the smaller robot.noise";
        break;
      default:
        advice = larger ? "the markers sit further from their CAD poses than their tolerance says: widen the "
                          "offset prior or leave them free"
                        : "the markers sit closer to CAD than their tolerance says";
    }
    v->reasons.push_back({Rating::kUseWithCaution,
                          g.name + ": estimated " + Format("%.3g", g.estimated) + " " + g.unit + ", " +
                              Format("%.1fx", ratio) + " the declared " + Format("%.3g", g.declared) + " " +
                              g.unit + " (the estimate was used)",
                          advice});
  }
}

// A camera whose residuals, against its declared noise, are many times what the best camera's are: its model
// (intrinsics, lens model, clock, rolling shutter) does not fit. The learned noise absorbs the misfit (in its
// base or its oblique part) and treats an error shared by the corners of a view as independent per corner, so
// the sigmas do not cover it. Measured on the residuals themselves, whatever part of the noise took them.
void CameraMisfitReasons(const SolveResult& r, Verdict* v) {
  constexpr long kMinPoints = 20;
  std::map<std::string, double> ratio;  // RMS over the declared noise, per camera
  for (const Camera& c : r.problem->cell().cameras) {
    const auto s = r.per_camera.find(c.name);
    if (s != r.per_camera.end() && s->second.points >= kMinPoints && c.pixel_noise_px > 0)
      ratio[c.name] = s->second.rms_px / c.pixel_noise_px;
  }
  if (ratio.size() < 2) return;
  const auto best = std::min_element(ratio.begin(), ratio.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  for (const auto& [name, k] : ratio) {
    if (k <= kNoiseRatioNoted || k <= kCameraMisfitFactor * best->second) continue;
    // Its views' shared error modelled as a per-view effect: the sigmas count it once per view.
    const int camera = r.problem->cell().CameraIndex(name);
    const bool modelled =
        std::any_of(r.options.view_effects.begin(), r.options.view_effects.end(),
                    [&](const SolveOptions::ViewEffectCamera& e) { return e.camera == camera; });
    v->reasons.push_back(
        {modelled ? Rating::kUseWithCaution : Rating::kNotTrustworthy,
         "camera " + name +
             Format(": residuals %.1fx its declared noise (RMS %.3g px) against %.1fx for ", k,
                    r.per_camera.at(name).rms_px, best->second) +
             best->first + ": the model does not fit this camera" +
             (modelled
                  ? "; the error its views share is modelled as a per-view effect, which the sigmas count, "
                    "but a random effect only approximates a systematic error"
                  : ", and the error its views share is counted as independent noise (the sigmas do not "
                    "cover it)"),
         "calibrate its intrinsics again (cellcal intrinsics, or --refine_intrinsics), check its lens model "
         "and that it is triggered with the others (a clock offset or rolling shutter with a moving board); "
         "or leave it out"});
  }
}

void DropReasons(const SolveResult& r, Verdict* v) {
  if (r.dropped_fraction > kDroppedFractionSuspect) {
    v->suspect = true;
    v->reasons.push_back(
        {Rating::kUseWithCaution,
         Format("%.0f %% of the points were dropped as outliers (more than 10 %%)", 100 * r.dropped_fraction),
         "look at the images with the most dropped points (detect --annotate) and check the targets' layouts "
         "and "
         "ids, the intrinsics and the robot's pose conventions"});
  }
  if (!r.dropped_snapshots.empty()) {
    v->suspect = true;
    std::vector<std::string> ids;
    for (int id : r.dropped_snapshots) ids.push_back(std::to_string(id));
    v->reasons.push_back(
        {Rating::kUseWithCaution, "every point of snapshot(s) " + Join(ids) + " was dropped",
         "check the robot pose recorded for them (a pose of another moment, a typo) and their "
         "images"});
  }
  std::vector<std::string> images;
  std::set<int> whole(r.dropped_snapshots.begin(), r.dropped_snapshots.end());
  for (const auto& [id, camera] : r.dropped_images)
    if (!whole.count(id)) images.push_back(camera + "@" + std::to_string(id));
  if (!images.empty())
    v->reasons.push_back({Rating::kGood, "whole images dropped: " + Join(images),
                          "look at them (detect --annotate): a wrong id, a reflection, motion blur"});
}

// Dropped sets that would move an estimate by more than a sigma: the model misfits there.
void MisfitReasons(const DropInfluence& drops, Verdict* v) {
  constexpr int kNamed = 5;
  int named = 0;
  for (const DroppedSet& d : drops.sets) {
    if (!d.misfit || named++ >= kNamed) continue;
    const std::string cure =
        d.whole_image ? "look at the image (blur, a wrong robot pose, a wrong id) and leave it "
                        "out if it is bad"
        : d.at_edge   ? "the lens model does not fit the image's edge: a richer distortion "
                        "model (--refine_intrinsics with more coefficients) or a mask of the "
                        "edge"
                      : "look at that region of the image (a reflection, a bent or dirty "
                        "marker) and mask it";
    v->reasons.push_back(
        {Rating::kUseWithCaution,
         std::to_string(d.points) + " dropped point(s) in image " + d.camera + "@" +
             std::to_string(d.snapshot_id) + " pull " + d.moved +
             Format(" by %.1f sigma: the model does not fit there (not an outlier)", d.shift_sigmas),
         cure});
  }
  const int more = drops.misfits() - kNamed;
  if (more > 0)
    v->reasons.push_back({Rating::kUseWithCaution,
                          std::to_string(more) +
                              " more image(s) whose dropped points move an estimate by more "
                              "than a sigma (result: drop_influence)",
                          ""});
}

// Held intrinsics whose own calibration flagged images it still used.
void IntrinsicsProvenanceReasons(const SolveResult& r, Verdict* v) {
  if (!r.problem || r.options.refine_intrinsics) return;
  for (const Camera& c : r.problem->cell().cameras) {
    if (c.intrinsics_flagged_images.empty()) continue;
    std::string names;
    for (size_t i = 0; i < c.intrinsics_flagged_images.size() && i < 3; ++i)
      names += (i ? ", " : "") + c.intrinsics_flagged_images[i];
    if (c.intrinsics_flagged_images.size() > 3) names += ", ...";
    v->reasons.push_back({Rating::kUseWithCaution,
                          "camera " + c.name + "'s intrinsics (" + c.intrinsics_file +
                              ") come from a calibration that used " +
                              std::to_string(c.intrinsics_flagged_images.size()) +
                              " image(s) it flagged as outliers itself (" + names + ")",
                          "calibrate " + c.name +
                              " again without them (cellcal intrinsics leaves flagged images out by default; "
                              "add images if too "
                              "few were left), or refine its intrinsics here (--refine_intrinsics)"});
  }
}

// A camera whose held intrinsics the data reject, and how far refining them would move the answer.
void ModelCheckReasons(const ModelCheck* check, Verdict* v) {
  if (!check) return;
  if (!check->run && check->note_for_user)
    v->reasons.push_back({Rating::kGood, "the held intrinsics were " + check->note, ""});
  for (const IntrinsicsCandidate& c : check->intrinsics) {
    if (!c.rejected || c.frames.empty()) continue;
    const FrameShift& f = c.frames.front();
    const bool far = f.sigmas > kModelShiftSigmas;
    const std::string what = c.refined ? "'s lens model" : "'s held intrinsics";
    const std::string finding =
        "camera " + c.camera + what +
        Format(" do not fit its pixels (chi-square %.0f against %.1f on %.0f directions of ", c.statistic,
               c.threshold, c.dof) +
        c.model + "): refining them (" + c.intrinsics_shift + ") moves " + f.frame +
        Format(" by %.3g mm / %.3g deg, %.1f sigma (", f.translation_mm.norm(), f.rotation_deg.norm(),
               f.sigmas) +
        f.axis + ")" +
        (far ? ": the answer depends on a model the data reject"
             : ", within its reported uncertainty; carried as a model term");
    const std::string cure =
        !c.rational
            ? "calibrate " + c.camera +
                  "'s intrinsics again (cellcal intrinsics, on images that cover the field of view) or "
                  "refine them here (--refine_intrinsics_of=" +
                  c.camera + ")"
        : c.declared_coefficients >= 5
            ? "use the rational lens model for " + c.camera +
                  ": calibrate it with 8 distortion coefficients (cellcal intrinsics --distortion=8) or "
                  "declare "
                  "k4-k6 in its intrinsics, and solve again"
            : "model " + c.camera +
                  "'s lens distortion: calibrate it with cellcal intrinsics (5 coefficients by default, "
                  "--distortion=8 for the rational model) or declare the coefficients and refine them here "
                  "(--refine_intrinsics), and solve again";
    v->reasons.push_back({far ? Rating::kNotTrustworthy : Rating::kGood, finding, far ? cure : ""});
  }
}

// The targets' declared sizes against the robot's translations (solver/target_scale.h).
void TargetScaleReasons(const TargetScale* t, Verdict* v) {
  if (!t || !t->run || !t->determined || !t->rejected || t->frames.empty()) return;
  const FrameShift& f = t->frames.front();
  const bool far = f.sigmas > kModelShiftSigmas;
  const std::string finding =
      Format(
          "the targets' declared sizes and the robot's translations disagree: the data prefer every target "
          "%.4f +- %.4f times its declared size (%.1f sigma from 1), at which ",
          t->scale, t->sigma, std::abs(t->z)) +
      f.frame +
      Format(" moves by %.3g mm / %.3g deg, %.1f sigma (", f.translation_mm.norm(), f.rotation_deg.norm(),
             f.sigmas) +
      f.axis + ")" +
      (far ? ": the answer depends on the declared sizes" : ", within its reported uncertainty");
  const std::string cure =
      "measure a printed square or marker and correct its size in cell.yaml (a print scaled by the printer, "
      "a size in the wrong unit), or estimate the print scale with --estimate_target_scale; where the sizes "
      "are right, the robot's translations or the camera model are off (a rejected intrinsics check above "
      "says which)";
  v->reasons.push_back({far ? Rating::kNotTrustworthy : Rating::kGood, finding, far ? cure : ""});
}

// The noise as declared against the noise learned, by held-out prediction, and how far the answer moves.
void NoiseChoiceReasons(const CrossValidationResult* cv, const HeldOutCandidate* c, Verdict* v) {
  if (!cv || !c) return;
  const FrameShift& f = c->largest_shift;
  const bool far = f.sigmas > kModelShiftSigmas;
  const std::string numbers =
      Format(
          "held-out prediction with the noise as declared: log score %.3f nats per point against %.3f with "
          "it learned (lower is better; prediction error %.3g px against ",
          c->cross_validation.log_score, cv->log_score, c->cross_validation.rms_px) +
      Format("%.3g px, calibration factor %.2f against ", cv->rms_px,
             c->cross_validation.calibration_factor) +
      Format("%.2f)", cv->calibration_factor) +
      (f.frame.empty() ? std::string()
                       : "; the two answers differ by " +
                             Format("%.3g mm / %.3g deg, %.1f sigma (", f.translation_mm.norm(),
                                    f.rotation_deg.norm(), f.sigmas) +
                             f.frame + "." + f.axis + ")");
  if (c->predicts_better)
    v->reasons.push_back({far ? Rating::kNotTrustworthy : Rating::kUseWithCaution,
                          numbers + ": the declared noise predicts snapshots the solve did not see better",
                          "solve with --noise=declared, or find what the learned noise absorbs (the robot's "
                          "kinematics, a camera's intrinsics)"});
  else if (c->predicts_as_well)
    v->reasons.push_back({far ? Rating::kNotTrustworthy : Rating::kGood,
                          numbers + (far ? ": both predict about as well, and the answer depends on which"
                                         : ": both predict about as well"),
                          far ? "the data cannot tell the noise models apart here: add snapshots that vary "
                                "what the weak frame depends on, or declare the noise you know"
                              : ""});
  else
    v->reasons.push_back({Rating::kGood, numbers + ": held-out prediction confirms the learned noise", ""});
}

void CrossValidationReasons(const CrossValidationResult* cv, Verdict* v) {
  if (!cv) {
    v->reasons.push_back({Rating::kGood, "the sigmas were not tested on held-out snapshots",
                          "run solve with --cross_validate to test them"});
    return;
  }
  if (!cv->applicable()) {
    v->reasons.push_back(
        {Rating::kGood,
         "cross-validation could not predict any held-out point (every view is a static "
         "scene or needs its own snapshot's board or object pose)",
         "held-out validation needs views through the robot: arm-camera images or targets on "
         "the flange"});
    return;
  }
  const double f = cv->calibration_factor;
  const std::string numbers =
      Format("calibration factor %.2f over %.0f held-out points in %.0f folds", f,
             static_cast<double>(cv->points), cv->folds) +
      Format(" (prediction error %.3g px, %.3g mm at the target, RMS per axis)", cv->rms_px, cv->rms_mm);
  if (f > kCalibrationFactorCaution)
    v->reasons.push_back(
        {f > kCalibrationFactorUntrustworthy ? Rating::kNotTrustworthy : Rating::kUseWithCaution,
         numbers + ": the reported sigmas are " + Format("%.1f", f) +
             " times too small for snapshots the solve did not see",
         "pass --inflate_covariance to scale the reported covariance by it, and look for what "
         "the model lacks (intrinsics to refine, the robot's kinematics, moving targets)"});
  else if (f < 1.0 / kCalibrationFactorCaution)
    v->reasons.push_back({Rating::kGood, numbers + ": the reported sigmas are conservative", ""});
  else
    v->reasons.push_back({Rating::kGood, numbers + ": the reported sigmas predict held-out snapshots", ""});
}

// Rotations of the flange between the snapshots a camera saw: the singular values (RMS, degrees) and axes
// (in the flange frame of the first) of their rotation vectors.
bool RotationSpread(const CellProblem& cp, int camera, Eigen::Vector3d* spread_deg, Eigen::Matrix3d* axes) {
  const std::vector<Pose> poses = ReportedFlangePosesSeenBy(cp, camera);
  if (poses.size() < 3) return false;
  Eigen::MatrixXd w(poses.size() - 1, 3);
  for (size_t k = 1; k < poses.size(); ++k)
    w.row(k - 1) =
        RotationVectorFromQuaternion(poses[0].rotation.conjugate() * poses[k].rotation).transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(w, Eigen::ComputeFullV);
  *spread_deg = svd.singularValues() / std::sqrt(static_cast<double>(w.rows())) * RadToDeg(1.0);
  *axes = svd.matrixV();
  return true;
}

void GeometryReasons(const SolveResult& r, const CovarianceReport& cov, Verdict* v) {
  const CellProblem& cp = *r.problem;
  for (const BlockCovariance& b : cov.blocks) {
    if (b.per_snapshot || (b.kind != FrameKind::kHandEye && b.kind != FrameKind::kCamera)) continue;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(b.covariance.bottomRightCorner<3, 3>());
    const Eigen::Vector3d l = es.eigenvalues().cwiseMax(0);
    if (!(l[2] > 0) || !(l[0] > 0) || std::sqrt(l[2] / l[0]) < kWeakDirectionRatio) continue;
    const Eigen::Vector3d dir = es.eigenvectors().col(2);
    std::string finding = b.name +
                          Format(": its translation along (%.2f, %.2f, %.2f)", dir.x(), dir.y(), dir.z()) +
                          " in " + cp.frame(b.frame).parent.ToString() +
                          Format(" is %.0f times less certain than across it (sigma %.3g mm)",
                                 std::sqrt(l[2] / l[0]), std::sqrt(l[2]) * 1e3);
    std::string advice = "add views that constrain it";
    Eigen::Vector3d spread;
    Eigen::Matrix3d axes;
    const FrameInfo& f = cp.frame(b.frame);
    if (f.camera >= 0 && b.kind == FrameKind::kHandEye && RotationSpread(cp, f.camera, &spread, &axes)) {
      const Eigen::Vector3d a = axes.col(0);
      finding +=
          Format(
              "; the robot's rotations between its snapshots are mostly about (%.2f, %.2f, %.2f) in the "
              "flange",
              a.x(), a.y(), a.z()) +
          Format(" (%.1f deg RMS, against %.1f and %.1f about the others)", spread[0], spread[1], spread[2]);
      advice = "add snapshots with the flange rotated about axes across that one";
    }
    v->reasons.push_back({Rating::kGood, finding, advice});
  }
  std::vector<std::string> pairs;
  for (const StrongCorrelation& s : cov.strong)
    if (std::abs(s.rho) > kCorrelationNoted) pairs.push_back(s.a + " ~ " + s.b + Format(" (%.3f)", s.rho));
  if (!pairs.empty())
    v->reasons.push_back({Rating::kGood,
                          "strongly correlated parameters of different frames: " + Join(pairs, 4),
                          "the data tell them apart poorly: views from more directions, or a prior on one of "
                          "them, separate them"});
}

}  // namespace

const char* RatingName(Rating rating) {
  switch (rating) {
    case Rating::kGood:
      return "good";
    case Rating::kUseWithCaution:
      return "use with caution";
    case Rating::kNotTrustworthy:
      return "not trustworthy";
  }
  return "?";
}

// Refined intrinsics are known only where the points were: a camera whose points cover little of its image
// has a distortion extrapolated beyond them, whatever its sigmas say.
void CoverageReasons(const SolveResult& r, Verdict* v) {
  if (!r.intrinsics_refined || !r.problem) return;
  const std::vector<ImageCoverage> coverage = MeasureCoverage(*r.problem, r.intrinsics, r.dropped);
  for (size_t c = 0; c < coverage.size(); ++c)
    if (coverage[c].Poor() && RefinesIntrinsics(*r.problem, r.options, static_cast<int>(c)))
      v->reasons.push_back({Rating::kUseWithCaution,
                            "camera " + r.problem->cell().cameras[c].name + ": " + coverage[c].Describe(),
                            "add views that put the target into the image's corners and edges, or calibrate "
                            "the intrinsics on such views (cellcal intrinsics) and keep them fixed"});
}

// A moving board seen by several cameras at once: a camera whose views of it are shifted as a whole, far
// beyond what its pixel noise allows a view's mean, saw the board at another moment (cameras not triggered
// together, or a rolling shutter). The board pose of each snapshot is shared by all cameras, so such a shift
// cannot be fitted away.
void SynchronyReasons(const SolveResult& r, Verdict* v) {
  if (!r.problem || r.noise.cameras.empty()) return;
  const CellProblem& cp = *r.problem;
  std::map<std::pair<int, int>, int> cameras_on_board;  // (snapshot, target) -> cameras
  for (const TargetView& view : cp.views())
    if (cp.cell().targets[view.target].mount.kind == MountKind::kBoard)
      ++cameras_on_board[{cp.images()[view.image].snapshot, view.target}];
  const std::vector<Eigen::Vector2d> errors = ModelReprojectionErrors(cp, r.parameters, r.intrinsics, false);
  std::vector<double> statistic(cp.num_cameras(), 0.0), shift(cp.num_cameras(), 0.0);
  std::vector<int> views(cp.num_cameras(), 0);
  for (const TargetView& view : cp.views()) {
    const Image& image = cp.images()[view.image];
    if (cp.cell().targets[view.target].mount.kind != MountKind::kBoard ||
        cameras_on_board[{image.snapshot, view.target}] < 2)
      continue;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    int n = 0;
    for (int i = view.first; i < view.end; ++i)
      if (!r.dropped[i] && errors[i].allFinite()) mean += errors[i], ++n;
    if (n < 4) continue;
    mean /= n;
    const double sigma = r.noise.cameras[image.camera].image_px;
    statistic[image.camera] += n * mean.squaredNorm() / (sigma * sigma);
    shift[image.camera] += mean.norm();
    ++views[image.camera];
  }
  for (int c = 0; c < cp.num_cameras(); ++c) {
    // Per view, the mean of n points has 2 degrees of freedom at most (less what the shared board pose
    // absorbs): nine times that (three times the sigma of a view's mean), over at least 5 views, is no
    // chance.
    if (views[c] < 5 || statistic[c] < kShiftedViewsFactor * 2.0 * views[c]) continue;
    char finding[256];
    std::snprintf(
        finding, sizeof(finding),
        "camera %s: its views of the moving board are shifted as a whole, by %.2f px on average, %.0fx "
        "the shift its pixel noise allows",
        cp.cell().cameras[c].name.c_str(), shift[c] / views[c], std::sqrt(statistic[c] / (2.0 * views[c])));
    v->reasons.push_back(
        {Rating::kUseWithCaution, finding,
         "check that the cameras were triggered together (a time offset, or a rolling shutter "
         "with a moving board, shifts whole views); hold the board still for each snapshot"});
  }
}

// A camera's modelled view effects that grow with where the target is (residual_structure.h): a wrong
// intrinsic, which a random effect does not cover; unless the camera's declared intrinsics uncertainty (which
// the covariance carries) reaches that far: a focal length off by the depth slope within 3 of its sigmas.
void SystematicEffectReasons(const SolveResult& r, int camera, Verdict* v) {
  const auto systematic = TestViewEffects(*r.problem, r.parameters, camera);
  if (!systematic || !systematic->systematic) return;
  const Camera& cam = r.problem->cell().cameras[camera];
  const auto covariance = IntrinsicsCovariance(cam);
  const double focal_sigma = covariance ? std::sqrt((*covariance)(0, 0)) / cam.intrinsics.fx_px : 0.0;
  const bool covered = !r.intrinsics_refined && std::abs(systematic->depth_slope) <= 3 * focal_sigma;
  std::string finding = systematic->Describe(cam.name);
  if (covered)
    finding +=
        Format("; within 3 sigmas of its declared focal length (%.2f %%), whose uncertainty the sigmas carry",
               100 * focal_sigma);
  else
    finding += ", and the sigmas do not cover that";
  v->reasons.push_back(
      {covered ? Rating::kGood : Rating::kNotTrustworthy, finding,
       covered ? ""
               : "calibrate its intrinsics again (cellcal intrinsics, on views that fill the image) "
                 "or refine them in the solve (--refine_intrinsics)"});
}

// Errors shared within views (residual_structure.h). Modelled, a view's shared error counts once; one that
// follows the motion from snapshot to snapshot is systematic (a clock offset, a rolling shutter), which a
// random per-view effect only approximates; not modelled, the sigmas count it once per corner.
void ResidualStructureReasons(const SolveResult& r, Verdict* v) {
  if (!r.problem) return;
  const Cell& cell = r.problem->cell();
  for (const CameraResidualStructure& c : r.residual_structure) {
    if (c.modelled) SystematicEffectReasons(r, c.camera, v);
    if (!c.significant && !c.modelled) continue;
    std::string finding = c.Describe(cell.cameras[c.camera].name);
    const bool follows_motion = std::isfinite(c.temporal_correlation) && c.temporal_correlation > 0.5;
    if (!c.modelled) {
      v->reasons.push_back(
          {Rating::kUseWithCaution,
           finding + "; counted as independent per corner, they make its sigmas too small",
           "solve with the noise estimated and --view_effect=auto (the default) to model them"});
      continue;
    }
    for (const SolveOptions::ViewEffectCamera& e : r.options.view_effects)
      if (e.camera == c.camera) {
        char text[200];
        std::snprintf(
            text, sizeof(text),
            "; modelled as a per-view effect of %.3f deg / %.2f mm per axis (learned), so each view's "
            "shared error counts once in the sigmas",
            RadToDeg(e.rotation_rad * std::sqrt(r.noise.Factor(ViewRotationGroupName(cell, c.camera)))),
            1e3 * e.translation_m * std::sqrt(r.noise.Factor(ViewTranslationGroupName(cell, c.camera))));
        finding += text;
      }
    if (follows_motion)
      v->reasons.push_back(
          {Rating::kUseWithCaution, finding,
           "errors that follow the motion are systematic, which a random per-view effect only "
           "approximates: trigger the cameras together, or hold the target still for each "
           "snapshot"});
    else
      v->reasons.push_back({Rating::kGood, finding, ""});
  }
}

// Clock offsets estimated from the board's motion (clock_offsets.h): one beyond 3 of its sigmas is named;
// beyond a quarter of the snapshot interval, the motion it is interpolated over is far from a straight line.
void ClockOffsetReasons(const SolveResult& r, const CovarianceReport* cov, Verdict* v) {
  if (!r.problem) return;
  const auto& cameras = r.problem->cell().cameras;
  for (const ClockOffsetEstimate& e : ClockOffsetEstimates(*r.problem, r.parameters, cov)) {
    if (std::abs(e.line_time) > 3 * e.line_time_sigma) {
      char finding[300];
      const double rows = cameras[e.camera].intrinsics.height_px;
      std::snprintf(
          finding, sizeof(finding),
          "camera %s has a rolling shutter: its rows are exposed %.3g +- %.2g %s apart (%.3g %s over "
          "its %.0f rows); estimated from the moving board and modelled",
          cameras[e.camera].name.c_str(), (e.by_index ? 1.0 : 1e6) * e.line_time,
          (e.by_index ? 1.0 : 1e6) * e.line_time_sigma, e.by_index ? "snapshot intervals" : "us",
          (e.by_index ? 1.0 : 1e3) * e.line_time * rows, e.by_index ? "snapshot intervals" : "ms", rows);
      v->reasons.push_back({Rating::kGood, finding, ""});
    }
    if (e.camera == e.reference || !(std::abs(e.offset) > 3 * e.sigma)) continue;
    const double scale = e.by_index ? 1.0 : 1e3;
    char finding[300];
    std::snprintf(
        finding, sizeof(finding),
        "camera %s saw the moving board %.3g +- %.2g %s %s camera %s: its clock offset is estimated "
        "from the board's motion between snapshots and modelled",
        cameras[e.camera].name.c_str(), scale * std::abs(e.offset), scale * e.sigma,
        e.by_index ? "snapshot intervals" : "ms", e.offset > 0 ? "after" : "before",
        cameras[e.reference].name.c_str());
    const bool far = e.interval > 0 && std::abs(e.offset) > 0.25 * e.interval;
    v->reasons.push_back({far ? Rating::kUseWithCaution : Rating::kGood, finding,
                          far ? "the offset is over a quarter of the interval between snapshots, where the "
                                "motion is taken as uniform: trigger the cameras together, or take snapshots "
                                "closer in time"
                              : ""});
  }
}

Verdict AssessSolution(const SolveResult& r,
                       const CovarianceReport* cov,
                       const CrossValidationResult* cv,
                       const DropInfluence* drops,
                       const ModelCheck* model_check,
                       const HeldOutCandidate* noise_choice,
                       const TargetScale* target_scale) {
  Verdict v;
  if (drops) MisfitReasons(*drops, &v);
  ModelCheckReasons(model_check, &v);
  TargetScaleReasons(target_scale, &v);
  IntrinsicsProvenanceReasons(r, &v);
  NoiseReasons(r, &v);
  CameraMisfitReasons(r, &v);
  CoverageReasons(r, &v);
  SynchronyReasons(r, &v);
  ResidualStructureReasons(r, &v);
  ClockOffsetReasons(r, cov, &v);
  DropReasons(r, &v);
  CrossValidationReasons(cv, &v);
  NoiseChoiceReasons(cv, noise_choice, &v);
  if (cov && cov->observable) GeometryReasons(r, *cov, &v);
  for (const VerdictReason& reason : v.reasons) v.rating = std::max(v.rating, reason.severity);
  // Most severe first, in the order found.
  std::stable_sort(v.reasons.begin(), v.reasons.end(),
                   [](const VerdictReason& a, const VerdictReason& b) { return a.severity > b.severity; });
  return v;
}

}  // namespace cellcal
