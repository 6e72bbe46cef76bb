// Every unknown of a solve, registered once: its kind, its owner, its values, its ambient and tangent size,
// its manifold, its label, and how its tangent is reported. The frames' poses are registered for every solve;
// a residual family registers the unknowns it adds (the intrinsics when they are refined, a family's own
// kind). The Ceres problem, the normal equations, the covariance, the variance components, the
// cross-validation, the verdict and the result writer read this table; an unknown is looked up by (kind,
// owner).
#pragma once

#include <ceres/manifold.h>

#include <Eigen/Core>
#include <array>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "problems/cell_problem.h"
#include "problems/manifolds.h"
#include "problems/residuals.h"

namespace cellcal {

// What kind of unknown a block is: the built-in kinds below, or a residual family's own.
using ParameterKind = std::string;
inline const ParameterKind kPoseKind = "pose";                 // a frame's pose, owner: its FrameId index
inline const ParameterKind kIntrinsicsKind = "intrinsics";     // a camera's refined intrinsics, owner: camera
inline const ParameterKind kViewEffectKind = "view_effect";    // a view's own pose error, owner: its view
inline const ParameterKind kClockOffsetKind = "clock_offset";  // a camera's clock offset (s), owner: camera
inline const ParameterKind kKinematicsKind = "kinematics";     // the arm's DH corrections (m, rad), owner: 0

// One registered unknown.
struct ParameterBlock {
  ParameterKind kind;
  int owner = -1;     // the frame (poses), the camera (intrinsics), or what the registering family says
  std::string label;  // "camera/arm", "intrinsics/cam_0": for results and messages
  int ambient = 0;    // values
  // Per-snapshot blocks (flange and board poses) are eliminated by their snapshot's Schur complement; -1 for
  // a block every snapshot shares.
  int snapshot = -1;
  bool constant = false;  // held at its values: not an unknown of the problem
  // Its manifold in a new Ceres problem (the problem owns it); none: Euclidean.
  std::function<ceres::Manifold*()> new_manifold;
  // What is reported: the names of the reported rows ("rx" .. "tz", "fx" .. "tau_y", ...) and the Jacobian of
  // the reported values with respect to the tangent at `values` (rows x tangent size). None: the ambient
  // values, through the manifold's Plus.
  std::vector<std::string> row_names;
  std::function<Eigen::MatrixXd(const double* values, const ceres::Manifold* manifold)> reported_from_tangent;
  // The extent of the block's values in the table's storage.
  int offset = 0;
};

// The unknowns of a solve and their current values. Registration ends before a problem is built on it (the
// problem points into the values); a copy of the table holds values of its own.
class ParameterTable {
 public:
  // Registers a block with its starting values; returns its index. Throws std::logic_error for a (kind,
  // owner) registered twice or a wrong number of values.
  int Add(ParameterBlock block, const std::vector<double>& values);

  int size() const { return static_cast<int>(blocks_.size()); }
  const ParameterBlock& block(int index) const { return blocks_[index]; }
  const std::vector<ParameterBlock>& blocks() const { return blocks_; }
  double* data(int index) { return values_.data() + blocks_[index].offset; }
  const double* data(int index) const { return values_.data() + blocks_[index].offset; }
  std::vector<double> Values(int index) const;
  // The block of (kind, owner), if registered.
  std::optional<int> Find(const ParameterKind& kind, int owner) const;

  // The frames' poses (every frame of the problem is registered, index = FrameId index) and the cameras'
  // intrinsics: refined where registered, else `declared`.
  int PoseIndex(FrameId frame) const { return frame.index(); }
  double* pose(FrameId frame) { return data(frame.index()); }
  std::vector<Pose> Poses() const;
  std::vector<CameraIntrinsics> Intrinsics(const std::vector<CameraIntrinsics>& declared) const;
  // Values of every block registered in both tables are copied from `other`.
  void CopyValuesFrom(const ParameterTable& other);
  // The same blocks, held alike, at the same values.
  bool SameValues(const ParameterTable& other) const;
  // Holds a block at its values in the problems built on this table (or frees it again).
  void SetConstant(int index, bool constant) { blocks_[index].constant = constant; }

 private:
  std::vector<ParameterBlock> blocks_;
  std::vector<double> values_;
  std::map<std::pair<ParameterKind, int>, int> index_;  // (kind, owner) -> block
};

// The 18 entries of an intrinsics block: fx, fy, cx, cy (px) and the 14 distortion coefficients.
using IntrinsicsBlock = std::array<double, kIntrinsicsBlockSize>;
IntrinsicsBlock ToIntrinsicsBlock(const CameraIntrinsics& in);
CameraIntrinsics FromIntrinsicsBlock(const double* block, CameraIntrinsics in);

// Which components of a frame's pose the problem estimates: none for a constant frame; the robot's and the
// CAD prior's exactly known components are held.
PoseFreedom FrameFreedom(const CellProblem& problem, FrameId frame);

}  // namespace cellcal
