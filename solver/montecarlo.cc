// Implementation of the Monte Carlo study (see montecarlo.h).
#include "solver/montecarlo.h"

#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "problems/errors.h"
#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"
#include "solver/families/families.h"
#include "solver/problem_builder.h"
#include "solver/solve_cell.h"

namespace cellcal {
namespace {

struct Accumulator {
  long n = 0;
  double dof = 0;
  double nees = 0, err_t2 = 0, err_r2 = 0, pred_t2 = 0, pred_r2 = 0, crlb_t2 = 0, crlb_r2 = 0;
  std::vector<double> err_t, err_r;  // norms, for medians
};

struct ParameterAccumulator {
  bool length = false;
  long n = 0;
  double err2 = 0, pred2 = 0, crlb2 = 0;
};

struct ToolAccumulator {
  long n = 0;
  double before_t2 = 0, after_t2 = 0, before_r2 = 0, after_r2 = 0;
};

struct BaselineAccumulator {
  std::vector<double> err_t, err_r;
};

struct TrialResult {
  bool ok = false;
  long observations = 0, dropped = 0;
  std::vector<NoiseGroupEstimate> noise;
  bool baseline_ok = true;
  std::map<std::string, Accumulator> kinds;
  std::map<std::string, BaselineAccumulator> baseline;
  std::optional<Rating> rating;  // with MonteCarloOptions::verdicts
  std::map<std::string, ParameterAccumulator> parameters;
  ToolAccumulator tool;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The replica's problem as observed, with the declared noise the options give; null when it cannot be made.
std::shared_ptr<const CellProblem> TrialProblem(const MonteCarloOptions& opt,
                                                const Simulation& sim,
                                                uint64_t seed) {
  try {
    Dataset d = opt.observe ? opt.observe(sim, seed) : sim.dataset;
    for (Camera& c : d.cell.cameras)
      if (opt.declared_pixel_noise_px) c.pixel_noise_px = *opt.declared_pixel_noise_px;
    if (opt.declared_robot_noise_mm) d.cell.robot.noise_translation_m = *opt.declared_robot_noise_mm * 1e-3;
    if (opt.declared_robot_noise_deg)
      d.cell.robot.noise_rotation_rad = DegToRad(*opt.declared_robot_noise_deg);
    return CellProblem::Make(std::move(d));
  } catch (const std::exception&) {
    return nullptr;
  }
}

SolveOptions TrialSolveOptions(const MonteCarloOptions& opt) {
  SolveOptions sopt;
  sopt.threads = 1;
  sopt.noise = opt.noise;
  sopt.check_conventions = false;  // simulated in memory: the conventions are right by construction
  sopt.refine_intrinsics = opt.refine_intrinsics;
  sopt.kinematics_stages = opt.kinematics_stages;
  return sopt;
}

// Each static pose's NEES, error, predicted and bounded variance, by frame kind.
void AddPoses(const CovarianceReport& cov,
              const CovarianceReport& crlb,
              const std::vector<Pose>& truth,
              const SolveResult& r,
              std::map<std::string, Accumulator>* kinds) {
  for (const BlockCovariance& b : cov.blocks) {
    const BlockCovariance* bound = crlb.Find(b.frame);
    const auto nees = Nees(TangentError(truth[b.frame.index()], r.poses[b.frame.index()]), b.covariance);
    if (!bound || !nees) continue;
    const Vector6d e = TangentError(truth[b.frame.index()], r.poses[b.frame.index()]);
    Accumulator& a = (*kinds)[FrameKindName(b.kind)];
    a.n += 1;
    a.dof += 6;
    a.nees += *nees;
    a.err_r2 += e.head<3>().squaredNorm();
    a.err_t2 += e.tail<3>().squaredNorm();
    a.pred_r2 += b.covariance.diagonal().head<3>().sum();
    a.pred_t2 += b.covariance.diagonal().tail<3>().sum();
    a.crlb_r2 += bound->covariance.diagonal().head<3>().sum();
    a.crlb_t2 += bound->covariance.diagonal().tail<3>().sum();
    a.err_t.push_back(e.tail<3>().norm());
    a.err_r.push_back(e.head<3>().norm());
  }
}

// The simulated arm's true DH corrections (true minus declared), where the replica has a kinematic model.
std::optional<std::vector<double>> TrueCorrections(const Simulation& sim, const CellProblem& problem) {
  if (!sim.true_kinematics || !problem.cell().robot.kinematics) return std::nullopt;
  std::vector<double> delta = sim.true_kinematics->DhParameters();
  const std::vector<double> nominal = problem.cell().robot.kinematics->DhParameters();
  for (size_t i = 0; i < delta.size(); ++i) delta[i] -= nominal[i];
  return delta;
}

// The estimated DH corrections against the truth: their NEES over the estimated ones (kind "kinematics",
// lengths as translations, angles as rotations) and each one's error, predicted and bounded variance.
void AddKinematics(const CovarianceReport& cov,
                   const CovarianceReport& crlb,
                   const SolveResult& r,
                   const std::vector<double>& truth,
                   TrialResult* out) {
  const ParameterCovariance* c = cov.Find(kKinematicsKind, 0);
  const ParameterCovariance* bound = crlb.Find(kKinematicsKind, 0);
  const auto block = r.parameters.Find(kKinematicsKind, 0);
  if (!c || !bound || !block) return;
  const KinematicModel& model = *r.problem->cell().robot.kinematics;
  std::vector<int> free;
  for (int i = 0; i < c->covariance.rows(); ++i)
    if (c->covariance(i, i) > 0 && bound->covariance(i, i) > 0) free.push_back(i);
  if (free.empty()) return;
  const int n = static_cast<int>(free.size());
  Eigen::VectorXd e(n);
  Eigen::MatrixXd k(n, n);
  Accumulator& a = out->kinds["kinematics"];
  double t2 = 0, r2 = 0;
  for (int i = 0; i < n; ++i) {
    const int p = free[i];
    e[i] = r.parameters.data(*block)[p] - truth[p];
    for (int j = 0; j < n; ++j) k(i, j) = c->covariance(p, free[j]);
    const bool length = IsDhLength(p % kDhParametersPerJoint);
    (length ? t2 : r2) += e[i] * e[i];
    (length ? a.pred_t2 : a.pred_r2) += c->covariance(p, p);
    (length ? a.crlb_t2 : a.crlb_r2) += bound->covariance(p, p);
    ParameterAccumulator& pa = out->parameters[model.ParameterName(p)];
    pa.length = length, ++pa.n;
    pa.err2 += e[i] * e[i], pa.pred2 += c->covariance(p, p), pa.crlb2 += bound->covariance(p, p);
  }
  a.n += 1;
  a.dof += n;
  a.nees += e.dot(k.ldlt().solve(e));
  a.err_t2 += t2, a.err_r2 += r2;
  a.err_t.push_back(std::sqrt(t2)), a.err_r.push_back(std::sqrt(r2));
}

// The declared and the calibrated model at the tool point of every held-out pose, against the true arm.
void AddToolPoint(const Simulation& sim, const SolveResult& r, ToolAccumulator* tool) {
  const std::optional<KinematicModel> calibrated = CalibratedKinematics(*r.problem, r.parameters);
  if (!calibrated || !sim.true_kinematics) return;
  const KinematicModel& nominal = *r.problem->cell().robot.kinematics;
  const Pose tip(Eigen::Quaterniond::Identity(), sim.tool_point_in_flange);
  for (const std::vector<double>& q : sim.held_out_joint_angles) {
    const Pose truth = ForwardKinematics(*sim.true_kinematics, q) * tip;
    const Vector6d before = TangentError(truth, ForwardKinematics(nominal, q) * tip),
                   after = TangentError(truth, ForwardKinematics(*calibrated, q) * tip);
    ++tool->n;
    tool->before_t2 += before.tail<3>().squaredNorm(), tool->after_t2 += after.tail<3>().squaredNorm();
    tool->before_r2 += before.head<3>().squaredNorm(), tool->after_r2 += after.head<3>().squaredNorm();
  }
}

// A camera's intrinsics NEES over the entries the solve moved (held ones have zero variance), with its
// degrees of freedom; none when no entry moved.
std::optional<std::pair<double, int>> IntrinsicsNees(const Matrix18d& k,
                                                     const CameraIntrinsics& estimate,
                                                     const CameraIntrinsics& truth) {
  const IntrinsicsBlock estimated = ToIntrinsicsBlock(estimate), truth_block = ToIntrinsicsBlock(truth);
  Eigen::Matrix<double, 18, 1> e;
  for (int i = 0; i < 18; ++i) e[i] = estimated[i] - truth_block[i];
  std::vector<int> free;
  for (int i = 0; i < 18; ++i)
    if (k(i, i) > 0) free.push_back(i);
  if (free.empty()) return std::nullopt;
  Eigen::MatrixXd kf(free.size(), free.size());
  Eigen::VectorXd ef(free.size());
  for (size_t i = 0; i < free.size(); ++i) {
    ef[i] = e[free[i]];
    for (size_t j = 0; j < free.size(); ++j) kf(i, j) = k(free[i], free[j]);
  }
  // A tied aspect ratio makes fx and fy one parameter: the NEES over the independent directions.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(kf);
  const double top = es.eigenvalues().maxCoeff();
  double nees = 0;
  int dof = 0;
  for (int i = 0; i < es.eigenvalues().size(); ++i)
    if (es.eigenvalues()[i] > 1e-12 * top) {
      const double p = es.eigenvectors().col(i).dot(ef);
      nees += p * p / es.eigenvalues()[i], ++dof;
    }
  return std::make_pair(nees, dof);
}

// The averaging baseline on the replica: its errors against the truth, by kind; false when it fails.
bool CompareBaseline(const MonteCarloOptions& opt,
                     const CellProblem& problem,
                     const Simulation& sim,
                     std::map<std::string, BaselineAccumulator>* baseline) {
  try {
    BaselineOptions bo;
    bo.method = opt.baseline_method;
    const BaselineResult b = RunBaseline(problem, bo);
    auto add = [&](const std::string& kind, const Pose& truth_pose, const Pose& est) {
      const Vector6d e = TangentError(truth_pose, est);
      (*baseline)[kind].err_t.push_back(e.tail<3>().norm());
      (*baseline)[kind].err_r.push_back(e.head<3>().norm());
    };
    for (const Frame& f : b.frames.frames)
      if (const Frame* t = sim.truth.frames.Find(f.name))
        add(FrameKindName(f.kind), t->parent_from_frame, f.parent_from_frame);
    for (const auto& [name, pose] : b.global_objects)
      if (const Frame* t = sim.truth.frames.Find(name)) add("object_global", t->parent_from_frame, pose);
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

// Replica i: simulated, solved, its covariance against its errors and the Cramer-Rao bound at the truth.
TrialResult RunTrial(const MonteCarloOptions& opt, int i) {
  TrialResult out;
  const uint64_t seed = opt.seed + static_cast<uint64_t>(i);
  const Simulation sim = Simulate(opt.scenario, seed, opt.overrides);
  const std::shared_ptr<const CellProblem> problem = TrialProblem(opt, sim, seed);
  if (!problem) return out;
  const SolveOptions sopt = TrialSolveOptions(opt);
  SolveResult r;
  try {
    if (opt.verdicts) {
      CellSolveOptions co;
      co.solve = sopt;
      CellSolution cs = SolveCell(problem, co);
      out.rating = cs.verdict.rating;
      r = std::move(cs.result);
    } else {
      r = SolveBundleAdjustment(problem, sopt);
    }
  } catch (const std::exception&) {
    return out;
  }
  if (!r.usable) return out;
  out.observations = problem->num_observations();
  out.dropped = std::count(r.dropped.begin(), r.dropped.end(), 1);
  out.noise = r.noise_estimates;
  CovarianceOptions copt;
  copt.noise_known = true;  // the simulated noise is the declared one: test the covariance itself, not s0
  copt.per_snapshot = false;
  copt.consider_intrinsics = opt.consider_intrinsics;
  const CovarianceReport cov = ComputeCovariance(r, copt, r.normal_equations);
  const std::vector<Pose> truth = problem->PosesFrom(sim.truth.frames);
  const std::optional<std::vector<double>> true_corrections = TrueCorrections(sim, *problem);
  const CovarianceReport crlb = CovarianceAtPoses(*problem, truth, sopt, &r.noise, [&](ParameterTable* t) {
    const auto block = t->Find(kKinematicsKind, 0);
    if (block && true_corrections)
      std::copy(true_corrections->begin(), true_corrections->end(), t->data(*block));
  });
  if (!cov.observable || !crlb.observable) return out;
  AddPoses(cov, crlb, truth, r, &out.kinds);
  if (true_corrections) {
    AddKinematics(cov, crlb, r, *true_corrections, &out);
    AddToolPoint(sim, r, &out.tool);
  }
  if (opt.refine_intrinsics)
    for (int c = 0; c < problem->num_cameras(); ++c) {
      const auto nees = IntrinsicsNees(cov.Intrinsics(c), r.intrinsics[c], sim.intrinsics[c]);
      if (!nees) continue;
      Accumulator& a = out.kinds["intrinsics"];
      a.n += 1;
      a.dof += nees->second;
      a.nees += nees->first;
    }
  out.ok = true;
  if (opt.baseline) out.baseline_ok = CompareBaseline(opt, *problem, sim, &out.baseline);
  return out;
}

// One solved trial added to the totals (in trial order: the sums do not depend on the thread schedule).
void AddKinds(const std::map<std::string, Accumulator>& kinds, std::map<std::string, Accumulator>* total) {
  for (const auto& [k, a] : kinds) {
    Accumulator& s = (*total)[k];
    s.n += a.n, s.dof += a.dof, s.nees += a.nees, s.err_t2 += a.err_t2, s.err_r2 += a.err_r2,
        s.pred_t2 += a.pred_t2, s.pred_r2 += a.pred_r2;
    s.crlb_t2 += a.crlb_t2, s.crlb_r2 += a.crlb_r2;
    s.err_t.insert(s.err_t.end(), a.err_t.begin(), a.err_t.end());
    s.err_r.insert(s.err_r.end(), a.err_r.begin(), a.err_r.end());
  }
}

void AddTrial(const TrialResult& t,
              MonteCarloResult* res,
              std::map<std::string, Accumulator>* total,
              std::map<std::string, Accumulator>* trusted,
              std::map<std::string, BaselineAccumulator>* base) {
  if (!t.baseline_ok) ++res->baseline_failed;
  res->observations += t.observations, res->dropped += t.dropped;
  for (const NoiseGroupEstimate& g : t.noise) {
    NoiseStatistics& n = res->noise[g.name];
    n.unit = g.unit, n.declared = g.declared;
    ++n.trials;
    if (!g.estimable) continue;
    ++n.estimable;
    n.mean_estimated += g.estimated, n.rms_spread += g.estimated * g.estimated;
    n.mean_redundancy += g.redundancy;
  }
  for (const auto& [k, b] : t.baseline) {
    BaselineAccumulator& to = (*base)[k];
    to.err_t.insert(to.err_t.end(), b.err_t.begin(), b.err_t.end());
    to.err_r.insert(to.err_r.end(), b.err_r.begin(), b.err_r.end());
  }
  AddKinds(t.kinds, total);
  for (const auto& [name, a] : t.parameters) {
    ParameterStatistics& p = res->parameters[name];
    p.unit = a.length ? "mm" : "deg";
    const double unit = a.length ? 1e3 : RadToDeg(1.0);
    // Sums of squares in the display unit until the end (RunMonteCarlo takes the roots).
    p.samples += a.n;
    p.rmse += a.err2 * unit * unit, p.predicted += a.pred2 * unit * unit, p.crlb += a.crlb2 * unit * unit;
  }
  if (t.tool.n > 0) {
    if (!res->tool_point) res->tool_point = ToolPointStatistics{};
    ToolPointStatistics& tp = *res->tool_point;
    // Sums of squares (m^2, rad^2) until the end.
    tp.samples += t.tool.n;
    tp.before_mm += t.tool.before_t2, tp.after_mm += t.tool.after_t2;
    tp.before_deg += t.tool.before_r2, tp.after_deg += t.tool.after_r2;
  }
  if (t.rating) {
    ++res->verdicts[RatingName(*t.rating)];
    if (*t.rating != Rating::kNotTrustworthy) AddKinds(t.kinds, trusted);
  }
}

// A kind's consistency and efficiency figures from its sums.
KindStatistics Statistics(const Accumulator& s) {
  KindStatistics ks;
  ks.samples = s.n;
  const double dof = s.dof;
  ks.dof = dof;
  ks.anees_per_dof = s.nees / dof;
  ks.anees_low = ChiSquareQuantile(0.025, dof) / dof;
  ks.anees_high = ChiSquareQuantile(0.975, dof) / dof;
  ks.rmse_translation_mm = std::sqrt(s.err_t2 / s.n) * 1e3;
  ks.predicted_translation_mm = std::sqrt(s.pred_t2 / s.n) * 1e3;
  ks.crlb_translation_mm = std::sqrt(s.crlb_t2 / s.n) * 1e3;
  ks.rmse_rotation_deg = RadToDeg(std::sqrt(s.err_r2 / s.n));
  ks.predicted_rotation_deg = RadToDeg(std::sqrt(s.pred_r2 / s.n));
  ks.crlb_rotation_deg = RadToDeg(std::sqrt(s.crlb_r2 / s.n));
  ks.median_translation_mm = Median(s.err_t) * 1e3;
  ks.median_rotation_deg = RadToDeg(Median(s.err_r));
  return ks;
}

// The baseline's errors of a kind into its statistics.
void AddBaselineStatistics(const BaselineAccumulator& b, KindStatistics* ks) {
  ks->baseline_samples = static_cast<long>(b.err_t.size());
  double t2 = 0, r2 = 0;
  for (double v : b.err_t) t2 += v * v;
  for (double v : b.err_r) r2 += v * v;
  ks->baseline_rmse_translation_mm = std::sqrt(t2 / b.err_t.size()) * 1e3;
  ks->baseline_rmse_rotation_deg = RadToDeg(std::sqrt(r2 / b.err_r.size()));
  ks->baseline_median_translation_mm = Median(b.err_t) * 1e3;
  ks->baseline_median_rotation_deg = RadToDeg(Median(b.err_r));
}

}  // namespace

MonteCarloResult RunMonteCarlo(const MonteCarloOptions& opt) {
  if (opt.trials < 1) throw InputError("--trials=" + std::to_string(opt.trials) + ": expected at least 1");
  Simulate(opt.scenario, opt.seed, opt.overrides);  // validates the scenario and overrides up front
  const auto start = std::chrono::steady_clock::now();
  std::vector<TrialResult> trials(opt.trials);
  ParallelFor(
      trials.size(), opt.threads, [&](size_t i) { trials[i] = RunTrial(opt, static_cast<int>(i)); },
      opt.progress);
  MonteCarloResult res;
  res.scenario = opt.scenario;
  res.trials = opt.trials;
  std::map<std::string, Accumulator> total, trusted;
  std::map<std::string, BaselineAccumulator> base;
  for (const TrialResult& t : trials) {
    if (t.ok)
      AddTrial(t, &res, &total, &trusted, &base);
    else
      ++res.failed;
  }
  for (auto& [name, n] : res.noise) {
    if (n.estimable == 0) continue;
    n.mean_estimated /= n.estimable, n.mean_redundancy /= n.estimable;
    n.rms_spread = std::sqrt(std::max(0.0, n.rms_spread / n.estimable - n.mean_estimated * n.mean_estimated));
  }
  for (auto& [name, p] : res.parameters) {
    p.rmse = std::sqrt(p.rmse / p.samples), p.predicted = std::sqrt(p.predicted / p.samples);
    p.crlb = std::sqrt(p.crlb / p.samples);
  }
  if (res.tool_point) {
    ToolPointStatistics& tp = *res.tool_point;
    tp.before_mm = std::sqrt(tp.before_mm / tp.samples) * 1e3,
    tp.after_mm = std::sqrt(tp.after_mm / tp.samples) * 1e3;
    tp.before_deg = RadToDeg(std::sqrt(tp.before_deg / tp.samples));
    tp.after_deg = RadToDeg(std::sqrt(tp.after_deg / tp.samples));
  }
  for (const auto& [k, s] : total) res.kinds[k] = Statistics(s);
  for (const auto& [k, s] : trusted) res.kinds_trusted[k] = Statistics(s);
  for (const auto& [k, b] : base) AddBaselineStatistics(b, &res.kinds[k]);
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

}  // namespace cellcal
