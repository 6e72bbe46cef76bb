// Implementation of the pose and intrinsics manifolds (see manifolds.h).
#include "problems/manifolds.h"

#include <ceres/product_manifold.h>
#include <glog/logging.h>

#include <algorithm>

namespace cellcal {

int PoseFreedom::TangentSize() const {
  return (rotation ? 3 : 0) + static_cast<int>(std::count(translation.begin(), translation.end(), true));
}

std::vector<int> PoseFreedom::Axes() const {
  std::vector<int> axes;
  if (rotation) axes = {0, 1, 2};
  for (int i = 0; i < 3; ++i)
    if (translation[i]) axes.push_back(3 + i);
  return axes;
}

PoseFreedom FreedomFromCovariance(const Matrix6d& covariance) {
  PoseFreedom f;
  f.rotation = covariance.diagonal().head<3>().maxCoeff() > 0;
  for (int i = 0; i < 3; ++i) f.translation[i] = covariance(3 + i, 3 + i) > 0;
  return f;
}

ceres::Manifold* NewPoseManifold(const PoseFreedom& f) {
  CHECK(!f.None()) << "a pose with no free component is a constant block, not a manifold";
  std::vector<int> held_translation;
  for (int i = 0; i < 3; ++i)
    if (!f.translation[i]) held_translation.push_back(i);
  if (f.rotation && held_translation.empty())
    return new ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<3>>();
  if (f.rotation)
    return new ceres::ProductManifold<ceres::QuaternionManifold, ceres::SubsetManifold>(
        ceres::QuaternionManifold(), ceres::SubsetManifold(3, held_translation));
  return new ceres::ProductManifold<ceres::SubsetManifold, ceres::SubsetManifold>(
      ceres::SubsetManifold(4, {0, 1, 2, 3}), ceres::SubsetManifold(3, held_translation));
}

IntrinsicsManifold::IntrinsicsManifold(std::vector<int> held, bool tie_aspect_ratio, double ratio)
    : tie_(tie_aspect_ratio), ratio_(ratio) {
  for (int i = 0; i < 18; ++i) {
    const bool is_held = std::find(held.begin(), held.end(), i) != held.end();
    if (is_held || (tie_ && i == 0)) continue;
    free_.push_back(i);
  }
  // fx follows fy, so fy must move.
  if (tie_)
    CHECK(std::find(free_.begin(), free_.end(), 1) != free_.end()) << "fy held with a tied aspect ratio";
}

bool IntrinsicsManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  std::copy(x, x + 18, x_plus_delta);
  for (size_t j = 0; j < free_.size(); ++j) {
    x_plus_delta[free_[j]] += delta[j];
    if (tie_ && free_[j] == 1) x_plus_delta[0] += ratio_ * delta[j];
  }
  return true;
}

bool IntrinsicsManifold::PlusJacobian(const double*, double* jacobian) const {
  const int t = TangentSize();
  std::fill(jacobian, jacobian + 18 * t, 0.0);
  for (int j = 0; j < t; ++j) {
    jacobian[free_[j] * t + j] = 1.0;
    if (tie_ && free_[j] == 1) jacobian[0 * t + j] = ratio_;
  }
  return true;
}

bool IntrinsicsManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  for (size_t j = 0; j < free_.size(); ++j) y_minus_x[j] = y[free_[j]] - x[free_[j]];
  return true;
}

bool IntrinsicsManifold::MinusJacobian(const double*, double* jacobian) const {
  const int t = TangentSize();
  std::fill(jacobian, jacobian + 18 * t, 0.0);
  for (int j = 0; j < t; ++j) jacobian[j * 18 + free_[j]] = 1.0;
  return true;
}

}  // namespace cellcal
