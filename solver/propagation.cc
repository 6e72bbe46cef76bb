// Propagation of the static covariance to the points users act on (see covariance.h): object origins, target
// corners on objects and on the world, and points given in the objects' frames.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>

#include "solver/covariance.h"

namespace cellcal {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

using PointJacobian = Eigen::Matrix<double, 3, 6>;

// d(world_from_frame * q) / d[rotation, translation] of the frame's pose, both perturbed in the parent.
PointJacobian PointInParentJacobian(const Pose& parent_from_frame, const Eigen::Vector3d& q) {
  PointJacobian j;
  j.leftCols<3>() = -Skew(parent_from_frame.rotation * q);
  j.rightCols<3>() = Eigen::Matrix3d::Identity();
  return j;
}

}  // namespace

Eigen::Vector3d PointUncertainty::sigma_mm() const { return covariance.diagonal().cwiseSqrt() * 1e3; }

Eigen::Vector3d PointUncertainty::ellipsoid95_semi_axes_mm() const {
  // sqrt of the chi-square 95 % quantile with 3 degrees of freedom (7.8147).
  Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvalues().cwiseMax(0.0);
  std::sort(ev.data(), ev.data() + 3, std::greater<double>());
  return ev.cwiseSqrt() * std::sqrt(7.814727903251178) * 1e3;
}

std::vector<PointUncertainty> PropagateToPoints(const CellProblem& cp,
                                                const std::vector<Pose>& poses,
                                                const CovarianceReport& cov,
                                                const std::vector<Eigen::Vector3d>& points_in_object) {
  std::vector<PointUncertainty> out;
  // A frame's first row in the joint static covariance; -1 for a frame without one (held, or per snapshot).
  auto offset = [&](FrameId f) {
    const ParameterCovariance* p = cov.Find(kPoseKind, f.index());
    return p ? p->offset : -1;
  };
  // Covariance of p = f(blocks) given its Jacobians (3x6) with respect to the listed blocks.
  auto propagate = [&](const std::vector<std::pair<int, PointJacobian>>& parts) {
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    for (const auto& [oa, ja] : parts)
      for (const auto& [ob, jb] : parts) {
        if (oa < 0 || ob < 0) continue;
        c += ja * cov.static_covariance.block<6, 6>(oa, ob) * jb.transpose();
      }
    return c;
  };
  const Cell& cell = cp.cell();
  for (int i = 0; i < cp.num_frames(); ++i) {
    const FrameInfo& obj = cp.frame(FrameId(i));
    if (obj.kind != FrameKind::kObject) continue;
    const Pose& w = poses[i];
    const int ow = offset(FrameId(i));
    auto world_point = [&](const Eigen::Vector3d& q, const std::string& label) {
      out.push_back({label, w * q, propagate({{ow, PointInParentJacobian(w, q)}})});
    };
    world_point(Eigen::Vector3d::Zero(), obj.name + ":origin");
    for (size_t p = 0; p < points_in_object.size(); ++p)
      world_point(points_in_object[p], obj.name + ":point " + std::to_string(p));
    for (int t = 0; t < cp.num_targets(); ++t) {
      const Target& target = cell.targets[t];
      const auto tf = cp.TargetFrame(t);
      if (target.mount.kind != MountKind::kObject || cp.MountIndex(target.mount) != obj.object || !tf)
        continue;
      const Pose& x = poses[tf->index()];
      const Eigen::Matrix3d r = w.rotation.toRotationMatrix();
      for (const TargetPoint& p : cp.TargetPoints(t)) {
        const Eigen::Vector3d in_object = x * p.position_m;
        PointJacobian jx;
        jx.leftCols<3>() = -r * Skew(x.rotation * p.position_m);
        jx.rightCols<3>() = r;
        out.push_back({TargetFrameName(target.name) + "@" + cell.sessions[obj.session] + ":point " +
                           std::to_string(p.id),
                       w * in_object,
                       propagate({{ow, PointInParentJacobian(w, in_object)}, {offset(*tf), jx}})});
      }
    }
  }
  for (int t = 0; t < cp.num_targets(); ++t) {
    const Target& target = cell.targets[t];
    const auto tf = cp.TargetFrame(t);
    if (target.mount.kind != MountKind::kWorld || !tf) continue;
    const Pose& x = poses[tf->index()];
    for (const TargetPoint& p : cp.TargetPoints(t))
      out.push_back({TargetFrameName(target.name) + ":point " + std::to_string(p.id), x * p.position_m,
                     propagate({{offset(*tf), PointInParentJacobian(x, p.position_m)}})});
  }
  return out;
}

}  // namespace cellcal
