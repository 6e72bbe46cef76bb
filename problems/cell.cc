// Small helpers of the cell model: mount and frame names, lookups by name.
#include "problems/cell.h"

#include <Eigen/Eigenvalues>

namespace cellcal {

std::string Mount::ToString() const {
  switch (kind) {
    case MountKind::kWorld:
      return "world";
    case MountKind::kFlange:
      return "flange";
    case MountKind::kObject:
      return "object/" + name;
    case MountKind::kBoard:
      return "board/" + name;
  }
  return "?";
}

Dataset WithoutUnobservedSnapshots(Dataset d, std::vector<int>* dropped) {
  std::vector<char> seen(d.snapshots.size(), 0);
  for (const Observation& o : d.observations) seen[o.snapshot] = 1;
  std::vector<int> index(d.snapshots.size(), -1);
  std::vector<Snapshot> kept;
  for (size_t k = 0; k < d.snapshots.size(); ++k) {
    if (!seen[k]) {
      if (dropped) dropped->push_back(d.snapshots[k].id);
      continue;
    }
    index[k] = static_cast<int>(kept.size());
    kept.push_back(d.snapshots[k]);
  }
  if (kept.size() == d.snapshots.size()) return d;
  for (Observation& o : d.observations) o.snapshot = index[o.snapshot];
  d.snapshots = std::move(kept);
  return d;
}

bool IsCovariance(const Eigen::MatrixXd& m) {
  if (m.rows() != m.cols() || !m.allFinite()) return false;
  const double scale = std::max(m.diagonal().cwiseAbs().maxCoeff(), 1e-300);
  return (m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale &&
         Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues().minCoeff() >= -1e-9 * scale;
}

std::optional<Eigen::MatrixXd> IntrinsicsCovariance(const Camera& camera) {
  const int n = 4 + static_cast<int>(camera.intrinsics.distortion.size());
  if (const auto& s = camera.intrinsics_sigma) {
    Eigen::VectorXd sigma(n);
    sigma << s->focal_px, s->focal_px, s->center_px, s->center_px,
        Eigen::Map<const Eigen::VectorXd>(s->distortion.data(), static_cast<int>(s->distortion.size()));
    return Eigen::MatrixXd(sigma.cwiseAbs2().asDiagonal());
  }
  if (camera.intrinsics_covariance && camera.intrinsics_covariance->rows() == n)
    return camera.intrinsics_covariance;
  return std::nullopt;
}

Matrix6d DiagonalPoseCovariance(double sigma_rotation_rad, double sigma_translation_m) {
  Eigen::Matrix<double, 6, 1> v;
  v << Eigen::Vector3d::Constant(sigma_rotation_rad * sigma_rotation_rad),
      Eigen::Vector3d::Constant(sigma_translation_m * sigma_translation_m);
  return v.asDiagonal();
}

Matrix6d Robot::NoiseCovariance() const {
  return noise_covariance ? *noise_covariance
                          : DiagonalPoseCovariance(noise_rotation_rad, noise_translation_m);
}

namespace {
template <typename T, typename F>
int IndexOf(const std::vector<T>& v, F pred) {
  for (size_t i = 0; i < v.size(); ++i)
    if (pred(v[i])) return static_cast<int>(i);
  return -1;
}
}  // namespace

int Cell::CameraIndex(const std::string& name) const {
  return IndexOf(cameras, [&](const Camera& c) { return c.name == name; });
}
int Cell::TargetIndex(const std::string& name) const {
  return IndexOf(targets, [&](const Target& t) { return t.name == name; });
}
int Cell::SessionIndex(const std::string& name) const {
  return IndexOf(sessions, [&](const std::string& s) { return s == name; });
}
int Dataset::SnapshotIndex(int id) const {
  return IndexOf(snapshots, [&](const Snapshot& s) { return s.id == id; });
}

const char* FrameKindName(FrameKind kind) {
  switch (kind) {
    case FrameKind::kCamera:
      return "camera";
    case FrameKind::kHandEye:
      return "hand_eye";
    case FrameKind::kTarget:
      return "target";
    case FrameKind::kObject:
      return "object";
    case FrameKind::kFlange:
      return "flange";
    case FrameKind::kBoard:
      return "board";
  }
  return "?";
}

std::string CameraFrameName(const std::string& camera) { return "camera/" + camera; }
std::string TargetFrameName(const std::string& target) { return "target/" + target; }
std::string ObjectFrameName(const std::string& object, const std::string& session) {
  return "object/" + object + "@" + session;
}
std::string FlangeFrameName(int snapshot_id) { return "flange@" + std::to_string(snapshot_id); }
std::string BoardFrameName(const std::string& board, int snapshot_id) {
  return "board/" + board + "@" + std::to_string(snapshot_id);
}

const Frame* FrameSet::Find(const std::string& name) const {
  for (const Frame& f : frames)
    if (f.name == name) return &f;
  return nullptr;
}

}  // namespace cellcal
