// Implementation of the held-out validation (see cross_validation.h).
#include "solver/cross_validation.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

#include "problems/errors.h"
#include "problems/parallel.h"
#include "solver/covariance.h"
#include "solver/parameter_table.h"
#include "solver/problem_builder.h"

namespace cellcal {
namespace {

// A frame of a predicted chain and where its uncertainty comes from.
struct Involved {
  FrameId frame;
  int static_offset = -1;  // rows in the fold's static covariance; -1 for a flange (the robot's noise)
  Matrix6d covariance = Matrix6d::Zero();  // the flange's, in the parent-frame tangent
};

struct FoldSums {
  long points = 0, unpredictable = 0;
  double z2 = 0, e2_px = 0, e2_mm = 0;
  double log_det = 0;  // sum of log det S (S in px^2)
};

Pose Perturbed(const Pose& p, const Vector6d& d) {
  return Pose(QuaternionFromRotationVector(d.head<3>()) * p.rotation, p.translation + d.tail<3>());
}

// The pixel of observation i, and the point's depth (m) in the camera, under `poses` and `intrinsics`.
bool Predict(const CellProblem& cp,
             const TargetView& v,
             int i,
             const std::vector<Pose>& poses,
             const CameraIntrinsics& intrinsics,
             Eigen::Vector2d* uv,
             double* depth = nullptr) {
  const Eigen::Vector3d p =
      WorldFrom(v.camera_chain, poses).Inverse() * (WorldFrom(v.target_chain, poses) * cp.PointInTarget(i));
  if (depth) *depth = p.z();
  return Project(intrinsics, p, uv);
}

double IntrinsicsEntry(const CameraIntrinsics& in, int k) {
  const double fc[4] = {in.fx_px, in.fy_px, in.cx_px, in.cy_px};
  return k < 4 ? fc[k] : (k - 4 < static_cast<int>(in.distortion.size()) ? in.distortion[k - 4] : 0.0);
}
void SetIntrinsicsEntry(CameraIntrinsics* in, int k, double v) {
  double* fc[4] = {&in->fx_px, &in->fy_px, &in->cx_px, &in->cy_px};
  if (k < 4)
    *fc[k] = v;
  else if (k - 4 < static_cast<int>(in->distortion.size()))
    in->distortion[k - 4] = v;
}

// Where a static unknown's rows start in the fold's static covariance; -1 when it is none.
int StaticOffset(const CovarianceReport& cov, const ParameterKind& kind, int owner) {
  const ParameterCovariance* p = cov.Find(kind, owner);
  return p ? p->offset : -1;
}

// The fold's poses with the held-out flanges at what the robot reported: the prediction a user makes with
// the calibration.
std::vector<Pose> PredictionPoses(const SolveResult& fold, const std::vector<int>& held_views) {
  const CellProblem& cp = *fold.problem;
  std::vector<Pose> poses = fold.poses;
  for (int view : held_views)
    for (const FrameId f : {cp.views()[view].camera_chain.mount, cp.views()[view].target_chain.mount})
      if (!f.IsWorld() && cp.frame(f).kind == FrameKind::kFlange && cp.frame(f).given)
        poses[f.index()] = *cp.frame(f).given;
  return poses;
}

// The frames of both chains of `v`, each with its source of uncertainty; false when a frame only the
// held-out snapshots determine makes the view unpredictable.
bool InvolvedFrames(const SolveResult& fold,
                    const CovarianceReport& cov,
                    const std::vector<Pose>& poses,
                    const TargetView& v,
                    std::vector<Involved>* involved) {
  const CellProblem& cp = *fold.problem;
  bool predictable = true;
  for (const FrameId f :
       {v.camera_chain.mount, v.camera_chain.frame, v.target_chain.mount, v.target_chain.frame}) {
    if (f.IsWorld() ||
        std::any_of(involved->begin(), involved->end(), [&](const Involved& x) { return x.frame == f; }))
      continue;
    const FrameInfo& info = cp.frame(f);
    Involved in;
    in.frame = f;
    const int offset = StaticOffset(cov, kPoseKind, f.index());
    if (info.kind == FrameKind::kFlange) {
      if (!info.given) predictable = false;
      // The robot's noise, declared in the flange frame, in the parent-frame tangent.
      Matrix6d rot = Matrix6d::Zero();
      rot.topLeftCorner<3, 3>() = rot.bottomRightCorner<3, 3>() =
          poses[f.index()].rotation.toRotationMatrix();
      in.covariance =
          info.constant ? Matrix6d::Zero() : Matrix6d(rot * fold.noise.robot_covariance * rot.transpose());
    } else if (info.constant) {
      // held exactly: no uncertainty
    } else if (offset >= 0) {
      in.static_offset = offset;
    } else {
      predictable = false;
    }
    involved->push_back(in);
  }
  return predictable;
}

// Joint covariance of the involved parameters: the poses (6 each), then the refined intrinsics (18) when
// `intrinsics_offset` >= 0.
Eigen::MatrixXd JointCovariance(const CovarianceReport& cov,
                                const std::vector<Involved>& involved,
                                int intrinsics_offset) {
  const int n_pose = 6 * static_cast<int>(involved.size());
  const int n = n_pose + (intrinsics_offset >= 0 ? 18 : 0);
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(n, n);
  std::vector<int> offset;  // static-covariance row of each 6 / 18 block, -1 for none
  for (size_t a = 0; a < involved.size(); ++a) offset.push_back(involved[a].static_offset);
  if (intrinsics_offset >= 0) offset.push_back(intrinsics_offset);
  auto size_of = [&](size_t a) { return a < involved.size() ? 6 : 18; };
  auto start_of = [&](size_t a) { return a < involved.size() ? 6 * static_cast<int>(a) : n_pose; };
  for (size_t a = 0; a < offset.size(); ++a) {
    if (a < involved.size() && offset[a] < 0) {
      sigma.block<6, 6>(start_of(a), start_of(a)) = involved[a].covariance;
      continue;
    }
    for (size_t b = 0; b < offset.size(); ++b)
      if (offset[b] >= 0)
        sigma.block(start_of(a), start_of(b), size_of(a), size_of(b)) =
            cov.static_covariance.block(offset[a], offset[b], size_of(a), size_of(b));
  }
  return sigma;
}

// One held-out view to predict: its poses, intrinsics, involved frames and their joint covariance.
struct ViewPrediction {
  const CellProblem& cp;
  const TargetView& v;
  const std::vector<Pose>& poses;
  const CameraIntrinsics& intrinsics;
  const std::vector<Involved>& involved;
  bool with_intrinsics;  // the refined intrinsics' 18 columns follow the poses'
  const Eigen::MatrixXd& sigma;
  double pixel_variance;
};

// The Jacobian of observation i's pixel (predicted at `uv`) by central differences: 6 columns per involved
// pose, then 18 for the intrinsics. A side that does not project falls back to `uv` (a zero column).
Eigen::MatrixXd PixelJacobian(const ViewPrediction& p, int i, const Eigen::Vector2d& uv) {
  const int n_pose = 6 * static_cast<int>(p.involved.size());
  Eigen::MatrixXd J(2, n_pose + (p.with_intrinsics ? 18 : 0));
  for (size_t a = 0; a < p.involved.size(); ++a)
    for (int k = 0; k < 6; ++k) {
      const double h = 1e-6;
      Vector6d d = Vector6d::Zero();
      d[k] = h;
      const int f = p.involved[a].frame.index();
      std::vector<Pose> plus = p.poses, minus = p.poses;
      plus[f] = Perturbed(p.poses[f], d);
      minus[f] = Perturbed(p.poses[f], -d);
      Eigen::Vector2d up, um;
      if (!Predict(p.cp, p.v, i, plus, p.intrinsics, &up) || !Predict(p.cp, p.v, i, minus, p.intrinsics, &um))
        up = um = uv;
      J.col(6 * a + k) = (up - um) / (2 * h);
    }
  if (p.with_intrinsics)
    for (int k = 0; k < 18; ++k) {
      const double x = IntrinsicsEntry(p.intrinsics, k);
      const double h = std::max(1e-6, 1e-6 * std::abs(x));
      CameraIntrinsics plus = p.intrinsics, minus = p.intrinsics;
      SetIntrinsicsEntry(&plus, k, x + h), SetIntrinsicsEntry(&minus, k, x - h);
      Eigen::Vector2d up, um;
      if (!Predict(p.cp, p.v, i, p.poses, plus, &up) || !Predict(p.cp, p.v, i, p.poses, minus, &um))
        up = um = uv;
      J.col(n_pose + k) = (up - um) / (2 * h);
    }
  return J;
}

// Observation i's error against its predicted covariance, added to `s` (or counted unpredictable).
void ScoreObservation(const ViewPrediction& p, int i, FoldSums* s) {
  Eigen::Vector2d uv;
  double depth = 0;
  if (!Predict(p.cp, p.v, i, p.poses, p.intrinsics, &uv, &depth)) {
    s->unpredictable += 1;
    return;
  }
  const Eigen::MatrixXd J = PixelJacobian(p, i, uv);
  const Eigen::Matrix2d S = J * p.sigma * J.transpose() + p.pixel_variance * Eigen::Matrix2d::Identity();
  const Observation& o = p.cp.observations()[i];
  const Eigen::Vector2d e = Eigen::Vector2d(o.u_px, o.v_px) - uv;
  const Eigen::LDLT<Eigen::Matrix2d> ldlt(S);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) {
    s->unpredictable += 1;
    return;
  }
  s->points += 1;
  s->z2 += e.dot(ldlt.solve(e));
  s->log_det += std::log(ldlt.vectorD().prod());
  s->e2_px += e.squaredNorm();
  const Eigen::Vector2d mm(e.x() * depth / p.intrinsics.fx_px, e.y() * depth / p.intrinsics.fy_px);
  s->e2_mm += mm.squaredNorm() * 1e6;
}

// Predicts one held-out view's observations (the solution's outliers stay out) into `s`.
void PredictView(const SolveResult& fold,
                 const CovarianceReport& cov,
                 const std::vector<Pose>& poses,
                 const TargetView& v,
                 const std::vector<char>& outliers,
                 FoldSums* s) {
  const CellProblem& cp = *fold.problem;
  const int camera = cp.images()[v.image].camera;
  std::vector<Involved> involved;
  if (!InvolvedFrames(fold, cov, poses, v, &involved)) {
    for (int i = v.first; i < v.end; ++i) s->unpredictable += !outliers[i];
    return;
  }
  const int intrinsics_offset = StaticOffset(cov, kIntrinsicsKind, camera);
  const Eigen::MatrixXd sigma = JointCovariance(cov, involved, intrinsics_offset);
  const double pixel_variance =
      fold.noise.cameras[camera].ViewVariance(ViewForeshortening(cp, v, poses, fold.noise));
  const ViewPrediction p{
      cp, v, poses, fold.intrinsics[camera], involved, intrinsics_offset >= 0, sigma, pixel_variance};
  for (int i = v.first; i < v.end; ++i)
    if (!outliers[i]) ScoreObservation(p, i, s);
}

// Each snapshot's sums into its HeldOutSnapshot (under `lock`: the folds run in parallel); returns the total.
FoldSums ReportSnapshots(const std::map<int, FoldSums>& by_snapshot,
                         std::vector<HeldOutSnapshot>* per_snapshot,
                         std::mutex* lock) {
  FoldSums sums;
  std::lock_guard<std::mutex> guard(*lock);
  for (const auto& [k, s] : by_snapshot) {
    HeldOutSnapshot& h = (*per_snapshot)[k];
    h.points = s.points;
    if (s.points > 0) {
      h.rms_px = std::sqrt(s.e2_px / (2.0 * s.points));
      h.rms_mm = std::sqrt(s.e2_mm / (2.0 * s.points));
      h.calibration_factor = std::sqrt(s.z2 / (2.0 * s.points));
    }
    sums.points += s.points, sums.unpredictable += s.unpredictable;
    sums.z2 += s.z2, sums.e2_px += s.e2_px, sums.e2_mm += s.e2_mm, sums.log_det += s.log_det;
  }
  return sums;
}

// Predicts the held-out views of one fold from its re-solve.
FoldSums PredictFold(const SolveResult& fold,
                     const std::vector<int>& held_views,
                     const std::vector<char>& outliers,
                     std::vector<HeldOutSnapshot>* per_snapshot,
                     std::mutex* lock) {
  const CellProblem& cp = *fold.problem;
  CovarianceOptions copt;
  copt.per_snapshot = false;
  const CovarianceReport cov = ComputeCovariance(fold, copt);
  if (!cov.observable) return FoldSums();
  const std::vector<Pose> poses = PredictionPoses(fold, held_views);
  std::map<int, FoldSums> by_snapshot;
  for (int view : held_views) {
    const TargetView& v = cp.views()[view];
    PredictView(fold, cov, poses, v, outliers, &by_snapshot[cp.images()[v.image].snapshot]);
  }
  return ReportSnapshots(by_snapshot, per_snapshot, lock);
}

// Folds round-robin over the snapshots in their order; in each, its snapshots' views except static scenes
// (their points counted in `static_scene_points`).
std::vector<std::vector<int>> HeldViews(const CellProblem& cp, int folds, long* static_scene_points) {
  std::vector<std::vector<int>> held(folds);
  for (int v = 0; v < static_cast<int>(cp.views().size()); ++v) {
    const TargetView& view = cp.views()[v];
    if (view.scene >= 0) {
      *static_scene_points += view.size();
      continue;
    }
    held[cp.images()[view.image].snapshot % folds].push_back(v);
  }
  return held;
}

}  // namespace

