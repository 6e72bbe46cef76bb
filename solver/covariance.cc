// Implementation of the covariance, observability and propagation (see covariance.h).
#include "solver/covariance.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <thread>
#include <unordered_map>

#include "problems/pose_block.h"
#include "solver/initialize.h"
#include "solver/problem_builder.h"

namespace cellcal {
namespace {

constexpr double kStrongCorrelation = 0.95;
const char* kAxisNames[6] = {"rx", "ry", "rz", "tx", "ty", "tz"};

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

struct BlockInfo {
  std::string name;
  FrameKind kind = FrameKind::kCamera;
  std::string parent;
  bool pose = true;         // a 7-double pose (else an intrinsics block)
  int snapshot_group = -1;  // per-snapshot blocks: the snapshot index
  int tangent = 6;
  int offset = 0;  // static: column in the static part; per-snapshot: column inside its group
};

// Why a hand-eye direction may be undetermined, from the robot motions of the snapshots the camera saw.
std::string RobotMotionDiagnosis(const Dataset& d, const std::string& camera_frame) {
  std::set<int> snaps;
  for (const Observation& o : d.observations)
    if (CameraFrameName(d.cell.cameras[o.camera].name) == camera_frame) snaps.insert(o.snapshot);
  std::vector<Pose> poses;
  for (int k : snaps)
    if (d.snapshots[k].measured_world_from_flange)
      poses.push_back(*d.snapshots[k].measured_world_from_flange);
  if (poses.size() < 2)
    return "it is seen in a single snapshot: take snapshots with the robot rotated about two different axes";
  double max_angle = 0;
  std::vector<Eigen::Vector3d> axes;
  for (size_t i = 1; i < poses.size(); ++i) {
    const Eigen::Vector3d rv =
        RotationVectorFromQuaternion(poses[0].rotation.conjugate() * poses[i].rotation);
    max_angle = std::max(max_angle, rv.norm());
    if (rv.norm() > DegToRad(1.0)) axes.push_back(rv.normalized());
  }
  if (max_angle < DegToRad(1.0))
    return "the robot only translated between snapshots (no rotation): rotate the flange about two different "
           "axes";
  bool parallel = true;
  for (const auto& a : axes) parallel = parallel && a.cross(axes[0]).norm() < std::sin(DegToRad(5.0));
  if (parallel) {
    const Eigen::Vector3d w = poses[0].rotation * axes[0];
    char buf[160];
    std::snprintf(
        buf, sizeof(buf),
        "all robot rotations were about one axis (%.2f, %.2f, %.2f in world): rotate about a second axis",
        w.x(), w.y(), w.z());
    return buf;
  }
  return "the robot motions do not determine it";
}

int ImagesOf(const Dataset& d, const std::string& frame) {
  std::set<std::pair<int, int>> images;
  for (const Observation& o : d.observations)
    if (CameraFrameName(d.cell.cameras[o.camera].name) == frame ||
        TargetFrameName(d.cell.targets[o.target].name) == frame)
      images.insert({o.snapshot, o.camera});
  return static_cast<int>(images.size());
}

CovarianceReport Compute(const Dataset& d,
                         const std::vector<FrameInfo>& infos,
                         std::map<std::string, PoseBlock>* blocks,
                         std::vector<IntrinsicsBlock>* intrinsics,
                         const std::vector<bool>& dropped,
                         const SolveOptions& sopt,
                         const CovarianceOptions& copt,
                         double variance_factor) {
  const auto start = std::chrono::steady_clock::now();
  CovarianceReport report;
  report.variance_factor = variance_factor;
  BuiltProblem bp = BuildProblem(d, sopt, infos, blocks, intrinsics, dropped);
  ceres::Problem& problem = *bp.problem;

  // Column layout: the static blocks, then the per-snapshot blocks grouped by snapshot.
  std::unordered_map<const double*, BlockInfo> info;
  std::map<std::string, int> snapshot_index;
  for (size_t k = 0; k < d.snapshots.size(); ++k)
    snapshot_index[std::to_string(d.snapshots[k].id)] = static_cast<int>(k);
  std::vector<double*> statics;
  std::vector<std::vector<double*>> groups(d.snapshots.size());
  for (const FrameInfo& f : infos) {
    double* b = blocks->at(f.name).data();
    if (problem.IsParameterBlockConstant(b) || problem.NumResidualBlocks() == 0) continue;
    std::vector<ceres::ResidualBlockId> rbs;
    problem.GetResidualBlocksForParameterBlock(b, &rbs);
    if (rbs.empty()) continue;
    BlockInfo bi{f.name, f.kind, f.parent, true, -1, 6, 0};
    if (f.per_snapshot) {
      bi.snapshot_group = snapshot_index.at(f.name.substr(f.name.rfind('@') + 1));
      groups[bi.snapshot_group].push_back(b);
    } else {
      statics.push_back(b);
    }
    info[b] = bi;
  }
  if (sopt.refine_intrinsics)
    for (size_t c = 0; c < intrinsics->size(); ++c) {
      double* b = (*intrinsics)[c].data();
      BlockInfo bi{"intrinsics/" + d.cell.cameras[c].name,
                   FrameKind::kCamera,
                   "",
                   false,
                   -1,
                   problem.ParameterBlockTangentSize(b),
                   0};
      statics.push_back(b);
      info[b] = bi;
    }
  int ns = 0;
  for (double* b : statics) info[b].offset = ns, ns += info[b].tangent;
  std::vector<int> group_dim(groups.size(), 0), group_col(groups.size(), 0);
  std::vector<double*> order = statics;
  int col = ns;
  for (size_t g = 0; g < groups.size(); ++g) {
    group_col[g] = col;
    for (double* b : groups[g]) info[b].offset = group_dim[g], group_dim[g] += 6, order.push_back(b);
    col += group_dim[g];
  }
  // Which group owns a column, and where.
  std::vector<int> col_group(col, -1), col_local(col, 0);
  for (size_t g = 0; g < groups.size(); ++g)
    for (int i = 0; i < group_dim[g]; ++i)
      col_group[group_col[g] + i] = static_cast<int>(g), col_local[group_col[g] + i] = i;

  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = order;
  eo.apply_loss_function = true;
  eo.num_threads = std::max(1u, std::thread::hardware_concurrency());
  ceres::CRSMatrix jac;
  double cost = 0;
  problem.Evaluate(eo, &cost, nullptr, nullptr, &jac);

  // J^T J by blocks: A (static x static), C_g (group x group), B_g (static x group) on the static columns it
  // touches.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(ns, ns);
  std::vector<Eigen::MatrixXd> C(groups.size());
  std::vector<std::map<int, Eigen::VectorXd>> B(groups.size());  // static column -> row of B_g
  for (size_t g = 0; g < groups.size(); ++g) C[g] = Eigen::MatrixXd::Zero(group_dim[g], group_dim[g]);
  std::vector<std::pair<int, double>> s_entries, e_entries;
  for (int r = 0; r < jac.num_rows; ++r) {
    s_entries.clear(), e_entries.clear();
    int g = -1;
    for (int i = jac.rows[r]; i < jac.rows[r + 1]; ++i) {
      const int c = jac.cols[i];
      if (c < ns)
        s_entries.emplace_back(c, jac.values[i]);
      else
        g = col_group[c], e_entries.emplace_back(col_local[c], jac.values[i]);
    }
    for (const auto& [a, va] : s_entries)
      for (const auto& [b, vb] : s_entries) A(a, b) += va * vb;
    if (g < 0) continue;
    for (const auto& [a, va] : e_entries)
      for (const auto& [b, vb] : e_entries) C[g](a, b) += va * vb;
    for (const auto& [a, va] : s_entries) {
      auto it = B[g].find(a);
      if (it == B[g].end()) it = B[g].emplace(a, Eigen::VectorXd::Zero(group_dim[g])).first;
      for (const auto& [b, vb] : e_entries) it->second[b] += va * vb;
    }
  }
  // Schur complement onto the static blocks.
  std::vector<Eigen::MatrixXd> C_inv(groups.size());
  std::vector<std::vector<int>> touched(groups.size());
  std::vector<Eigen::MatrixXd> Bg(groups.size());
  Eigen::MatrixXd S = A;
  for (size_t g = 0; g < groups.size(); ++g) {
    if (group_dim[g] == 0) continue;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C[g]);
    const double lmax = std::max(es.eigenvalues().maxCoeff(), 1e-300);
    if (es.eigenvalues().minCoeff() < copt.eigen_threshold * lmax) {
      for (double* b : groups[g])
        report.unobservable.push_back(
            info[b].name + " is not determined by its observations (too few points in that snapshot)");
      continue;
    }
    C_inv[g] =
        es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
    for (const auto& [c, v] : B[g]) touched[g].push_back(c);
    Bg[g].resize(touched[g].size(), group_dim[g]);
    for (size_t i = 0; i < touched[g].size(); ++i) Bg[g].row(i) = B[g].at(touched[g][i]).transpose();
    const Eigen::MatrixXd upd = Bg[g] * C_inv[g] * Bg[g].transpose();
    for (size_t i = 0; i < touched[g].size(); ++i)
      for (size_t j = 0; j < touched[g].size(); ++j) S(touched[g][i], touched[g][j]) -= upd(i, j);
  }
  // Observability: eigenvalues of S scaled to a unit diagonal.
  Eigen::VectorXd dinv = Eigen::VectorXd::Zero(ns);
  for (int i = 0; i < ns; ++i) dinv[i] = S(i, i) > 0 ? 1.0 / std::sqrt(S(i, i)) : 0.0;
  const Eigen::MatrixXd Ss = dinv.asDiagonal() * S * dinv.asDiagonal();
  // No static block (every one held, e.g. a fixed camera looking at free boards): only per-snapshot blocks
  // remain.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
  if (ns > 0) es.compute(Ss);
  const double lmax = ns > 0 ? std::max(es.eigenvalues().maxCoeff(), 1e-300) : 1.0;
  for (int i = 0; i < ns; ++i) {
    const bool zero_diag = S(i, i) <= 0;
    if (!zero_diag && es.eigenvalues()[i] >= copt.eigen_threshold * lmax) continue;
    // The undetermined direction, in parameter units; name the blocks it moves.
    Eigen::VectorXd v = zero_diag ? Eigen::VectorXd::Unit(ns, i)
                                  : Eigen::VectorXd(dinv.asDiagonal() * es.eigenvectors().col(i));
    v.normalize();
    std::vector<std::pair<double, double*>> shares;
    for (double* b : statics) shares.emplace_back(v.segment(info[b].offset, info[b].tangent).norm(), b);
    std::sort(shares.rbegin(), shares.rend());
    std::string text;
    for (const auto& [share, b] : shares) {
      if (share < 0.3 * shares[0].first) break;
      const BlockInfo& bi = info[b];
      std::string part = bi.name;
      if (bi.pose) {
        const Eigen::Vector3d r = v.segment<3>(bi.offset), t = v.segment<3>(bi.offset + 3);
        const bool rot = r.norm() > t.norm();
        const Eigen::Vector3d dir = (rot ? r : t).normalized();
        char buf[200];
        std::snprintf(buf, sizeof(buf), ": %s %s (%.2f, %.2f, %.2f) in %s",
                      rot ? "rotation about" : "translation along", "", dir.x(), dir.y(), dir.z(),
                      bi.parent.c_str());
        part += buf;
        std::string why;
        if (bi.kind == FrameKind::kHandEye)
          why = RobotMotionDiagnosis(d, bi.name);
        else if (ImagesOf(d, bi.name) <= 1)
          why = "it is seen in a single image";
        if (!why.empty()) part += " — " + why;
      }
      text += (text.empty() ? "" : "; together with ") + part;
    }
    report.unobservable.push_back("not determined: " + text);
  }
  report.observable = report.unobservable.empty();
  if (!report.observable) {
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return report;
  }
  // Covariance of the static blocks, then of the per-snapshot ones: C^-1 + C^-1 B^T Sigma B C^-1.
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(ns, ns);
  if (ns > 0)
    sigma =
        dinv.asDiagonal() *
        (es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose()) *
        dinv.asDiagonal();
  sigma *= variance_factor;
  // Ceres' quaternion tangent is half the rotation vector: rotation rows and columns times 2.
  Eigen::VectorXd to_rad = Eigen::VectorXd::Ones(ns);
  for (double* b : statics)
    if (info[b].pose) to_rad.segment<3>(info[b].offset).setConstant(2.0);
  report.static_covariance = to_rad.asDiagonal() * sigma * to_rad.asDiagonal();
  Eigen::Matrix<double, 6, 1> t6;
  t6 << 2, 2, 2, 1, 1, 1;
  for (double* b : statics) {
    const BlockInfo& bi = info[b];
    report.static_offset[bi.name] = bi.offset;
    if (!bi.pose) continue;
    report.blocks.push_back(
        {bi.name, bi.kind, bi.parent, false, report.static_covariance.block<6, 6>(bi.offset, bi.offset)});
  }
  if (copt.per_snapshot)
    for (size_t g = 0; g < groups.size(); ++g) {
      if (group_dim[g] == 0 || C_inv[g].size() == 0) continue;
      Eigen::MatrixXd sub(touched[g].size(), touched[g].size());
      for (size_t i = 0; i < touched[g].size(); ++i)
        for (size_t j = 0; j < touched[g].size(); ++j) sub(i, j) = sigma(touched[g][i], touched[g][j]);
      const Eigen::MatrixXd K = C_inv[g] * Bg[g].transpose();
      const Eigen::MatrixXd cov = variance_factor * C_inv[g] + K * sub * K.transpose();
      for (double* b : groups[g]) {
        const BlockInfo& bi = info[b];
        report.blocks.push_back(
            {bi.name, bi.kind, bi.parent, true,
             t6.asDiagonal() * Matrix6d(cov.block<6, 6>(bi.offset, bi.offset)) * t6.asDiagonal()});
      }
    }
  // Strong correlations between parameters of different static blocks.
  std::vector<std::pair<double, std::pair<int, int>>> strong;
  std::vector<int> owner(ns);
  std::vector<std::string> pname(ns);
  for (double* b : statics)
    for (int i = 0; i < info[b].tangent; ++i) {
      owner[info[b].offset + i] = info[b].offset;
      pname[info[b].offset + i] = info[b].name + "." + (info[b].pose ? kAxisNames[i] : std::to_string(i));
    }
  for (int i = 0; i < ns; ++i)
    for (int j = i + 1; j < ns; ++j) {
      if (owner[i] == owner[j]) continue;
      const double rho = report.static_covariance(i, j) /
                         std::sqrt(report.static_covariance(i, i) * report.static_covariance(j, j));
      if (std::abs(rho) > kStrongCorrelation) strong.push_back({std::abs(rho), {i, j}});
    }
  std::sort(strong.rbegin(), strong.rend());
  for (size_t k = 0; k < strong.size() && k < 50; ++k) {
    const int i = strong[k].second.first, j = strong[k].second.second;
    report.strong.push_back({pname[i], pname[j],
                             report.static_covariance(i, j) /
                                 std::sqrt(report.static_covariance(i, i) * report.static_covariance(j, j))});
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace

Eigen::Vector3d BlockCovariance::sigma_rotation_deg() const {
  return covariance.diagonal().head<3>().cwiseSqrt() * RadToDeg(1.0);
}
Eigen::Vector3d BlockCovariance::sigma_translation_mm() const {
  return covariance.diagonal().tail<3>().cwiseSqrt() * 1e3;
}

Eigen::Vector3d PointUncertainty::sigma_mm() const { return covariance.diagonal().cwiseSqrt() * 1e3; }
Eigen::Vector3d PointUncertainty::ellipsoid95_semi_axes_mm() const {
  // sqrt of the chi-square 95 % quantile with 3 degrees of freedom (7.8147).
  Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvalues().cwiseMax(0.0);
  std::sort(ev.data(), ev.data() + 3, std::greater<double>());
  return ev.cwiseSqrt() * std::sqrt(7.814727903251178) * 1e3;
}

const BlockCovariance* CovarianceReport::Find(const std::string& name) const {
  for (const auto& b : blocks)
    if (b.name == name) return &b;
  return nullptr;
}

Vector6d TangentError(const Pose& truth, const Pose& estimate) {
  Vector6d e;
  e.head<3>() = RotationVectorFromQuaternion(estimate.rotation * truth.rotation.conjugate());
  e.tail<3>() = estimate.translation - truth.translation;
  return e;
}

CovarianceReport ComputeCovariance(const Dataset& d,
                                   const SolveResult& result,
                                   const SolveOptions& sopt,
                                   const CovarianceOptions& copt) {
  const std::vector<FrameInfo> infos = UnknownFrames(d);
  std::map<std::string, PoseBlock> blocks;
  for (const Frame& f : result.frames.frames) blocks[f.name] = ToBlock(f.parent_from_frame);
  std::vector<IntrinsicsBlock> intrinsics;
  for (const Camera& c : d.cell.cameras)
    intrinsics.push_back(
        ToIntrinsicsBlock(result.intrinsics.count(c.name) ? result.intrinsics.at(c.name) : c.intrinsics));
  std::vector<bool> dropped = result.dropped_mask;
  dropped.resize(d.observations.size(), false);
  const double factor = copt.noise_known ? 1.0 : result.sigma0 * result.sigma0;
  return Compute(d, infos, &blocks, &intrinsics, dropped, sopt, copt, factor);
}

CovarianceReport CovarianceAtFrames(const Dataset& d, const FrameSet& frames, const SolveOptions& sopt) {
  const std::vector<FrameInfo> infos = UnknownFrames(d);
  std::map<std::string, PoseBlock> blocks;
  for (const FrameInfo& f : infos) {
    const Frame* fr = frames.Find(f.name);
    if (!fr) throw std::invalid_argument("CovarianceAtFrames: frame set lacks " + f.name);
    blocks[f.name] = ToBlock(fr->parent_from_frame);
  }
  std::vector<IntrinsicsBlock> intrinsics;
  for (const Camera& c : d.cell.cameras) intrinsics.push_back(ToIntrinsicsBlock(c.intrinsics));
  SolveOptions plain = sopt;
  plain.loss = SolveOptions::Loss::kNone;
  CovarianceOptions copt;
  copt.noise_known = true;
  copt.per_snapshot = false;
  return Compute(d, infos, &blocks, &intrinsics, std::vector<bool>(d.observations.size(), false), plain, copt,
                 1.0);
}

std::vector<PointUncertainty> PropagateToPoints(const Dataset& d,
                                                const FrameSet& frames,
                                                const CovarianceReport& cov,
                                                const std::vector<Eigen::Vector3d>& points_in_object) {
  std::vector<PointUncertainty> out;
  auto offset = [&](const std::string& name) {
    auto it = cov.static_offset.find(name);
    return it == cov.static_offset.end() ? -1 : it->second;
  };
  // Covariance of p = f(blocks) given the Jacobians (3x6) with respect to the listed blocks.
  auto propagate = [&](const std::vector<std::pair<int, Eigen::Matrix<double, 3, 6>>>& parts) {
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    for (const auto& [oa, ja] : parts)
      for (const auto& [ob, jb] : parts) {
        if (oa < 0 || ob < 0) continue;
        c += ja * cov.static_covariance.block<6, 6>(oa, ob) * jb.transpose();
      }
    return c;
  };
  for (const Frame& obj : frames.frames) {
    if (obj.kind != FrameKind::kObject) continue;
    const Pose& w = obj.parent_from_frame;
    const int ow = offset(obj.name);
    const std::string object_name = obj.name.substr(7, obj.name.find('@') - 7);
    auto world_point = [&](const Eigen::Vector3d& q, const std::string& label) {
      Eigen::Matrix<double, 3, 6> j;
      j.leftCols<3>() = -Skew(w.rotation * q);
      j.rightCols<3>() = Eigen::Matrix3d::Identity();
      out.push_back({label, w * q, propagate({{ow, j}})});
    };
    world_point(Eigen::Vector3d::Zero(), obj.name + ":origin");
    for (size_t i = 0; i < points_in_object.size(); ++i)
      world_point(points_in_object[i], obj.name + ":point " + std::to_string(i));
    for (const Target& t : d.cell.targets) {
      if (t.mount.kind != MountKind::kObject || t.mount.name != object_name) continue;
      const Frame* tf = frames.Find(TargetFrameName(t.name));
      if (!tf) continue;
      const Pose& x = tf->parent_from_frame;
      const int ox = offset(tf->name);
      for (const auto& p : t.geometry.Points()) {
        const Eigen::Vector3d in_obj = x * p.position_m;
        Eigen::Matrix<double, 3, 6> jw, jx;
        jw.leftCols<3>() = -Skew(w.rotation * in_obj);
        jw.rightCols<3>() = Eigen::Matrix3d::Identity();
        const Eigen::Matrix3d r = w.rotation.toRotationMatrix();
        jx.leftCols<3>() = -r * Skew(x.rotation * p.position_m);
        jx.rightCols<3>() = r;
        out.push_back({tf->name + obj.name.substr(obj.name.find('@')) + ":point " + std::to_string(p.id),
                       w * in_obj, propagate({{ow, jw}, {ox, jx}})});
      }
    }
  }
  for (const Target& t : d.cell.targets) {
    if (t.mount.kind != MountKind::kWorld) continue;
    const Frame* tf = frames.Find(TargetFrameName(t.name));
    if (!tf) continue;
    const Pose& x = tf->parent_from_frame;
    for (const auto& p : t.geometry.Points()) {
      Eigen::Matrix<double, 3, 6> jx;
      jx.leftCols<3>() = -Skew(x.rotation * p.position_m);
      jx.rightCols<3>() = Eigen::Matrix3d::Identity();
      out.push_back({tf->name + ":point " + std::to_string(p.id), x * p.position_m,
                     propagate({{offset(tf->name), jx}})});
    }
  }
  return out;
}

}  // namespace cellcal
