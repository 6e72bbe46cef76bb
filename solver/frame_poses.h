// Resolves the pose of every camera and target at every snapshot from a frame set (truth or result), and
// evaluates reprojection residuals of a dataset's observations under it. This is the chain of MODEL.md:
// camera_from_target = (world_from_mount(c,k) * mount_from_camera)^-1 * world_from_mount(t,k) *
// mount_from_target.
#pragma once

#include <Eigen/Core>
#include <string>
#include <unordered_map>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

class FramePoses {
 public:
  // Throws std::invalid_argument naming the frames the dataset needs and `frames` lacks.
  FramePoses(const Dataset& dataset, const FrameSet& frames);

  Pose WorldFromMount(const Mount& mount, int snapshot_index) const;
  Pose WorldFromCamera(int camera, int snapshot_index) const;
  Pose WorldFromTarget(int target, int snapshot_index) const;

 private:
  const Pose& Get(const std::string& name) const;
  const Dataset& dataset_;
  std::unordered_map<std::string, Pose> poses_;
};

// observed - predicted (pixels), one entry per observation; NaN where the point projects behind the camera.
std::vector<Eigen::Vector2d> ReprojectionResiduals(const Dataset& dataset, const FramePoses& poses);

}  // namespace cellcal
