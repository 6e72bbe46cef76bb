// Implementation of the noise model and the per-frame noise measurement (see noise.h).
#include "solver/noise.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace cellcal {

double CameraNoise::persistent_px() const {
  if (static_persistent_px) return *static_persistent_px;
  return std::sqrt(std::max(0.0, image_px * image_px - frame_px * frame_px));
}

double CameraNoise::ViewVariance(double w) const {
  return image_px * image_px + oblique_px * oblique_px * (w - 1.0);
}

double CameraNoise::MeanVariance(int n, double w) const {
  if (n <= 1 && !static_persistent_px) return ViewVariance(w);
  const double p = persistent_px();
  return p * p + static_oblique_px * static_oblique_px * (w - 1.0) + frame_px * frame_px / std::max(n, 1);
}

NoiseModel NoiseModel::Declared(const Cell& cell) {
  NoiseModel m;
  for (const Camera& c : cell.cameras)
    m.cameras.push_back({c.pixel_noise_px, 0.0, 0.0, std::nullopt, 0.0, c.pixel_noise_learned});
  if (cell.robot.present) m.robot_covariance = cell.robot.NoiseCovariance();
  return m;
}

double NoiseModel::Foreshortening(double c) const {
  if (!obliquity) return 1.0;
  const double f = 1.0 / std::max(std::abs(c), kMinObliquityCosine);
  return f * f;
}

bool CameraNoise::operator==(const CameraNoise& o) const {
  return image_px == o.image_px && oblique_px == o.oblique_px && frame_px == o.frame_px &&
         static_persistent_px == o.static_persistent_px && static_oblique_px == o.static_oblique_px &&
         undeclared == o.undeclared;
}

bool NoiseModel::operator==(const NoiseModel& o) const {
  return cameras == o.cameras && robot_covariance == o.robot_covariance &&
         cad_rotation_scale == o.cad_rotation_scale && cad_translation_scale == o.cad_translation_scale &&
         factors == o.factors && obliquity == o.obliquity;
}

double NoiseModel::Factor(const std::string& group) const {
  const auto f = factors.find(group);
  return f == factors.end() ? 1.0 : f->second;
}

Matrix6d NoiseModel::CadCovariance(const Target& t) const {
  return DiagonalPoseCovariance(t.prior_sigma_rotation_rad * cad_rotation_scale,
                                t.prior_sigma_translation_m * cad_translation_scale);
}

std::vector<long> MeasureFrameNoise(const CellProblem& cp,
                                    const std::vector<char>& dropped,
                                    NoiseModel* noise) {
  std::vector<double> sum_squares(cp.num_cameras(), 0.0);
  std::vector<long> dof(cp.num_cameras(), 0);
  for (const StaticScene& scene : cp.static_scenes()) {
    if (scene.views.size() < 2) continue;
    std::map<int, std::vector<Eigen::Vector2d>> by_point;
    for (int v : scene.views)
      for (int i = cp.views()[v].first; i < cp.views()[v].end; ++i)
        if (dropped.empty() || !dropped[i])
          by_point[cp.observations()[i].point].emplace_back(cp.observations()[i].u_px,
                                                            cp.observations()[i].v_px);
    for (const auto& [id, pixels] : by_point) {
      if (pixels.size() < 2) continue;
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (const auto& p : pixels) mean += p;
      mean /= static_cast<double>(pixels.size());
      for (const auto& p : pixels) sum_squares[scene.camera] += (p - mean).squaredNorm();
      dof[scene.camera] += 2 * (static_cast<long>(pixels.size()) - 1);
    }
  }
  for (int c = 0; c < cp.num_cameras(); ++c) {
    CameraNoise& n = noise->cameras[c];
    // With too few repeats it is not measured; under the declared model it cannot exceed the whole.
    const double measured = dof[c] >= 10 ? std::sqrt(sum_squares[c] / dof[c]) : 0.0;
    n.frame_px = n.static_persistent_px ? measured : std::min(measured, n.image_px);
  }
  return dof;
}

double ViewForeshortening(const CellProblem& cp,
                          const TargetView& v,
                          const std::vector<Pose>& poses,
                          const NoiseModel& noise) {
  if (!noise.obliquity) return 1.0;
  const auto normal = cp.cell().targets[v.target].geometry.FrontNormal();
  if (!normal) return 1.0;
  const Pose camera_from_target =
      WorldFrom(v.camera_chain, poses).Inverse() * WorldFrom(v.target_chain, poses);
  const Eigen::Vector3d centre = camera_from_target * cp.PointInTarget(v.first);
  if (!(centre.norm() > 0)) return 1.0;
  return noise.Foreshortening(-(camera_from_target.rotation * *normal).dot(centre.normalized()));
}

}  // namespace cellcal