CrossValidationResult CrossValidate(const SolveResult& solution, const CrossValidationOptions& opt) {
  if (opt.folds < 0 || opt.folds == 1)
    throw InputError("--cross_validate=" + std::to_string(opt.folds) +
                     ": expected a number of folds >= 2 (or no value: one per snapshot up to " +
                     std::to_string(kMaxDefaultFolds) + ")");
  const CellProblem& cp = *solution.problem;
  const int n = cp.num_snapshots();
  CrossValidationResult out;
  out.folds = std::min(n, opt.folds > 0 ? opt.folds : kMaxDefaultFolds);
  if (out.folds < 2) return out;
  const std::vector<std::vector<int>> held = HeldViews(cp, out.folds, &out.static_scene_points);
  out.snapshots.resize(n);
  for (int k = 0; k < n; ++k)
    out.snapshots[k].snapshot_id = cp.dataset().snapshots[k].id, out.snapshots[k].fold = k % out.folds;
  std::vector<FoldSums> sums(out.folds);
  std::vector<char> failed(out.folds, 0);
  std::mutex lock;
  SolveResult base = solution;
  base.options.threads = 1;  // the folds are the parallel work
  base.options.progress = false;
  ParallelFor(static_cast<size_t>(out.folds), opt.threads, [&](size_t f) {
    if (held[f].empty()) return;
    std::vector<char> dropped = solution.dropped;
    bool any = false;
    for (int v : held[f])
      for (int i = cp.views()[v].first; i < cp.views()[v].end; ++i) any |= !dropped[i], dropped[i] = 1;
    if (!any) return;
    try {
      const SolveResult fold = RefitWithout(base, dropped);
      if (!fold.usable) {
        failed[f] = 1;
        return;
      }
      sums[f] = PredictFold(fold, held[f], solution.dropped, &out.snapshots, &lock);
      if (sums[f].points == 0 && sums[f].unpredictable == 0) failed[f] = 1;
    } catch (const std::exception&) {
      failed[f] = 1;  // a fold that cannot be re-solved is counted, not fatal
    }
  });
  double z2 = 0, e2_px = 0, e2_mm = 0, log_det = 0;
  for (int f = 0; f < out.folds; ++f) {
    out.failed_folds += failed[f];
    out.points += sums[f].points, out.unpredictable += sums[f].unpredictable;
    z2 += sums[f].z2, e2_px += sums[f].e2_px, e2_mm += sums[f].e2_mm, log_det += sums[f].log_det;
  }
  if (out.points > 0) {
    out.calibration_factor = std::sqrt(z2 / (2.0 * out.points));
    out.log_score = (0.5 * (z2 + log_det) + out.points * std::log(2.0 * M_PI)) / out.points;
    out.rms_px = std::sqrt(e2_px / (2.0 * out.points));
    out.rms_mm = std::sqrt(e2_mm / (2.0 * out.points));
  }
  return out;
}

}  // namespace cellcal
