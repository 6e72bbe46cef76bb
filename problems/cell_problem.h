// The typed, indexed form of a dataset that every stage of the engine shares: the initialiser, the problem
// builder, the covariance, the statistics, the baseline and the renderer. Built once from a Dataset, it gives
// every frame of the cell an id (names stay labels for results and messages, never parsed), resolves each
// camera's and each target's mount chain at every snapshot once, groups the observations by image and by
// target view, indexes every target's points, and groups the views of one static scene (a fixed camera, a
// static target, one session) whose pixels repeat from snapshot to snapshot (MODEL.md).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

// Index of a frame of a CellProblem; the default value stands for the world frame itself.
class FrameId {
 public:
  constexpr FrameId() = default;
  constexpr explicit FrameId(int index) : index_(index) {}
  constexpr bool IsWorld() const { return index_ < 0; }
  constexpr int index() const { return index_; }
  constexpr bool operator==(const FrameId& o) const { return index_ == o.index_; }
  constexpr bool operator!=(const FrameId& o) const { return index_ != o.index_; }
  constexpr bool operator<(const FrameId& o) const { return index_ < o.index_; }

 private:
  int index_ = -1;
};
inline constexpr FrameId kWorldFrame{};

// One frame: a camera's extrinsics or hand-eye, a target's offset on its mount, an object's pose in a
// session, a flange or board pose at a snapshot. Which of the indices is set depends on `kind`.
struct FrameInfo {
  FrameKind kind = FrameKind::kCamera;
  std::string name;           // label for results and messages (cell.h *FrameName); never parsed
  Mount parent;               // the frame its pose is expressed in: world, flange, object/NAME, board/NAME
  int camera = -1;            // kCamera, kHandEye
  int target = -1;            // kTarget
  int object = -1;            // kObject (with session)
  int board = -1;             // kBoard (with snapshot)
  int session = -1;           // kObject
  int snapshot = -1;          // kFlange, kBoard: the snapshot index
  bool constant = false;      // held at `given`: a fixed camera, a fixed offset, an exact robot
  std::optional<Pose> given;  // the dataset's value: a measured flange pose, a camera guess, a CAD offset
  bool per_snapshot() const { return snapshot >= 0; }
};

// world_from_X of a camera or target at one snapshot: world_from_mount * mount_from_X. `mount` is the world
// for a global camera or a world target, else the flange, object or board frame of that snapshot.
struct MountChain {
  FrameId mount;
  FrameId frame;
};

// World pose of a chain under frame poses indexed by FrameId; the one place chains are composed (the
// residuals compose the same chain on parameter blocks).
Pose WorldFrom(const MountChain& chain, const std::vector<Pose>& poses);

// The points of one target seen in one image: observations [first, end) of the problem's dataset.
struct TargetView {
  int image = 0;
  int target = 0;
  MountChain camera_chain, target_chain;
  int first = 0, end = 0;
  int scene = -1;  // the static scene this view belongs to, or -1
  int size() const { return end - first; }
  // The camera and the target are on the same per-snapshot mount (the arm camera seeing a tool target): the
  // mount cancels out of camera_from_target.
  bool SharesMount() const {
    return !camera_chain.mount.IsWorld() && camera_chain.mount == target_chain.mount;
  }
};

// One image: what one camera saw at one snapshot; views [first_view, end_view) and observations [first, end).
struct Image {
  int snapshot = 0, camera = 0;
  int first_view = 0, end_view = 0;
  int first = 0, end = 0;
};

// The views of one static scene: a camera on the world seeing a target on the world or on an object, in one
// session. Every one of them shows the same picture; its corner errors repeat (MODEL.md).
struct StaticScene {
  int camera = 0, target = 0, session = 0;
  std::vector<int> views;
};

class CellProblem {
 public:
  // Which frames the problem has: those the observations need (the unknowns of a solve; a target nothing
  // observes is left out), or every frame the cell and its snapshots define (truth files, the simulator).
  enum class Frames { kObserved, kAll };

  // Sorts the observations by snapshot, camera, target and point, and builds the index. Throws InputError
  // when an observation names a point its target does not have, or the same point twice in one image.
  explicit CellProblem(Dataset dataset, Frames frames = Frames::kObserved);
  static std::shared_ptr<const CellProblem> Make(Dataset dataset, Frames frames = Frames::kObserved);

