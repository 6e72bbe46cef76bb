// Implementation of the joint bundle adjustment (see bundle_adjustment.h): the rounds of solving and outlier
// rejection, and the statistics of the result.
#include "solver/bundle_adjustment.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <thread>

#include "problems/errors.h"
#include "problems/parallel.h"
#include "solver/conventions.h"
#include "solver/gauge.h"
#include "solver/initialize.h"
#include "solver/intrinsic_calibration.h"
#include "solver/normal_equations.h"
#include "solver/problem_builder.h"
#include "solver/variance_components.h"

namespace cellcal {
namespace {

// Pixel errors of this median size are no detector's noise.
constexpr double kMisplacedCameraPx = 20.0;
// A camera placed again from its views this far from the first solution gets a second robust solve from
// there.
constexpr double kSecondOpinionDeg = 5.0;
constexpr double kSecondOpinionM = 0.1;

// One line per solver iteration, to the options' progress callback.
class ProgressLine : public ceres::IterationCallback {
 public:
  ProgressLine(int round, const std::function<void(const std::string&)>& line) : round_(round), line_(line) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    char text[160];
    std::snprintf(text, sizeof(text), "round %d  iter %3d  cost %.6e  step %.3e  %.2f s", round_, s.iteration,
                  s.cost, s.step_norm, s.cumulative_time_in_seconds);
    line_(text);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  int round_;
  const std::function<void(const std::string&)>& line_;
};

struct Round {
  ceres::Solver::Summary summary;
  long residuals = 0, parameters = 0;
  std::string linear_solver;
  double build_seconds = 0, solve_seconds = 0;
};

double SecondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

Round SolveOnce(const CellProblem& cp,
                const SolveOptions& opt,
                const NoiseModel& noise,
                ParameterTable* values,
                const std::vector<char>& dropped,
                int round) {
  const auto build_start = std::chrono::steady_clock::now();
  BuiltProblem built = BuildProblem(cp, opt, noise, values, dropped, BuildPurpose::kSolve);
  const double build_seconds = SecondsSince(build_start);
  ceres::Problem& problem = *built.problem;
  ceres::Solver::Options so;
  const bool reference = opt.formulation == SolveOptions::Formulation::kReference;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads =
      opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  so.function_tolerance = opt.function_tolerance;
  so.parameter_tolerance = opt.parameter_tolerance;
  so.gradient_tolerance = opt.gradient_tolerance;
  so.minimizer_progress_to_stdout = false;
  so.logging_type = ceres::SILENT;
  // Eliminate the per-snapshot blocks (flange and board poses) by the Schur complement when they are
  // independent of each other.
  std::vector<double*> e_group;
  for (int i = 0; i < values->size(); ++i)
    if (built.in_problem[i] && values->block(i).snapshot >= 0) e_group.push_back(values->data(i));
  if (reference) {
    // Ceres' defaults (SPARSE_NORMAL_CHOLESKY with SuiteSparse, one thread) but the tolerances.
    so.num_threads = 1;
  } else if (!e_group.empty() && !built.shared_elimination) {
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    std::vector<double*> all;
    problem.GetParameterBlocks(&all);
    for (double* b : all) ordering->AddElementToGroup(b, 1);
    for (double* b : e_group) ordering->AddElementToGroup(b, 0);
    so.linear_solver_ordering = ordering;
    so.linear_solver_type = ceres::SPARSE_SCHUR;
  } else {
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  }
  ProgressLine progress(round, opt.progress_line);
  if (opt.progress && opt.progress_line) so.callbacks.push_back(&progress);
  Round r;
  r.build_seconds = build_seconds;
  const auto solve_start = std::chrono::steady_clock::now();
  ceres::Solve(so, &problem, &r.summary);
  r.solve_seconds = SecondsSince(solve_start);
  VLOG(2) << r.summary.FullReport();
  // The measurements' rows (a robust view's block holds a third, zero row per point for its model).
  for (const BlockRows& rows : built.rows) r.residuals += static_cast<long>(rows.group.size());
  std::vector<double*> all_blocks;
  problem.GetParameterBlocks(&all_blocks);
  for (double* b : all_blocks)
    if (!problem.IsParameterBlockConstant(b)) r.parameters += problem.ParameterBlockTangentSize(b);
  r.linear_solver = ceres::LinearSolverTypeToString(so.linear_solver_type);
  return r;
}

void Accumulate(ResidualStats* s, const Eigen::Vector2d& r) {
  s->points += 1;
  s->rms_px += r.squaredNorm();
}
void Finish(ResidualStats* s) { s->rms_px = s->points ? std::sqrt(s->rms_px / (2.0 * s->points)) : 0.0; }

// Statistics, dropped observations and robot corrections of the final values, labelled for output.
void Describe(const CellProblem& cp, SolveResult* r) {
  const Cell& cell = cp.cell();
  r->frames = cp.ToFrameSet(r->poses);
  const auto errors = ReprojectionErrors(cp, r->poses, r->intrinsics);
  for (int i = 0; i < cp.num_observations(); ++i) {
    const Observation& o = cp.observations()[i];
    const int id = cp.dataset().snapshots[o.snapshot].id;
    if (r->dropped[i]) {
      const double e = errors[i].norm();
      r->dropped_observations.push_back({id, cell.cameras[o.camera].name, cell.targets[o.target].name,
                                         o.point, std::isfinite(e) ? e : -1.0});
      continue;
    }
    Accumulate(&r->per_camera[cell.cameras[o.camera].name], errors[i]);
    Accumulate(&r->per_target[cell.targets[o.target].name], errors[i]);
    Accumulate(&r->per_snapshot[id], errors[i]);
    Accumulate(&r->overall, errors[i]);
  }
  for (auto& [k, s] : r->per_camera) Finish(&s);
  for (auto& [k, s] : r->per_target) Finish(&s);
  for (auto& [k, s] : r->per_snapshot) Finish(&s);
  Finish(&r->overall);
  for (int k = 0; k < cp.num_snapshots(); ++k) {
    const auto flange = cp.FlangeFrame(k);
    if (!flange) continue;
    const Vector6d e = LogPose(cp.frame(*flange).given->Inverse() * r->poses[flange->index()]);
    r->robot_corrections.push_back(
        {cp.dataset().snapshots[k].id, e.tail<3>().norm() * 1e3, RadToDeg(e.head<3>().norm())});
  }
}

}  // namespace

SolveResult SolveBundleAdjustment(const Dataset& dataset, const SolveOptions& options) {
  return SolveBundleAdjustment(CellProblem::Make(dataset), options);
}

namespace {

// The observations beyond k sigma of the current estimate (a point dropped early comes back if it fits
// later).
std::vector<char> Outliers(const CellProblem& cp,
                           const ParameterTable& values,
                           const NoiseModel& noise,
                           double k) {
  const std::vector<Pose> poses = values.Poses();
  const auto errors = ReprojectionErrors(cp, poses, values.Intrinsics(DeclaredIntrinsics(cp.cell())));
  std::vector<char> out(cp.num_observations(), 0);
  for (const TargetView& v : cp.views()) {
    // One detection of a static scene errs by its persistent and its per-frame part; a view of its own by
    // the camera's own-view noise, which can be far smaller (e.g. a moving target seen sharper).
    const CameraNoise& camera = noise.cameras[cp.images()[v.image].camera];
    const double w = ViewForeshortening(cp, v, poses, noise);
    const double sigma = std::sqrt(v.scene >= 0 ? camera.MeanVariance(1, w) : camera.ViewVariance(w));
    for (int i = v.first; i < v.end; ++i) {
      const double e = errors[i].norm();
      out[i] = !std::isfinite(e) || e / sigma > k;
    }
  }
  return out;
}

// Per camera, a robust scale of its pixel errors at a robust solution: sqrt(median |e|^2 / 1.386), the
// median of a chi-square with 2 degrees of freedom; 0 for a camera with fewer than 20 points.
std::vector<double> RobustScales(const CellProblem& cp,
                                 const ParameterTable& values,
                                 const std::vector<char>& dropped) {
  const auto errors =
      ReprojectionErrors(cp, values.Poses(), values.Intrinsics(DeclaredIntrinsics(cp.cell())));
  std::vector<std::vector<double>> squared(cp.num_cameras());
  for (int i = 0; i < cp.num_observations(); ++i)
    if (!dropped[i] && std::isfinite(errors[i].x()))
      squared[cp.observations()[i].camera].push_back(errors[i].squaredNorm());
  std::vector<double> out(cp.num_cameras(), 0.0);
  for (int c = 0; c < cp.num_cameras(); ++c) {
    std::vector<double>& v = squared[c];
    if (v.size() < 20) continue;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    out[c] = std::sqrt(v[v.size() / 2] / 1.386);
  }
  return out;
}

// A scatter no detector has: the solve put the camera in a wrong place (a first pose from too few votes,
// among outliers), not a noise to be learned.
bool Misplaced(double robust_px, double declared_px) {
  return robust_px > std::max(kMisplacedCameraPx, 10.0 * declared_px);
}

// Replaces every declared camera noise that the robust scale contradicts by more than 2x, so that a noise
// declared 10x too small does not make every point an outlier. A misplaced camera is left alone.
void RescaleRobustly(const CellProblem& cp,
                     const std::vector<double>& scales,
                     NoiseModel* noise,
                     std::vector<std::string>* log) {
  for (int c = 0; c < cp.num_cameras(); ++c) {
    const double robust = scales[c];
    CameraNoise& n = noise->cameras[c];
    if (robust == 0 || (robust > 0.5 * n.image_px && robust < 2.0 * n.image_px) ||
        Misplaced(robust, n.image_px))
      continue;
    log->push_back("camera/" + cp.cell().cameras[c].name + ": the pixels scatter " + std::to_string(robust) +
                   " px, not the " + std::to_string(n.image_px) +
                   " px assumed: restarted from the robust scale");
    // The static scenes' persistent part, a component of its own once estimated, scales with it.
    if (n.static_persistent_px) *n.static_persistent_px *= std::max(robust, n.frame_px) / n.image_px;
    n.image_px = std::max(robust, n.frame_px);
    VLOG(1) << log->back();
  }
}

// Places again, from every view at the current values of everything else, each camera whose pixels a
// robust solution could not explain; true when one moved.
bool ReplaceMisplacedCameras(const CellProblem& cp,
                             const std::vector<double>& scales,
                             const NoiseModel& noise,
                             ParameterTable* values,
                             std::vector<std::string>* log) {
  const std::vector<Pose> poses = values->Poses();
  std::vector<std::optional<Pose>> given(poses.begin(), poses.end());
  std::vector<int> misplaced;
  for (int c = 0; c < cp.num_cameras(); ++c) {
    const FrameId f = cp.CameraFrame(c);
    if (scales[c] == 0 || cp.frame(f).constant || !Misplaced(scales[c], noise.cameras[c].image_px)) continue;
    given[f.index()].reset();
    misplaced.push_back(c);
  }
  if (misplaced.empty()) return false;
  const InitOptions init_options;
  const Initialization init = InitializeFrom(cp, MeasureImages(cp, {}, init_options), given, init_options);
  bool moved = false;
  for (int c : misplaced) {
    const FrameId f = cp.CameraFrame(c);
    if (!init.poses[f.index()]) continue;
    const PoseBlock block = ToBlock(*init.poses[f.index()]);
    std::copy(block.begin(), block.end(), values->pose(f));
    log->push_back("camera/" + cp.cell().cameras[c].name + ": its pixels scattered " +
                   std::to_string(scales[c]) + " px at the first solution: placed again from all its views");
    moved = true;
  }
  return moved;
}

// A second opinion on each free camera after the first robust solve: placed again, with the boards it sees,
// from the views at the current values of everything else (by the consensus of their pixels). Where that
// puts it elsewhere, the robust solve is run again from there and kept when its cost is lower: under heavy
// noise, a first pose from a few ambiguous planar views can lead the solve into a wrong minimum that fits
// every pixel only a little worse. True when a solution was replaced.
bool SecondOpinionOnCameras(const CellProblem& cp,
                            const SolveOptions& robust,
                            const NoiseModel& noise,
                            const std::vector<char>& dropped,
                            const std::vector<PnpMeasurement>& initial,
                            int round,
                            double* cost,
                            ParameterTable* values,
                            std::vector<std::string>* log) {
  const InitOptions init_options;
  // The images' PnP of the initialisation when it measured these observations, else measured again.
  const bool none_dropped = std::find(dropped.begin(), dropped.end(), 1) == dropped.end();
  const std::vector<PnpMeasurement> ms =
      none_dropped && !initial.empty() ? initial : MeasureImages(cp, dropped, init_options);
  bool replaced = false;
  for (int pass = 0; pass < 2; ++pass) {
    bool improved = false;
    for (int c = 0; c < cp.num_cameras(); ++c) {
      const FrameId camera = cp.CameraFrame(c);
      if (cp.frame(camera).constant) continue;
      const std::vector<Pose> poses = values->Poses();
      std::vector<std::optional<Pose>> given(poses.begin(), poses.end());
      std::vector<FrameId> again = {camera};
      for (const PnpMeasurement& m : ms)
        if (m.camera == c && !m.group_mount.IsWorld() && cp.frame(m.group_mount).kind == FrameKind::kBoard &&
            !cp.frame(m.group_mount).constant)
          again.push_back(m.group_mount);
      for (FrameId f : again) given[f.index()].reset();
      const Initialization init = InitializeFrom(cp, ms, given, init_options);
      if (!init.undetermined.empty() || !init.poses[camera.index()]) continue;
      const Pose& now = poses[camera.index()];
      const Pose& other = *init.poses[camera.index()];
      if (RotationAngle(now.rotation.conjugate() * other.rotation) < DegToRad(kSecondOpinionDeg) &&
          (now.translation - other.translation).norm() < kSecondOpinionM)
        continue;
      VLOG(1) << "second opinion: camera/" << cp.cell().cameras[c].name << " placed again "
              << RadToDeg(RotationAngle(now.rotation.conjugate() * other.rotation)) << " deg, "
              << (now.translation - other.translation).norm() << " m away: solving from there";
      ParameterTable trial = *values;
      for (FrameId f : again) {
        const PoseBlock block = ToBlock(*init.poses[f.index()]);
        std::copy(block.begin(), block.end(), trial.pose(f));
      }
      const Round r = SolveOnce(cp, robust, noise, &trial, dropped, round);
      if (!r.summary.IsSolutionUsable() || !(r.summary.final_cost < *cost * (1 - 1e-6))) continue;
      log->push_back("camera/" + cp.cell().cameras[c].name +
                     ": placed again from its views at the first solution, the solve found a lower cost (" +
                     std::to_string(r.summary.final_cost) + " < " + std::to_string(*cost) + "): kept");
      VLOG(1) << log->back();
      *values = std::move(trial);
      *cost = r.summary.final_cost;
      improved = replaced = true;
    }
    if (!improved) break;
  }
  return replaced;
}

// Every image and every snapshot all of whose points were dropped.
void DescribeDrops(const CellProblem& cp, SolveResult* r) {
  std::vector<long> kept_per_snapshot(cp.num_snapshots(), 0), seen_per_snapshot(cp.num_snapshots(), 0);
  long total = 0;
  for (const Image& image : cp.images()) {
    long kept = 0;
    for (int i = image.first; i < image.end; ++i) kept += !r->dropped[i];
    kept_per_snapshot[image.snapshot] += kept;
    seen_per_snapshot[image.snapshot] += image.end - image.first;
    if (kept == 0)
      r->dropped_images.emplace_back(cp.dataset().snapshots[image.snapshot].id,
                                     cp.cell().cameras[image.camera].name);
  }
  for (int k = 0; k < cp.num_snapshots(); ++k) {
    if (seen_per_snapshot[k] > 0 && kept_per_snapshot[k] == 0)
      r->dropped_snapshots.push_back(cp.dataset().snapshots[k].id);
    total += seen_per_snapshot[k] - kept_per_snapshot[k];
  }
  r->dropped_fraction = cp.num_observations() ? static_cast<double>(total) / cp.num_observations() : 0.0;
}

// What the (kept) data do not determine at these values, in the words of the observability analysis; empty
// when they determine every frame.
std::vector<std::string> Unobservable(const CellProblem& cp,
                                      const SolveOptions& opt,
                                      const NoiseModel& noise,
                                      ParameterTable* values,
                                      const std::vector<char>& dropped,
                                      const std::string& when) {
  SolveOptions plain = opt;
  plain.loss = SolveOptions::Loss::kNone;
  BuiltProblem built = BuildProblem(cp, plain, noise, values, dropped);
  const NormalEquations normal(cp, &built, values, opt.eigen_threshold, opt.threads);
  std::vector<std::string> reasons;
  for (const std::string& u : normal.unobservable()) reasons.push_back(when.empty() ? u : when + ": " + u);
  // A frame whose every observation was dropped is not in the problem at all.
  for (int i = 0; i < cp.num_frames(); ++i)
    if (!built.FrameInProblem(FrameId(i)) && !cp.frame(FrameId(i)).constant)
      reasons.push_back((when.empty() ? "" : when + ": ") + cp.frame(FrameId(i)).name +
                        " is not determined: none of its observations is left");
  return reasons;
}

}  // namespace

SolveResult SolveBundleAdjustment(std::shared_ptr<const CellProblem> problem,
                                  const SolveOptions& opt,
                                  const std::vector<Pose>* start) {
  const auto start_time = std::chrono::steady_clock::now();
  if (const std::string e = opt.Check(); !e.empty()) throw InputError("solve options: " + e);
  const CellProblem& cp = *problem;
  if (auto problems = GaugeProblems(cp); !problems.empty()) throw UnsolvableError(problems);
  std::optional<Initialization> checked;  // the declared reading's, when the convention check made it
  if (opt.check_conventions && !start) {
    std::vector<std::string> findings;
    Initialization init;
    for (const ConventionFinding& f : CheckConventions(cp, {}, &init))
      findings.push_back("cell.yaml: " + f.field + ": " + f.message);
    if (!findings.empty()) throw InputErrors(findings);
    if (!init.poses.empty()) checked = std::move(init);
  }
  std::vector<char> dropped(cp.num_observations(), 0);
  SolveResult result;
  result.problem = problem;
  // Time since the last mark, under a name; a round's build and solve under their own, the time before it
  // (checks, second opinions, variance components) under `before`.
  auto last_mark = start_time;
  auto mark = [&](const std::string& name) {
    result.phase_seconds.emplace_back(name, SecondsSince(last_mark));
    last_mark = std::chrono::steady_clock::now();
  };
  mark("gauge and conventions");
  result.options = opt;
  std::vector<Pose> poses;
  std::vector<PnpMeasurement> measured;  // the initialisation's PnP of the images
  if (start) {
    if (static_cast<int>(start->size()) != cp.num_frames())
      throw InputError("solve: the start has " + std::to_string(start->size()) + " poses, the problem " +
                       std::to_string(cp.num_frames()) + " frames");
    poses = *start;
    result.initialization_log.push_back("started from the given values");
  }
  // Refined intrinsics start where the views put them, not where nominal values far off would.
  std::vector<CameraIntrinsics> start_intrinsics = DeclaredIntrinsics(cp.cell());
  if (opt.refine_intrinsics && !start) start_intrinsics = IntrinsicsStart(cp, &result.initialization_log);
  if (!start) {
    std::shared_ptr<const CellProblem> started = problem;
    if (start_intrinsics != DeclaredIntrinsics(cp.cell())) {
      Dataset d = cp.dataset();
      for (int c = 0; c < cp.num_cameras(); ++c) d.cell.cameras[c].intrinsics = start_intrinsics[c];
      started = CellProblem::Make(std::move(d));
    }
    Initialization init = started == problem && checked ? std::move(*checked) : Initialize(*started, dropped);
    mark("initialization");
    // Measured with the declared intrinsics: reusable where those are the problem's.
    if (started == problem) measured = std::move(init.measurements);
    if (!init.undetermined.empty()) throw UnsolvableError(init.undetermined);
    poses = init.Poses();
    result.initialization_log.push_back(init.log);
  }
  ParameterTable values = RegisterUnknowns(cp, opt, poses, start_intrinsics);
  const bool estimate = opt.noise == SolveOptions::Noise::kEstimate;
  const NoiseModel declared = NoiseModel::Declared(cp.cell());
  NoiseModel noise = declared;
  noise.obliquity = estimate;
  // Estimated, a static scene's persistent part is a variance component of its own, starting from the
  // declared split.
  if (estimate)
    for (CameraNoise& n : noise.cameras) n.static_persistent_px = n.image_px;
  // Repeated views of a static scene: their scatter is the per-frame part of the noise, the rest persists.
  MeasureFrameNoise(cp, dropped, &noise);
  // The data must determine every frame, whatever else goes wrong later. Checked at the first values, and
  // when they seem not to, again at the first solution before refusing: a rough first pose can put points
  // behind their camera, where they have no gradient.
  // The reasons are those found at the first values: a solve of an undetermined problem drifts along what is
  // undetermined (a hand-eye translation to 1e16 m) and its analysis then names everything.
  const std::vector<std::string> unobservable_at_start = Unobservable(cp, opt, noise, &values, dropped, "");
  mark("observability");
  auto check_first_solution = [&]() {
    if (unobservable_at_start.empty()) return;
    if (!result.usable || !Unobservable(cp, opt, noise, &values, dropped, "").empty())
      throw UnsolvableError(unobservable_at_start);
  };
  SolveOptions plain = opt;
  const bool reject = opt.outlier_sigma > 0;
  auto record = [&](const Round& r, int round, const char* kind, const char* before) {
    const double other = SecondsSince(last_mark) - r.build_seconds - r.solve_seconds;
    if (other > 1e-3) result.phase_seconds.emplace_back(before, other);
    const std::string name = "round " + std::to_string(round) + " (" + kind + ")";
    result.phase_seconds.emplace_back(name + " build", r.build_seconds);
    result.phase_seconds.emplace_back(name + " solve", r.solve_seconds);
    last_mark = std::chrono::steady_clock::now();
    if (round == 0) result.initial_cost = r.summary.initial_cost;
    result.final_cost = r.summary.final_cost;
    result.iterations += static_cast<int>(r.summary.iterations.size());
    result.termination = r.summary.message;
    result.usable = r.summary.IsSolutionUsable();
    result.num_residuals = r.residuals;
    result.num_parameters = r.parameters;
    result.linear_solver = r.linear_solver;
    result.rounds = round + 1;
  };
  int round = 0;
  result.usable = true;  // until a solve says otherwise
  // With outlier rejection: a first solve under a Cauchy loss (scale 2 sigma per point) that outliers cannot
  // drag far; then rounds that keep exactly the points within k sigma of the current estimate until the kept
  // set stops changing, the noise re-estimated from the kept points in every round.
  SolveOptions robust = opt;
  robust.loss = SolveOptions::Loss::kCauchy;
  robust.loss_scale = 2.0;
  robust.loss_scale_unit = SolveOptions::LossScaleUnit::kSigmas;
  // It only has to find which points fit; the plain rounds after it converge tightly.
  robust.function_tolerance = std::max(opt.function_tolerance, 1e-6);
  robust.parameter_tolerance = std::max(opt.parameter_tolerance, 1e-6);
  if (reject && opt.loss == SolveOptions::Loss::kNone) {
    if (estimate) {
      // The pixels' own scatter, measured where the robot and the CAD cannot force their errors into them: a
      // robust solve with those priors ten times looser than declared. (Held to a robot declared ten times
      // too precise, the arm camera's pixels take up the robot's errors and look like 2 px noise; from there
      // the robot's noise can no longer be estimated.)
      NoiseModel loose = noise;
      loose.robot_covariance *= 100.0;
      record(SolveOnce(cp, robust, loose, &values, dropped, round++), 0, "robust, loose priors", "setup");
      if (result.usable && SecondOpinionOnCameras(cp, robust, loose, dropped, measured, round,
                                                  &result.final_cost, &values, &result.initialization_log))
        ++round;
      mark("second opinion");
      if (result.usable && ReplaceMisplacedCameras(cp, RobustScales(cp, values, dropped), noise, &values,
                                                   &result.initialization_log)) {
        record(SolveOnce(cp, robust, loose, &values, dropped, round), round, "robust, loose priors", "setup");
        ++round;
      }
      if (result.usable)
        RescaleRobustly(cp, RobustScales(cp, values, dropped), &noise, &result.initialization_log);
      mark("robust scales");
    }
    if (result.usable) {
      record(SolveOnce(cp, robust, noise, &values, dropped, round), round, "robust", "setup");
      ++round;
    }
    if (result.usable && !estimate &&
        SecondOpinionOnCameras(cp, robust, noise, dropped, measured, round, &result.final_cost, &values,
                               &result.initialization_log))
      ++round;
    if (!estimate) mark("second opinion");
    if (result.usable) dropped = Outliers(cp, values, noise, opt.outlier_sigma);
    check_first_solution();  // on the points that fit it: a gross outlier's gradient means nothing
    mark("outliers");
  }
  // The robot's noise is learned from above: started ten times looser than declared, its residuals are
  // free to show the robot's real errors and it has the redundancy to be estimated. Started from a
  // declaration far too precise, the fit obeys it, the pixels take up the robot's errors, and the group keeps
  // too little redundancy to ever be corrected.
  if (estimate) noise.robot_covariance = declared.robot_covariance * 100.0;
  for (int rejection = 0; result.usable; ++rejection) {
    record(SolveOnce(cp, plain, noise, &values, dropped, round), round, "plain", "setup");
    ++round;
    if (!result.usable) break;
    if (rejection == 0) check_first_solution();
    if (estimate) {
      MeasureFrameNoise(cp, dropped, &noise);
      // Every group estimated until the estimates settle; then the groups whose declared value the data
      // confirm go back to it, and the others are estimated again with those held, until no more is
      // confirmed (the held set only grows). A held group reports what the data said of it when free.
      std::vector<char> held(RegisterNoiseGroups(cp, plain).size(), 0);
      std::map<int, NoiseGroupEstimate> when_free;
      for (bool more = true; more && result.usable;) {
        for (int it = 0; it < 20 && result.usable; ++it) {
          // The analysis problem and its normal equations are freed before the solve builds its own.
          auto built = std::make_unique<BuiltProblem>(BuildProblem(cp, plain, noise, &values, dropped));
          auto normal_equations =
              std::make_unique<NormalEquations>(cp, built.get(), &values, opt.eigen_threshold, opt.threads);
          const NormalEquations& normal = *normal_equations;
          if (!normal.observable()) break;  // refused below, with the reason
          double change = 0, change_in_sigmas = 0;
          const std::vector<NoiseGroupEstimate> previous = result.noise_estimates;
          const NoiseModel before = noise;
          VarianceStep step =
              EstimateVarianceComponents(*built, normal, declared, opt.variance, {held, false}, &noise);
          change = step.max_change, change_in_sigmas = step.max_change_in_sigmas;
          result.noise_estimates = std::move(step.estimates);
          // Settled: the step is a tenth of the estimates' own uncertainty, or 1 % of the variance.
          const bool settled = it > 0 && (change < 0.01 || change_in_sigmas < 0.1);
          // The last step's estimates carry their sigmas from the Helmert matrix (the same step again).
          if (settled || it == 19) {
            noise = before;
            result.noise_estimates =
                EstimateVarianceComponents(*built, normal, declared, opt.variance, {held, true}, &noise)
                    .estimates;
          }
          // A group whose estimate heads for zero (the likelihood's maximum on its boundary: the data cannot
          // tell its noise from the others') loses its redundancy on the way; it keeps its declared value
          // from then on, and reports its last estimate, instead of restarting from the declared value and
          // falling again step after step.
          bool collapsed = false;
          if (it > 0)
            for (const NoiseGroupEstimate& g : result.noise_estimates) {
              const int index = g.group;
              if (held[index] || g.estimable) continue;
              for (const NoiseGroupEstimate& p : previous)
                if (p.kind == g.kind && p.camera == g.camera && p.estimable && p.used < p.declared) {
                  held[index] = 1, when_free[index] = p, collapsed = true;
                  VLOG(1) << "variance step " << result.variance_iterations + 1 << " " << g.name
                          << " lost its redundancy on the way down: held at its declared value";
                }
            }
          ++result.variance_iterations;
          if (VLOG_IS_ON(1))
            for (const NoiseGroupEstimate& g : result.noise_estimates)
              VLOG(1) << "variance step " << result.variance_iterations << " " << g.name << ": estimated "
                      << g.estimated << " used " << g.used << " redundancy " << g.redundancy
                      << (held[g.group] ? " (held)" : "");
          if (settled && !collapsed) break;
          normal_equations.reset();
          built.reset();
          record(SolveOnce(cp, plain, noise, &values, dropped, round), round, "plain", "variance components");
          ++round;
          // Every group held at its declared value: that solve is the answer, nothing is left to estimate.
          if (std::all_of(result.noise_estimates.begin(), result.noise_estimates.end(),
                          [&](const NoiseGroupEstimate& g) { return held[g.group] != 0; }))
            break;
        }
        more = false;
        for (const NoiseGroupEstimate& g : result.noise_estimates) {
          const int index = g.group;
          if (held[index] || !ConfirmsDeclared(g)) continue;
          held[index] = 1, when_free[index] = g, more = true;
        }
      }
      for (NoiseGroupEstimate& g : result.noise_estimates) {
        const auto f = when_free.find(g.group);
        if (f == when_free.end()) continue;
        g.estimated = f->second.estimated, g.estimated_sigma = f->second.estimated_sigma;
        g.redundancy = f->second.redundancy;
      }
    }
    if (!reject || rejection >= opt.max_rejection_rounds) break;
    std::vector<char> next;
    if (estimate && opt.loss == SolveOptions::Loss::kNone) {
      // Every observation is tried again under the noise learned so far, from a robust solve over all of
      // them: a good image dropped while the declared robot noise was too tight comes back once its
      // snapshot may move as far as the robot really errs (its pixels alone, against a flange pose held by a
      // wrong prior, would never fit again).
      ParameterTable trial = values;
      const Round r =
          SolveOnce(cp, robust, noise, &trial, std::vector<char>(cp.num_observations(), 0), round);
      if (!r.summary.IsSolutionUsable()) break;
      next = Outliers(cp, trial, noise, opt.outlier_sigma);
      if (next == dropped) break;  // the plain solution on the same points stands
      values = trial;
    } else {
      next = Outliers(cp, values, noise, opt.outlier_sigma);
      if (next == dropped) break;
    }
    dropped = next;
  }
  mark("variance components, outliers");
  result.noise = noise;
  if (result.usable) {
    const long n = std::count(dropped.begin(), dropped.end(), 1);
    const auto reasons =
        Unobservable(cp, opt, noise, &values, dropped,
                     n == 0 ? "" : "after " + std::to_string(n) + " observations were dropped as outliers");
    if (!reasons.empty()) throw UnsolvableError(reasons);
  }
  result.dropped = dropped;
  result.poses = values.Poses();
  result.intrinsics = values.Intrinsics(start_intrinsics);
  result.intrinsics_refined = opt.refine_intrinsics;
  result.parameters = std::move(values);
  if (result.num_residuals > result.num_parameters)
    result.sigma0 = std::sqrt(2.0 * result.final_cost / (result.num_residuals - result.num_parameters));
  mark("observability");
  Describe(cp, &result);
  DescribeDrops(cp, &result);
  // A result that lost most of its observations is not a calibration (docs/solver.md, the drop gate).
  if (result.usable && result.dropped_fraction > 0.3) {
    char why[200];
    std::snprintf(
        why, sizeof(why),
        "%.0f %% of the observations were dropped as outliers (more than 30 %%): the declared conventions, "
        "intrinsics or target layouts are likely wrong",
        100.0 * result.dropped_fraction);
    throw NotUsableError(why);
  }
  mark("statistics");
  result.seconds = SecondsSince(start_time);
  return result;
}

SolveResult RefitWithout(const SolveResult& full, const std::vector<char>& dropped) {
  const CellProblem& cp = *full.problem;
  SolveResult r;
  r.problem = full.problem;
  r.options = full.options;
  r.noise = full.noise;
  r.noise_estimates = full.noise_estimates;
  r.dropped = dropped;
  r.intrinsics_refined = full.intrinsics_refined;
  ParameterTable values = RegisterUnknowns(cp, full.options, full.poses, full.intrinsics, &full.parameters);
  SolveOptions plain = full.options;
  plain.loss = SolveOptions::Loss::kNone;
  plain.progress = false;
  const Round round = SolveOnce(cp, plain, full.noise, &values, dropped, 0);
  r.usable = round.summary.IsSolutionUsable();
  r.termination = round.summary.message;
  r.initial_cost = round.summary.initial_cost;
  r.final_cost = round.summary.final_cost;
  r.iterations = static_cast<int>(round.summary.iterations.size());
  r.rounds = 1;
  r.num_residuals = round.residuals;
  r.num_parameters = round.parameters;
  r.linear_solver = round.linear_solver;
  if (r.num_residuals > r.num_parameters)
    r.sigma0 = std::sqrt(2.0 * r.final_cost / (r.num_residuals - r.num_parameters));
  r.poses = values.Poses();
  r.intrinsics = values.Intrinsics(full.intrinsics);
  r.parameters = std::move(values);
  return r;
}

}  // namespace cellcal
