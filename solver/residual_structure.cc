// Implementation of the residual-structure test (see residual_structure.h): per tested view, the whitened
// residuals projected on the six directions a perturbation of the target's pose in the camera frame moves
// its corners along; per camera, their sum against its chi-square and the lag-one correlation of the fits.
#include "solver/residual_structure.h"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "problems/pose_jacobians.h"
#include "problems/statistics.h"
#include "solver/model_residuals.h"

namespace cellcal {
namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

// One view's fit: the whitened part it explains, the corners' RMS shift along it (px), the perturbation
// (rotation rad, translation m) and the same whitened by its information (unit variance under noise).
struct ViewFit {
  bool ok = false;
  int points = 0;
  double statistic = 0, shift_px2 = 0;
  Vector6 delta = Vector6::Zero(), white = Vector6::Zero();
  Vector6 noise_variance = Vector6::Zero();  // of `delta`, from independent pixel noise alone
};

ViewFit FitView(const CellProblem& cp,
                const TargetView& view,
                const std::vector<Pose>& poses,
                const Pose& correction,
                const CameraIntrinsics& in,
                double sigma_px,
                const std::vector<char>& dropped) {
  const Pose camera_from_target =
      WorldFrom(view.camera_chain, poses).Inverse() * WorldFrom(view.target_chain, poses) * correction;
  const Eigen::Vector4d fc = in.FocalAndCenter();
  Matrix6 info = Matrix6::Zero();
  Vector6 score = Vector6::Zero();
  ViewFit fit;
  // The perturbation turns the target about the view's centre, in the target's axes, as the view-effect
  // family's does.
  const Eigen::Vector3d centroid = ViewCentre(cp, view);
  const Eigen::Matrix3d rotation = camera_from_target.rotation.toRotationMatrix();
  std::vector<Eigen::Matrix<double, 2, 6>> rows;
  for (int i = view.first; i < view.end; ++i) {
    if (dropped[i]) continue;
    const Eigen::Vector3d p = cp.PointInTarget(i);
    const Eigen::Vector3d pc = camera_from_target * p;
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> d_point;
    if (!ProjectPointWithJacobians(fc.data(), in.distortion.data(), static_cast<int>(in.distortion.size()),
                                   pc, &uv, &d_point, nullptr))
      continue;
    const Observation& o = cp.observations()[i];
    const Eigen::Vector2d e = (uv - Eigen::Vector2d(o.u_px, o.v_px)) / sigma_px;
    Eigen::Matrix<double, 3, 6> d_perturbed;
    d_perturbed << -rotation * CrossProductMatrix(p - centroid), rotation;
    const Eigen::Matrix<double, 2, 6> a = d_point * d_perturbed / sigma_px;
    info += a.transpose() * a;
    score += a.transpose() * e;
    rows.push_back(a);
    ++fit.points;
  }
  if (fit.points < 4) return fit;
  const Eigen::LLT<Matrix6> llt(info);
  if (llt.info() != Eigen::Success) return fit;
  fit.delta = llt.solve(score);
  fit.statistic = score.dot(fit.delta);
  fit.white = llt.matrixU() * fit.delta;
  fit.noise_variance = llt.solve(Matrix6::Identity()).diagonal();
  for (const auto& a : rows) fit.shift_px2 += (a * fit.delta).squaredNorm() * sigma_px * sigma_px;
  fit.ok = std::isfinite(fit.statistic);
  return fit;
}

// The lag-one correlation of a camera's whitened fits over consecutive snapshots.
double TemporalCorrelation(const std::map<int, Vector6>& by_snapshot, int* pairs) {
  double cross = 0, a2 = 0, b2 = 0;
  *pairs = 0;
  for (const auto& [snapshot, white] : by_snapshot) {
    const auto next = by_snapshot.find(snapshot + 1);
    if (next == by_snapshot.end()) continue;
    cross += white.dot(next->second), a2 += white.squaredNorm(), b2 += next->second.squaredNorm();
    ++*pairs;
  }
  if (*pairs < 5 || !(a2 > 0 && b2 > 0)) return std::numeric_limits<double>::quiet_NaN();
  return cross / std::sqrt(a2 * b2);
}

}  // namespace

std::vector<int> SharedErrorViews(const CellProblem& cp) {
  std::map<std::pair<int, int>, std::set<int>> cameras_on_mount;  // (snapshot, mount frame) -> cameras
  auto qualifies = [&](const TargetView& v) {
    const FrameId mount = v.target_chain.mount;
    return v.scene < 0 && !v.SharesMount() && !mount.IsWorld() && cp.frame(mount).per_snapshot();
  };
  for (const TargetView& v : cp.views())
    if (qualifies(v))
      cameras_on_mount[{cp.images()[v.image].snapshot, v.target_chain.mount.index()}].insert(
          cp.images()[v.image].camera);
  std::vector<int> out;
  for (size_t i = 0; i < cp.views().size(); ++i) {
    const TargetView& v = cp.views()[i];
    if (qualifies(v) &&
        cameras_on_mount[{cp.images()[v.image].snapshot, v.target_chain.mount.index()}].size() >= 2)
      out.push_back(static_cast<int>(i));
  }
  return out;
}