  const Dataset& dataset() const { return dataset_; }
  const Cell& cell() const { return dataset_.cell; }
  const std::vector<Observation>& observations() const { return dataset_.observations; }
  int num_observations() const { return static_cast<int>(dataset_.observations.size()); }
  int num_snapshots() const { return static_cast<int>(dataset_.snapshots.size()); }
  int num_cameras() const { return static_cast<int>(dataset_.cell.cameras.size()); }
  int num_targets() const { return static_cast<int>(dataset_.cell.targets.size()); }

  const std::vector<FrameInfo>& frames() const { return frames_; }
  const FrameInfo& frame(FrameId id) const;
  int num_frames() const { return static_cast<int>(frames_.size()); }
  // A frame by its label (results and truth files name frames); nullopt when the problem has none of that
  // name.
  std::optional<FrameId> FindFrame(const std::string& name) const;

  // Frames by what they stand for; std::nullopt where the problem has no such frame (an unobserved target).
  FrameId CameraFrame(int camera) const;
  std::optional<FrameId> TargetFrame(int target) const;
  std::optional<FrameId> ObjectFrame(int object, int session) const;
  std::optional<FrameId> FlangeFrame(int snapshot) const;
  std::optional<FrameId> BoardFrame(int board, int snapshot) const;
  // The frame a mount stands for at a snapshot (the world frame for the world).
  std::optional<FrameId> MountFrame(const Mount& mount, int snapshot) const;
  // The chains of a camera and of a target at a snapshot; the target must have a frame.
  MountChain CameraChain(int camera, int snapshot) const;
  MountChain TargetChain(int target, int snapshot) const;

  const std::vector<Image>& images() const { return images_; }
  const std::vector<TargetView>& views() const { return views_; }
  const std::vector<StaticScene>& static_scenes() const { return scenes_; }

  // Index of the object or board named by a mount in the cell (-1 for world and flange).
  int MountIndex(const Mount& mount) const;

  // Target points: position of observation i's point in its target frame; every point of a target by slot.
  const Eigen::Vector3d& PointInTarget(int observation) const;
  const std::vector<TargetPoint>& TargetPoints(int target) const { return target_points_[target]; }

  // Frame poses from a frame set (a truth or result file) by label; throws InputError naming the frames the
  // set lacks. Frames the set has but the problem does not are ignored.
  std::vector<Pose> PosesFrom(const FrameSet& frames) const;
  // The frames with their poses, labelled for output; covariances are added by the caller.
  FrameSet ToFrameSet(const std::vector<Pose>& poses) const;
  // The dataset's own values: `given` where there is one, the identity elsewhere.
  std::vector<Pose> GivenPoses() const;

 private:
  FrameId AddFrame(FrameInfo info);
  void IndexObservations();
  void FindStaticScenes();

  Dataset dataset_;
  std::vector<FrameInfo> frames_;
  std::vector<int> camera_frame_, target_frame_;  // per camera / target; -1 when absent
  std::vector<std::vector<int>> object_frame_;    // [object][session]
  std::vector<int> flange_frame_;                 // per snapshot
  std::vector<std::vector<int>> board_frame_;     // [board][snapshot]
  std::vector<int> target_mount_index_;           // per target: object or board index, -1 otherwise
  std::vector<int> camera_mount_index_;
  std::vector<std::vector<TargetPoint>> target_points_;  // per target, ids ascending
  std::vector<int> point_slot_;                          // per observation: index into its target's points
  std::vector<Image> images_;
  std::vector<TargetView> views_;
  std::vector<StaticScene> scenes_;
};

// observed - predicted pixels (px) of every observation under frame poses and per-camera intrinsics; NaN
// where the point projects behind its camera. `view_corrections` (per view, when given): a pose each view's
// camera_from_target is multiplied by on the target side (a clock offset's motion, a view's own effect).
std::vector<Eigen::Vector2d> ReprojectionErrors(const CellProblem& problem,
                                                const std::vector<Pose>& poses,
                                                const std::vector<CameraIntrinsics>& intrinsics,
                                                const std::vector<Pose>* view_corrections = nullptr);
// The centroid of a view's points in its target frame (every point of the view, kept or not).
Eigen::Vector3d ViewCentre(const CellProblem& problem, const TargetView& view);
// The same under the dataset's declared intrinsics.
std::vector<Eigen::Vector2d> ReprojectionErrors(const CellProblem& problem, const std::vector<Pose>& poses);
// Every camera's declared intrinsics, by camera index.
std::vector<CameraIntrinsics> DeclaredIntrinsics(const Cell& cell);

}  // namespace cellcal
