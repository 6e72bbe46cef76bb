// The stages of the joint bundle adjustment (see solve_stages.h) and the bookkeeping of the solve's state.
#include "solver/solve_stages.h"

#include <glog/logging.h>

#include <algorithm>
#include <cstdio>

#include "problems/errors.h"
#include "solver/conventions.h"
#include "solver/families/families.h"
#include "solver/gauge.h"
#include "solver/intrinsics_start.h"
#include "solver/learn_noise.h"
#include "solver/normal_equations.h"
#include "solver/problem_builder.h"
#include "solver/residual_structure.h"
#include "solver/result_statistics.h"
#include "solver/robust_start.h"

namespace cellcal {

namespace {

// What the (kept) data do not determine at the current values, in the words of the observability analysis
// (`when` prefixed); empty when they determine every frame. `keep`: where the normal equations built for it
// go (the answer's, which the covariance takes).
std::vector<std::string> Unobservable(SolveState* s,
                                      const std::string& when,
                                      std::shared_ptr<NormalEquations>* keep = nullptr) {
  const CellProblem& cp = s->problem;
  SolveOptions plain = s->options;
  plain.loss = SolveOptions::Loss::kNone;
  std::shared_ptr<NormalEquations> at;
  std::vector<bool> in_problem;
  // A variance step's at these very values, noise and kept points are the same equations.
  if (const auto& k = s->kept_normal; keep && k && s->options.loss == SolveOptions::Loss::kNone &&
                                      k->noise == s->noise && k->dropped == s->dropped &&
                                      k->values.SameValues(s->values)) {
    at = k->normal, in_problem = k->in_problem;
    at->Rebind(&s->values);
    VLOG(1) << "the answer's observability: the last variance step's normal equations";
  } else {
    BuiltProblem built = BuildProblem(cp, plain, s->noise, &s->values, s->dropped);
    at = std::make_shared<NormalEquations>(cp, &built, &s->values, plain.eigen_threshold, plain.threads);
    in_problem = built.in_problem;
  }
  s->kept_normal.reset();
  const NormalEquations& normal = *at;
  if (keep) *keep = at;
  std::vector<std::string> reasons;
  for (const std::string& u : normal.unobservable()) reasons.push_back(when.empty() ? u : when + ": " + u);
  // A frame whose every observation was dropped is not in the problem at all.
  for (int i = 0; i < cp.num_frames(); ++i)
    if (!in_problem[FrameId(i).index()] && !cp.frame(FrameId(i)).constant &&
        !s->subsample.Excludes(cp.frame(FrameId(i))))
      reasons.push_back((when.empty() ? "" : when + ": ") + cp.frame(FrameId(i)).name +
                        " is not determined: none of its observations is left");
  return reasons;
}

// The points beyond k sigma at `values`; while the noise is learned on a subset, those outside it too.
std::vector<char> OutliersAt(const SolveState& s, const ParameterTable& values) {
  std::vector<char> out = Outliers(s.problem, values, s.noise, s.options.outlier_sigma);
  for (size_t i = 0; i < out.size(); ++i) out[i] |= s.subsample.Excludes(static_cast<int>(i));
  return out;
}

}  // namespace

void CheckSolvable(SolveState* s) {
  if (const std::string e = s->options.Check(); !e.empty()) throw InputError("solve options: " + e);
  for (int c : s->options.refined_cameras)
    if (c >= s->problem.num_cameras())
      throw InputError("solve options: refined_cameras: no camera " + std::to_string(c) + " (the cell has " +
                       std::to_string(s->problem.num_cameras()) + ")");
  if (auto problems = GaugeProblems(s->problem); !problems.empty()) throw UnsolvableError(problems);
  if (s->options.check_conventions && !s->start) {
    std::vector<std::string> findings;
    Initialization init;
    ConventionCheckOptions check;
    check.init = s->InitOptionsOfSolve();
    for (const ConventionFinding& f : CheckConventions(s->problem, check, &init))
      findings.push_back("cell.yaml: " + f.field + ": " + f.message);
    if (!findings.empty()) throw InputErrors(findings);
    if (!init.poses.empty()) s->checked = std::move(init);
  }
  s->Mark("gauge and conventions");
}

namespace {

// The first poses: the automatic initialisation (from the intrinsics' start where they are refined), or
// the convention check's when it made the same one.
std::vector<Pose> InitialPoses(SolveState* s) {
  const CellProblem& cp = s->problem;
  std::shared_ptr<const CellProblem> started = s->problem_ptr;
  if (s->start_intrinsics != DeclaredIntrinsics(cp.cell())) {
    Dataset d = cp.dataset();
    for (int c = 0; c < cp.num_cameras(); ++c) d.cell.cameras[c].intrinsics = s->start_intrinsics[c];
    started = CellProblem::Make(std::move(d));
  }
  const bool same = started == s->problem_ptr;
  // Learning on a subset: the snapshots outside it are placed by the chain alone (their flange poses as the
  // robot reports them) where every frame of theirs has such a value; else every image is measured.
  bool chain = !s->subsample.excluded.empty();
  for (int i = 0; i < cp.num_frames() && chain; ++i)
    chain = !s->subsample.Excludes(cp.frame(FrameId(i))) || cp.frame(FrameId(i)).given.has_value();
  const std::vector<char> left_out = chain ? s->dropped : std::vector<char>(cp.num_observations(), 0);
  Initialization init =
      same && s->checked ? std::move(*s->checked) : Initialize(*started, left_out, s->InitOptionsOfSolve());
  s->Mark("initialization");
  // Measured with the declared intrinsics: reusable where those are the problem's.
  if (same) s->measured = std::move(init.measurements);
  if (!init.undetermined.empty()) throw UnsolvableError(init.undetermined);
  s->result.initialization_log.push_back(init.log);
  return init.Poses();
}

}  // namespace

void Start(SolveState* s) {
  const CellProblem& cp = s->problem;
  std::vector<Pose> poses;
  if (s->start) {
    if (static_cast<int>(s->start->size()) != cp.num_frames())
      throw InputError("solve: the start has " + std::to_string(s->start->size()) + " poses, the problem " +
                       std::to_string(cp.num_frames()) + " frames");
    poses = *s->start;
    s->result.initialization_log.push_back("started from the given values");
  }
  // Refined intrinsics start where the views put them, not where nominal values far off would.
  s->start_intrinsics = DeclaredIntrinsics(cp.cell());
  if (s->options.refine_intrinsics && !s->start) {
    s->start_intrinsics = IntrinsicsStart(cp, &s->result.initialization_log);
    for (int c = 0; c < cp.num_cameras(); ++c)
      if (!RefinesIntrinsics(cp, s->options, c)) s->start_intrinsics[c] = cp.cell().cameras[c].intrinsics;
  }
  if (!s->start) poses = InitialPoses(s);
  s->values = RegisterUnknowns(cp, s->options, poses, s->start_intrinsics);
  s->declared = NoiseModel::Declared(cp.cell());
  s->noise = s->declared;
  s->noise.obliquity = s->estimate;
  // Estimated, a static scene's persistent part is a variance component of its own, starting from the
  // declared split.
  if (s->estimate)
    for (CameraNoise& n : s->noise.cameras) n.static_persistent_px = n.image_px;
  // Repeated views of a static scene: their scatter is the per-frame part of the noise, the rest persists.
  MeasureFrameNoise(cp, s->dropped, &s->noise);
}

// The data must determine every frame, whatever else goes wrong later. Checked at the first values, and when
// they seem not to, again at the first solution before refusing (CheckFirstSolution): a rough first pose can
// put points behind their camera, where they have no gradient. The reasons are those found at the first
// values: a solve of an undetermined problem drifts along what is undetermined (a hand-eye translation to
// 1e16 m) and its analysis then names everything.
void CheckObservability(SolveState* s) {
  s->unobservable_at_start = Unobservable(s, "");
  s->Mark("observability");
}

namespace {

void CheckFirstSolution(SolveState* s) {
  if (s->unobservable_at_start.empty()) return;
  if (!s->usable() || !Unobservable(s, "").empty()) throw UnsolvableError(s->unobservable_at_start);
}

// With the noise learned: the pixels' own scatter, measured where the robot cannot force its errors into
// them, by a robust solve with the robot's prior looser than declared. (Held to a robot declared ten times
// too precise, the arm camera's pixels take up the robot's errors and look like 2 px noise; from there the
// robot's noise can no longer be estimated.)
void LooseRobustStart(SolveState* s) {
  NoiseModel loose = s->noise;
  loose.robot_covariance *= s->options.robust_start.loose_prior_factor;
  s->Solve(s->robust, loose, "robust, loose priors", "setup");
  if (s->usable() && SecondOpinionOnCameras(s, loose)) ++s->round;
  s->Mark("second opinion");
  if (s->usable() && ReplaceMisplacedCameras(s)) s->Solve(s->robust, loose, "robust, loose priors", "setup");
  if (s->usable()) RescaleRobustly(s);
  s->Mark("robust scales");
}

}  // namespace

// With outlier rejection: a first solve under a Cauchy loss (per point, in sigmas) that outliers cannot drag
// far; the points within k sigma of it are kept.
void RobustPass(SolveState* s) {
  if (!s->reject || s->options.loss != SolveOptions::Loss::kNone) return;
  if (s->estimate) LooseRobustStart(s);
  if (s->usable()) s->Solve(s->robust, s->noise, "robust", "setup");
  if (!s->estimate) {
    if (s->usable() && SecondOpinionOnCameras(s, s->noise)) ++s->round;
    s->Mark("second opinion");
  }
  if (s->usable()) s->dropped = OutliersAt(*s, s->values);
  CheckFirstSolution(s);  // on the points that fit it: a gross outlier's gradient means nothing
  s->Mark("outliers");
}

namespace {

// The next outlier set, true when it differs from the current one (and is taken). With the noise learned,
// every observation is tried again under the noise learned so far, from a robust solve over all of them: a
// good image dropped while the declared robot noise was too tight comes back once its snapshot may move as
// far as the robot really errs (its pixels alone, against a flange pose held by a wrong prior, would never
// fit again).
bool NextOutlierSet(SolveState* s) {
  const CellProblem& cp = s->problem;
  std::vector<char> next;
  if (s->estimate && s->options.loss == SolveOptions::Loss::kNone) {
    ParameterTable trial = s->values;
    const std::vector<char> every =
        s->subsample.excluded.empty() ? std::vector<char>(cp.num_observations(), 0) : s->subsample.excluded;
    const Round r = SolveOnce(cp, s->robust, s->noise, &trial, every, kTrialSolve);
    if (!r.summary.IsSolutionUsable()) return false;
    next = OutliersAt(*s, trial);
    if (next == s->dropped) return false;  // the plain solution on the same points stands
    s->values = std::move(trial);
  } else {
    next = OutliersAt(*s, s->values);
    if (next == s->dropped) return false;
  }
  s->dropped = std::move(next);
  return true;
}

}  // namespace

// Rounds that keep exactly the points within k sigma of the current estimate until the kept set stops
// changing, the noise re-estimated from the kept points in every round. The robot's noise is learned from
// above: started looser than declared, its residuals are free to show the robot's real errors and it has
// the redundancy to be estimated. Started from a declaration far too precise, the fit obeys it, the pixels
// take up the robot's errors, and the group keeps too little redundancy to ever be corrected.
void SettleNoiseAndOutliers(SolveState* s) {
  if (s->estimate)
    s->noise.robot_covariance = s->declared.robot_covariance * s->options.variance.robot_start_factor;
  for (int rejection = 0; s->usable(); ++rejection) {
    s->Solve(s->plain, s->noise, "plain", "setup");
    if (!s->usable()) break;
    if (rejection == 0) CheckFirstSolution(s);
    if (s->estimate) LearnNoise(s);
    if (!s->reject || rejection >= s->options.max_rejection_rounds) break;
    if (!NextOutlierSet(s)) break;
  }
  s->Mark("variance components, outliers");
}

namespace {

std::vector<CameraResidualStructure> MeasureStructure(const SolveState& s) {
  return MeasureResidualStructure(s.problem, s.values, s.values.Intrinsics(s.start_intrinsics), s.noise,
                                  s.dropped);
}

// The cameras to model next: every camera with tested views (kOn, at once), or the one whose shared error is
// the largest of those still significant (kAuto: one at a time, since a camera's shared error reaches the
// board poses and through them the other cameras' residuals, which it no longer does once modelled).
std::vector<CameraResidualStructure*> NextToModel(SolveOptions::ViewEffect mode,
                                                  std::vector<CameraResidualStructure>* structure) {
  std::vector<CameraResidualStructure*> out;
  for (CameraResidualStructure& c : *structure) {
    if (c.modelled) continue;
    if (mode == SolveOptions::ViewEffect::kOn) {
      out.push_back(&c);
    } else if (c.significant && (out.empty() || c.ratio > out.front()->ratio)) {
      out = {&c};
    }
  }
  return out;
}

}  // namespace

// Errors shared by the corners of a view, counted as independent per corner, make every sigma too small:
// where the residual structure shows them, the views get an effect of their own, its variance learned with
// the rest of the noise. A caller's own view_effects are taken as given. The result reports each modelled
// camera's structure as found before it was modelled, the others' at the end.
void ModelSharedErrors(SolveState* s) {
  const SolveOptions::ViewEffect mode = s->options.view_effect;
  if (!s->usable() || s->options.formulation == SolveOptions::Formulation::kReference) return;
  std::vector<CameraResidualStructure> structure = MeasureStructure(*s);
  s->Mark("residual structure");
  const bool learn = s->estimate && mode != SolveOptions::ViewEffect::kOff && s->options.view_effects.empty();
  std::vector<CameraResidualStructure> modelled;
  for (std::vector<CameraResidualStructure*> next; learn && s->usable();) {
    next = NextToModel(mode, &structure);
    if (next.empty()) break;
    std::vector<SolveOptions::ViewEffectCamera> effects = s->options.view_effects;
    for (CameraResidualStructure* c : next) {
      c->modelled = true;
      modelled.push_back(*c);
      // The fits' spread starts the groups (it holds the noise's share too; the variance components take
      // that out).
      effects.push_back(
          {c->camera, std::max(c->rotation_rms_rad, 1e-6), std::max(c->translation_rms_m, 1e-6)});
    }
    for (SolveOptions* o : {&s->options, &s->plain, &s->robust, &s->result.options})
      o->view_effects = effects;
    s->values = RegisterUnknowns(s->problem, s->options, s->values.Poses(), s->start_intrinsics, &s->values);
    s->Solve(s->plain, s->noise, "plain, view effects", "residual structure");
    if (s->usable()) LearnNoise(s);
    s->Mark("view effects");
    if (mode == SolveOptions::ViewEffect::kOn) break;
    structure = MeasureStructure(*s);
    for (const CameraResidualStructure& m : modelled)
      for (CameraResidualStructure& c : structure)
        if (c.camera == m.camera) c.modelled = true;
  }
  for (CameraResidualStructure& c : structure)
    for (const CameraResidualStructure& m : modelled)
      if (c.camera == m.camera) c = m;
  s->result.residual_structure = std::move(structure);
}

// A large cell's noise is learned on a subset of its snapshots (subsample.h); the rest stay out of the
// problem until FinishOnEverySnapshot, their poses where the chain puts them (the robot's flange poses), or
// where the initialisation of every image does.
void ChooseLearningSubset(SolveState* s) {
  if (s->options.formulation == SolveOptions::Formulation::kReference) return;
  s->subsample = ChooseSubsample(s->problem, s->options);
  if (!s->subsample.used()) return;
  for (size_t i = 0; i < s->dropped.size(); ++i) s->dropped[i] |= s->subsample.excluded[i];
  LearnedOn& on = s->result.learned_on.emplace();
  on.snapshots = s->subsample.snapshots, on.of_snapshots = s->problem.num_snapshots();
  on.observations = s->subsample.observations, on.of_observations = s->problem.num_observations();
  s->Mark("learning subset");
}

// Plain solves until the points within k sigma of the solution stop changing.
void RejectUntilStable(SolveState* s) {
  for (int rejection = 0; s->usable() && s->reject && rejection < s->options.max_rejection_rounds;
       ++rejection) {
    std::vector<char> next = OutliersAt(*s, s->values);
    if (next == s->dropped) break;
    s->dropped = std::move(next);
    s->Solve(s->plain, s->noise, "plain, every snapshot", "every snapshot");
  }
}

// Everything learned on the subset, the solve over every observation with the learned noise: a robust
// solve of the snapshots' poses (the new snapshots' start from the initialisation, and their outliers are not
// known yet), the points within k sigma kept, plain solves of everything until the kept set stops changing;
// then the groups the subset did not hold estimated again from there on every observation (their estimates'
// sigmas then those of all the data, and the per-snapshot frames, which trade the robot's noise against the
// pixels', where the whole pipeline puts them), and where that moved the answer, the kept set checked again.
// Where every group holds, the answer's observability takes that step's normal equations.
void FinishOnEverySnapshot(SolveState* s) {
  if (s->subsample.excluded.empty()) return;
  for (size_t i = 0; i < s->dropped.size(); ++i)
    if (s->subsample.excluded[i]) s->dropped[i] = 0;
  s->subsample.excluded.clear();
  if (!s->usable()) return;
  if (s->reject && s->options.loss == SolveOptions::Loss::kNone) {
    // The shared unknowns held where the subset put them (within a few of their final sigmas): only the
    // snapshots' own poses move, each on its own, which costs a fraction of a solve of everything.
    ParameterTable held = s->values;
    for (int i = 0; i < held.size(); ++i)
      if (held.block(i).snapshot < 0) held.SetConstant(i, true);
    s->Solve(s->robust, s->noise, "robust, the snapshots' poses", "every snapshot", &held);
    s->values.CopyValuesFrom(held);
    if (s->usable()) s->dropped = OutliersAt(*s, s->values);
  }
  if (s->usable()) s->Solve(s->plain, s->noise, "plain, every snapshot", "every snapshot");
  RejectUntilStable(s);
  if (s->usable() && s->estimate) {
    const int rounds = s->round;
    RefineNoise(s);
    if (s->round != rounds) RejectUntilStable(s);
  }
  s->Mark("every snapshot");
}

void Finish(SolveState* s) {
  const CellProblem& cp = s->problem;
  SolveResult& result = s->result;
  result.noise = s->noise;
  if (result.usable) {
    const long n = std::count(s->dropped.begin(), s->dropped.end(), 1);
    std::shared_ptr<NormalEquations> normal;
    const auto reasons = Unobservable(
        s, n == 0 ? "" : "after " + std::to_string(n) + " observations were dropped as outliers", &normal);
    if (!reasons.empty()) throw UnsolvableError(reasons);
    if (s->options.loss == SolveOptions::Loss::kNone) result.normal_equations = std::move(normal);
  }
  result.dropped = s->dropped;
  result.poses = s->values.Poses();
  result.intrinsics = s->values.Intrinsics(s->start_intrinsics);
  result.intrinsics_refined = s->options.refine_intrinsics;
  result.parameters = s->values;
  if (result.num_residuals > result.num_parameters)
    result.sigma0 = std::sqrt(2.0 * result.final_cost / (result.num_residuals - result.num_parameters));
  s->Mark("observability");
  DescribeSolution(cp, &result);
  // A result that lost most of its observations is not a calibration (docs/solver.md, the drop gate).
  if (result.usable && result.dropped_fraction > s->options.max_dropped_fraction) {
    char why[240];
    std::snprintf(why, sizeof(why),
                  "%.0f %% of the observations were dropped as outliers (more than %.0f %%): the declared "
                  "conventions, intrinsics or target layouts are likely wrong",
                  100.0 * result.dropped_fraction, 100.0 * s->options.max_dropped_fraction);
    throw NotUsableError(why);
  }
  s->Mark("statistics");
  result.seconds = s->Elapsed();
}

}  // namespace cellcal
