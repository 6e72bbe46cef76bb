// The noise groups table and the built-in groups (see noise_groups.h).
#include "solver/noise_groups.h"

#include <cmath>
#include <stdexcept>

namespace cellcal {

int NoiseGroups::Add(NoiseGroup group) {
  if (Find(group.name)) throw std::logic_error("noise group registered twice: " + group.name);
  groups_.push_back(std::move(group));
  return size() - 1;
}

std::optional<int> NoiseGroups::Find(NoiseGroupKind kind, int camera) const {
  for (int g = 0; g < size(); ++g)
    if (groups_[g].kind == kind && groups_[g].camera == camera) return g;
  return std::nullopt;
}

std::optional<int> NoiseGroups::Find(const std::string& name) const {
  for (int g = 0; g < size(); ++g)
    if (groups_[g].name == name) return g;
  return std::nullopt;
}

namespace {

NoiseGroup CameraGroup(const Cell& cell, int camera, NoiseGroupKind kind, const std::string& what) {
  NoiseGroup g;
  g.kind = kind;
  g.name = "camera/" + cell.cameras[camera].name + what;
  g.unit = "px";
  g.camera = camera;
  g.model = NoiseGroup::Model::kCamera;
  const bool scenes = kind == NoiseGroupKind::kCameraStaticScenes;
  g.declared_sigma = [camera, scenes](const NoiseModel& declared) {
    const CameraNoise& n = declared.cameras[camera];
    return scenes ? n.persistent_px() : n.image_px;
  };
  return g;
}

// A factor group on the robot's covariance: its (i, i) entry's ratio to the declared one, applied to the
// rows and columns [first, first + count) (all six for the whole covariance, on its trace).
NoiseGroup RobotPart(NoiseGroupKind kind, const char* name, const char* unit, int first, int count) {
  NoiseGroup g;
  g.kind = kind;
  g.name = name;
  g.unit = unit;
  g.factor = [first, count](const NoiseModel& noise, const NoiseModel& declared) {
    if (count == 6)
      return declared.robot_covariance.trace() > 0
                 ? noise.robot_covariance.trace() / declared.robot_covariance.trace()
                 : 1.0;
    return declared.robot_covariance(first, first) > 0
               ? noise.robot_covariance(first, first) / declared.robot_covariance(first, first)
               : 1.0;
  };
  g.apply = [first, count](double factor, const NoiseModel& declared, NoiseModel* noise) {
    noise->robot_covariance.block(first, first, count, count) =
        declared.robot_covariance.block(first, first, count, count) * factor;
  };
  g.declared_sigma = [first, count](const NoiseModel& declared) {
    if (count == 6) return 1.0;
    const double sigma = std::sqrt(declared.robot_covariance(first, first));
    return first < 3 ? RadToDeg(sigma) : sigma * 1e3;
  };
  return g;
}

// A factor group on every target's CAD tolerance (rotation or translation), held as the scale on its sigmas.
NoiseGroup CadPart(NoiseGroupKind kind, const char* name, double NoiseModel::*scale) {
  NoiseGroup g;
  g.kind = kind;
  g.name = name;
  g.unit = "x";
  g.factor = [scale](const NoiseModel& noise, const NoiseModel&) { return noise.*scale * (noise.*scale); };
  g.apply = [scale](double factor, const NoiseModel&, NoiseModel* noise) {
    noise->*scale = std::sqrt(factor);
  };
  g.declared_sigma = [](const NoiseModel&) { return 1.0; };
  return g;
}

}  // namespace

NoiseGroup CameraPixelsGroup(const Cell& cell, int camera) {
  return CameraGroup(cell, camera, NoiseGroupKind::kCameraPixels, " pixels");
}

NoiseGroup CameraStaticScenesGroup(const Cell& cell, int camera) {
  return CameraGroup(cell, camera, NoiseGroupKind::kCameraStaticScenes, " static scenes (persistent part)");
}

NoiseGroup RobotRotationGroup() {
  return RobotPart(NoiseGroupKind::kRobotRotation, "robot rotation", "deg", 0, 3);
}

NoiseGroup RobotTranslationGroup() {
  return RobotPart(NoiseGroupKind::kRobotTranslation, "robot translation", "mm", 3, 3);
}

NoiseGroup RobotGroup() {
  return RobotPart(NoiseGroupKind::kRobot, "robot (factor on the declared covariance)", "x", 0, 6);
}

NoiseGroup CadRotationGroup() {
  return CadPart(NoiseGroupKind::kCadRotation, "marker placement rotation (factor on the CAD tolerance)",
                 &NoiseModel::cad_rotation_scale);
}

NoiseGroup CadTranslationGroup() {
  return CadPart(NoiseGroupKind::kCadTranslation,
                 "marker placement translation (factor on the CAD tolerance)",
                 &NoiseModel::cad_translation_scale);
}

NoiseGroup FactorGroup(const std::string& name, const std::string& unit, double declared_sigma) {
  NoiseGroup g;
  g.kind = NoiseGroupKind::kFactor;
  g.name = name;
  g.unit = unit;
  g.factor = [name](const NoiseModel& noise, const NoiseModel&) { return noise.Factor(name); };
  g.apply = [name](double factor, const NoiseModel&, NoiseModel* noise) { noise->factors[name] = factor; };
  g.declared_sigma = [declared_sigma](const NoiseModel&) { return declared_sigma; };
  return g;
}

}  // namespace cellcal
