// The noise groups of a solve as a table: one row per group (its kind, name and unit, and how its variance is
// estimated and applied to the noise model), registered by the residual family whose rows belong to it. A
// residual row names its group by its index in this table; the variance components iterate the table.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "solver/noise.h"

namespace cellcal {

struct NoiseGroup {
  NoiseGroupKind kind = NoiseGroupKind::kFactor;
  std::string name;  // "camera/arm pixels", "robot rotation", ...
  std::string unit;  // "px", "deg", "mm", "x" (a factor on the declared covariance)
  int camera = -1;   // camera groups
  // How the variance is estimated: a camera's two-part step (base and oblique part, on the camera's noise),
  // or a factor on the declared variances of the group's rows.
  enum class Model { kCamera, kFactor };
  Model model = Model::kFactor;
  // kFactor: the factor the noise model holds (1 = as declared), how a new one is applied, and the declared
  // 1-sigma in `unit` that a factor scales by its square root for reports.
  std::function<double(const NoiseModel& noise, const NoiseModel& declared)> factor;
  std::function<void(double factor, const NoiseModel& declared, NoiseModel* noise)> apply;
  std::function<double(const NoiseModel& declared)> declared_sigma;
};

class NoiseGroups {
 public:
  // Registers a group; returns its index. Throws std::logic_error for a name registered twice.
  int Add(NoiseGroup group);
  int size() const { return static_cast<int>(groups_.size()); }
  const NoiseGroup& operator[](int index) const { return groups_[index]; }
  std::optional<int> Find(NoiseGroupKind kind, int camera = -1) const;
  std::optional<int> Find(const std::string& name) const;

 private:
  std::vector<NoiseGroup> groups_;
};

// The built-in groups. A camera's pixels in views of its own and in static scenes (the persistent part of a
// static scene's repeated detections) are two groups: their errors differ in kind.
NoiseGroup CameraPixelsGroup(const Cell& cell, int camera);
NoiseGroup CameraStaticScenesGroup(const Cell& cell, int camera);
// The robot's reported poses: rotation and translation apart when its covariance is diagonal, else one
// factor on the whole.
NoiseGroup RobotRotationGroup();
NoiseGroup RobotTranslationGroup();
NoiseGroup RobotGroup();
// The markers' placement on their CAD offsets: factors on every target's declared tolerance.
NoiseGroup CadRotationGroup();
NoiseGroup CadTranslationGroup();
// A family's own group: a factor on its rows' declared variances, held in the noise model under `name`;
// `declared_sigma` in `unit` for reports.
NoiseGroup FactorGroup(const std::string& name, const std::string& unit, double declared_sigma);

}  // namespace cellcal