std::vector<CameraResidualStructure> MeasureResidualStructure(const CellProblem& cp,
                                                              const ParameterTable& values,
                                                              const std::vector<CameraIntrinsics>& intrinsics,
                                                              const NoiseModel& noise,
                                                              const std::vector<char>& dropped) {
  const int n = cp.num_cameras();
  std::vector<CameraResidualStructure> sums(n);
  std::vector<double> shift2(n, 0.0), points(n, 0.0);
  std::vector<Vector6> delta2(n, Vector6::Zero()), noise2(n, Vector6::Zero());
  std::vector<std::map<int, Vector6>> by_snapshot(n);
  const std::vector<Pose> poses = values.Poses(), corrections = ViewCorrections(cp, values);
  for (int v : SharedErrorViews(cp)) {
    const TargetView& view = cp.views()[v];
    const Image& image = cp.images()[view.image];
    const int c = image.camera;
    const double sigma = std::sqrt(noise.cameras[c].ViewVariance(ViewForeshortening(cp, view, poses, noise)));
    const ViewFit fit = FitView(cp, view, poses, corrections[v], intrinsics[c], sigma, dropped);
    if (!fit.ok) continue;
    CameraResidualStructure& s = sums[c];
    ++s.views;
    s.statistic += fit.statistic;
    shift2[c] += fit.shift_px2;
    points[c] += fit.points;
    delta2[c] += fit.delta.cwiseAbs2();
    noise2[c] += fit.noise_variance;
    // Several targets of one mount: their sum (a new entry starts at zero: Eigen does not initialise).
    by_snapshot[c].emplace(image.snapshot, Vector6::Zero()).first->second += fit.white;
  }
  std::vector<CameraResidualStructure> out;
  for (int c = 0; c < n; ++c) {
    CameraResidualStructure s = sums[c];
    if (s.views < 5) continue;
    s.camera = c;
    s.dof = 6.0 * s.views;
    s.ratio = s.statistic / s.dof;
    s.threshold = ChiSquareQuantile(0.999, s.dof);
    s.shared_rms_px = std::sqrt(shift2[c] / points[c]);
    // The fits' spread less what the pixel noise puts into them (a view's depth is poorly fitted), at least
    // a twentieth of it.
    auto spread = [&](int first) {
      const double raw = delta2[c].segment<3>(first).sum(), noise_share = noise2[c].segment<3>(first).sum();
      return std::sqrt(std::max(raw - noise_share, 0.05 * raw) / (3.0 * s.views));
    };
    s.rotation_rms_rad = spread(0);
    s.translation_rms_m = spread(3);
    s.temporal_correlation = TemporalCorrelation(by_snapshot[c], &s.consecutive_pairs);
    s.significant = s.statistic > s.threshold && s.ratio > kSharedErrorRatio;
    out.push_back(s);
  }
  return out;
}

std::optional<SystematicViewEffects> TestViewEffects(const CellProblem& cp,
                                                     const ParameterTable& values,
                                                     int camera) {
  const std::vector<Pose> poses = values.Poses();
  std::vector<Eigen::Vector3d> where, shift;
  for (int v : SharedErrorViews(cp)) {
    const TargetView& view = cp.views()[v];
    if (cp.images()[view.image].camera != camera) continue;
    const auto block = values.Find(kViewEffectKind, v);
    if (!block) continue;
    const Pose camera_from_target =
        WorldFrom(view.camera_chain, poses).Inverse() * WorldFrom(view.target_chain, poses);
    const double* e = values.data(*block);
    where.push_back(camera_from_target * ViewCentre(cp, view));
    shift.push_back(camera_from_target.rotation * Eigen::Vector3d(e[4], e[5], e[6]));
  }
  const int n = static_cast<int>(where.size());
  if (n < 10) return std::nullopt;
  // Each component of the shift on [1, x, y, z] of the centre, against the mean alone.
  Eigen::MatrixXd design(n, 4);
  Eigen::MatrixXd y(n, 3);
  for (int i = 0; i < n; ++i) {
    design.row(i) << 1.0, where[i].transpose();
    y.row(i) = shift[i].transpose();
  }
  const Eigen::MatrixXd coefficients = design.colPivHouseholderQr().solve(y);
  const double rss1 = (y - design * coefficients).squaredNorm();
  const double rss0 = (y.rowwise() - y.colwise().mean()).squaredNorm();
  SystematicViewEffects out;
  out.camera = camera, out.views = n;
  const double dof = 3.0 * n - 12.0;
  out.f_statistic = rss1 > 0 ? ((rss0 - rss1) / 9.0) / (rss1 / dof) : 0.0;
  out.depth_slope = coefficients(3, 2);
  out.systematic = out.f_statistic > kSystematicF;
  return out;
}

std::string SystematicViewEffects::Describe(const std::string& camera_name) const {
  char text[400];
  std::snprintf(
      text, sizeof(text),
      "camera %s: its views' shared errors are systematic, not random: they grow with where the target "
      "is in its view (F = %.0f over %d views; along the depth %+.2f %% of the distance, about a focal "
      "length off by as much): its intrinsics or lens model do not fit",
      camera_name.c_str(), f_statistic, views, 100.0 * depth_slope);
  return text;
}

std::string CameraResidualStructure::Describe(const std::string& camera_name) const {
  char text[400];
  std::snprintf(text, sizeof(text),
                "camera %s: its %d views of the moving target share errors that independent pixel noise does "
                "not explain: the part a small pose shift of each view fits is %.1fx what noise gives "
                "(%.2f px RMS per corner, %.3f deg / %.2f mm per axis)",
                camera_name.c_str(), views, ratio, shared_rms_px, rotation_rms_rad * 180.0 / M_PI,
                translation_rms_m * 1e3);
  std::string out = text;
  if (std::isfinite(temporal_correlation) && temporal_correlation > 0.5) {
    std::snprintf(text, sizeof(text),
                  ", correlated from one snapshot to the next (%.2f): a clock offset or a rolling shutter",
                  temporal_correlation);
    out += text;
  }
  return out;
}

}  // namespace cellcal
