// Implementation of CellProblem (see cell_problem.h): the frame table, the mount chains, the image and view
// index, the point index and the static scenes, built once from a dataset.
#include "problems/cell_problem.h"

#include <glog/logging.h>

#include <algorithm>
#include <limits>
#include <map>
#include <set>
#include <tuple>
#include <unordered_map>

#include "problems/errors.h"

namespace cellcal {
namespace {

int IndexOfName(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

// Which mounted frames the observations need (all of them when `all`).
struct FramesSeen {
  std::vector<bool> target;               // per target
  std::vector<std::vector<bool>> object;  // [object][session]
  std::vector<std::vector<bool>> board;   // [board][snapshot]
};

// The frames the problem's observations need; `problem` has its dataset, not yet its frames.
FramesSeen FindFramesSeen(const CellProblem& problem, bool all) {
  const Dataset& d = problem.dataset();
  const Cell& cell = d.cell;
  FramesSeen seen{
      std::vector<bool>(cell.targets.size(), all),
      std::vector<std::vector<bool>>(cell.objects.size(), std::vector<bool>(cell.sessions.size(), all)),
      std::vector<std::vector<bool>>(cell.boards.size(), std::vector<bool>(d.snapshots.size(), all))};
  for (const Observation& o : d.observations) {
    seen.target[o.target] = true;
    const int session = d.snapshots[o.snapshot].session;
    for (const Mount* m : {&cell.cameras[o.camera].mount, &cell.targets[o.target].mount}) {
      const int index = problem.MountIndex(*m);
      if (m->kind == MountKind::kObject) seen.object[index][session] = true;
      if (m->kind == MountKind::kBoard) seen.board[index][o.snapshot] = true;
    }
  }
  return seen;
}

// The frame of camera c: its extrinsics, or its hand-eye transform on the flange.
FrameInfo CameraFrameInfo(const Camera& cam, int c) {
  FrameInfo f;
  f.kind = cam.mount.kind == MountKind::kFlange ? FrameKind::kHandEye : FrameKind::kCamera;
  f.name = CameraFrameName(cam.name);
  f.parent = cam.mount;
  f.camera = c;
  f.constant = cam.fixed;
  f.given = cam.mount_from_camera;
  return f;
}

// The frame of target t: its offset on its mount.
FrameInfo TargetFrameInfo(const Target& tg, int t) {
  FrameInfo f;
  f.kind = FrameKind::kTarget;
  f.name = TargetFrameName(tg.name);
  f.parent = tg.mount;
  f.target = t;
  f.constant = tg.prior == OffsetPrior::kFixed;
  f.given = tg.mount_from_target;
  return f;
}

// The frame of object o in session s.
FrameInfo ObjectFrameInfo(const Cell& cell, int o, int s) {
  FrameInfo f;
  f.kind = FrameKind::kObject;
  f.name = ObjectFrameName(cell.objects[o], cell.sessions[s]);
  f.object = o;
  f.session = s;
  return f;
}

// The flange frame of snapshot k, at the robot's measurement.
FrameInfo FlangeFrameInfo(const Snapshot& s, int k, bool exact_robot) {
  FrameInfo f;
  f.kind = FrameKind::kFlange;
  f.name = FlangeFrameName(s.id);
  f.snapshot = k;
  f.constant = exact_robot;
  f.given = s.measured_world_from_flange;
  return f;
}

// The frame of board b at snapshot k.
FrameInfo BoardFrameInfo(const Cell& cell, int b, const Snapshot& s, int k) {
  FrameInfo f;
  f.kind = FrameKind::kBoard;
  f.name = BoardFrameName(cell.boards[b], s.id);
  f.board = b;
  f.snapshot = k;
  return f;
}

}  // namespace

Pose WorldFrom(const MountChain& chain, const std::vector<Pose>& poses) {
  const Pose world_from_mount = chain.mount.IsWorld() ? Pose::Identity() : poses[chain.mount.index()];
  return world_from_mount * poses[chain.frame.index()];
}

std::shared_ptr<const CellProblem> CellProblem::Make(Dataset dataset, Frames frames) {
  return std::make_shared<const CellProblem>(std::move(dataset), frames);
}

CellProblem::CellProblem(Dataset dataset, Frames which) : dataset_(std::move(dataset)) {
  const Cell& cell = dataset_.cell;
  const int num_snapshots = static_cast<int>(dataset_.snapshots.size());
  for (const Observation& o : dataset_.observations) {
    CHECK(o.snapshot >= 0 && o.snapshot < num_snapshots) << "observation of snapshot index " << o.snapshot;
    CHECK(o.camera >= 0 && o.camera < num_cameras()) << "observation of camera index " << o.camera;
    CHECK(o.target >= 0 && o.target < num_targets()) << "observation of target index " << o.target;
  }
  for (const Target& t : cell.targets) target_mount_index_.push_back(MountIndex(t.mount));
  for (const Camera& c : cell.cameras) camera_mount_index_.push_back(MountIndex(c.mount));
  const FramesSeen seen = FindFramesSeen(*this, which == Frames::kAll);
  // The frame table: cameras, targets, objects per session, then per snapshot its flange and its boards.
  for (size_t c = 0; c < cell.cameras.size(); ++c)
    camera_frame_.push_back(AddFrame(CameraFrameInfo(cell.cameras[c], static_cast<int>(c))).index());
  for (size_t t = 0; t < cell.targets.size(); ++t)
    target_frame_.push_back(
        seen.target[t] ? AddFrame(TargetFrameInfo(cell.targets[t], static_cast<int>(t))).index() : -1);
  object_frame_.assign(cell.objects.size(), std::vector<int>(cell.sessions.size(), -1));
  for (size_t o = 0; o < cell.objects.size(); ++o)
    for (size_t s = 0; s < cell.sessions.size(); ++s)
      if (seen.object[o][s])
        object_frame_[o][s] =
            AddFrame(ObjectFrameInfo(cell, static_cast<int>(o), static_cast<int>(s))).index();
  flange_frame_.assign(num_snapshots, -1);
  board_frame_.assign(cell.boards.size(), std::vector<int>(num_snapshots, -1));
  const bool exact_robot = cell.robot.IsExact();
  for (int k = 0; k < num_snapshots; ++k) {
    const Snapshot& s = dataset_.snapshots[k];
    if (cell.robot.present) flange_frame_[k] = AddFrame(FlangeFrameInfo(s, k, exact_robot)).index();
    for (size_t b = 0; b < cell.boards.size(); ++b)
      if (seen.board[b][k])
        board_frame_[b][k] = AddFrame(BoardFrameInfo(cell, static_cast<int>(b), s, k)).index();
  }
  // Target points by slot, ids ascending.
  for (const Target& t : cell.targets) target_points_.push_back(t.geometry.Points());
  IndexObservations();
  FindStaticScenes();
}

FrameId CellProblem::AddFrame(FrameInfo info) {
  frames_.push_back(std::move(info));
  return FrameId(static_cast<int>(frames_.size()) - 1);
}

void CellProblem::IndexObservations() {
  std::vector<Observation>& obs = dataset_.observations;
  // Observations are usually written image by image already; the stable sort keeps that order and groups the
  // rest.
  std::stable_sort(obs.begin(), obs.end(), [](const Observation& a, const Observation& b) {
    return std::tie(a.snapshot, a.camera, a.target) < std::tie(b.snapshot, b.camera, b.target);
  });
  std::vector<std::unordered_map<int, int>> slot_of(target_points_.size());
  for (size_t t = 0; t < target_points_.size(); ++t)
    for (size_t i = 0; i < target_points_[t].size(); ++i)
      slot_of[t][target_points_[t][i].id] = static_cast<int>(i);
  point_slot_.resize(obs.size());
  const int n = static_cast<int>(obs.size());
  for (int i = 0; i < n;) {
    const Observation& first = obs[i];
    Image image;
    image.snapshot = first.snapshot;
    image.camera = first.camera;
    image.first = i;
    image.first_view = static_cast<int>(views_.size());
    while (i < n && obs[i].snapshot == first.snapshot && obs[i].camera == first.camera) {
      TargetView v;
      v.image = static_cast<int>(images_.size());
      v.target = obs[i].target;
      v.first = i;
      std::set<int> ids;
      while (i < n && obs[i].snapshot == first.snapshot && obs[i].camera == first.camera &&
             obs[i].target == v.target) {
        const auto slot = slot_of[v.target].find(obs[i].point);
        const std::string& target_name = cell().targets[v.target].name;
        if (slot == slot_of[v.target].end())
          throw InputError("observations: target '" + target_name + "' has no point " +
                           std::to_string(obs[i].point));
        if (!ids.insert(obs[i].point).second)
          throw InputError("observations: point " + std::to_string(obs[i].point) + " of target '" +
                           target_name + "' twice in one image (snapshot " +
                           std::to_string(dataset_.snapshots[first.snapshot].id) + ", camera '" +
                           cell().cameras[first.camera].name + "')");
        point_slot_[i] = slot->second;
        ++i;
      }
      v.end = i;
      v.camera_chain = CameraChain(first.camera, first.snapshot);
      v.target_chain = TargetChain(v.target, first.snapshot);
      views_.push_back(v);
    }
    image.end = i;
    image.end_view = static_cast<int>(views_.size());
    images_.push_back(image);
  }
}

void CellProblem::FindStaticScenes() {
  std::map<std::tuple<int, int, int>, int> index;  // (camera, target, session) -> scene
  for (size_t v = 0; v < views_.size(); ++v) {
    TargetView& view = views_[v];
    const Image& image = images_[view.image];
    if (cell().cameras[image.camera].mount.kind != MountKind::kWorld) continue;
    if (!cell().targets[view.target].mount.IsStatic()) continue;
    const int session = dataset_.snapshots[image.snapshot].session;
    const auto key = std::make_tuple(image.camera, view.target, session);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, static_cast<int>(scenes_.size())).first;
      scenes_.push_back({image.camera, view.target, session, {}});
    }
    view.scene = it->second;
    scenes_[it->second].views.push_back(static_cast<int>(v));
  }
}

const FrameInfo& CellProblem::frame(FrameId id) const {
  CHECK(!id.IsWorld() && id.index() < num_frames()) << "frame id " << id.index();
  return frames_[id.index()];
}

std::optional<FrameId> CellProblem::FindFrame(const std::string& name) const {
  for (size_t i = 0; i < frames_.size(); ++i)
    if (frames_[i].name == name) return FrameId(static_cast<int>(i));
  return std::nullopt;
}

int CellProblem::MountIndex(const Mount& m) const {
  if (m.kind == MountKind::kObject) return IndexOfName(cell().objects, m.name);
  if (m.kind == MountKind::kBoard) return IndexOfName(cell().boards, m.name);
  return -1;
}

FrameId CellProblem::CameraFrame(int camera) const { return FrameId(camera_frame_.at(camera)); }

namespace {
std::optional<FrameId> Present(int index) {
  if (index < 0) return std::nullopt;
  return FrameId(index);
}
}  // namespace

std::optional<FrameId> CellProblem::TargetFrame(int target) const {
  return Present(target_frame_.at(target));
}
std::optional<FrameId> CellProblem::ObjectFrame(int object, int session) const {
  return Present(object_frame_.at(object).at(session));
}
std::optional<FrameId> CellProblem::FlangeFrame(int snapshot) const {
  return Present(flange_frame_.at(snapshot));
}
std::optional<FrameId> CellProblem::BoardFrame(int board, int snapshot) const {
  return Present(board_frame_.at(board).at(snapshot));
}

std::optional<FrameId> CellProblem::MountFrame(const Mount& m, int snapshot) const {
  switch (m.kind) {
    case MountKind::kWorld:
      return kWorldFrame;
    case MountKind::kFlange:
      return FlangeFrame(snapshot);
    case MountKind::kObject:
      return ObjectFrame(MountIndex(m), dataset_.snapshots[snapshot].session);
    case MountKind::kBoard:
      return BoardFrame(MountIndex(m), snapshot);
  }
  return std::nullopt;
}

MountChain CellProblem::CameraChain(int camera, int snapshot) const {
  const auto mount = MountFrame(cell().cameras[camera].mount, snapshot);
  CHECK(mount.has_value()) << "camera " << cell().cameras[camera].name << " has no mount frame at snapshot "
                           << snapshot;
  return {*mount, CameraFrame(camera)};
}

MountChain CellProblem::TargetChain(int target, int snapshot) const {
  const auto mount = MountFrame(cell().targets[target].mount, snapshot);
  const auto frame = TargetFrame(target);
  CHECK(mount.has_value() && frame.has_value())
      << "target " << cell().targets[target].name << " has no frame at snapshot " << snapshot;
  return {*mount, *frame};
}

const Eigen::Vector3d& CellProblem::PointInTarget(int i) const {
  return target_points_[dataset_.observations[i].target][point_slot_[i]].position_m;
}

std::vector<Pose> CellProblem::PosesFrom(const FrameSet& set) const {
  std::unordered_map<std::string, const Frame*> by_name;
  for (const Frame& f : set.frames) by_name[f.name] = &f;
  std::vector<Pose> poses(frames_.size());
  std::vector<std::string> missing;
  for (size_t i = 0; i < frames_.size(); ++i) {
    const auto it = by_name.find(frames_[i].name);
    if (it == by_name.end())
      missing.push_back(frames_[i].name);
    else
      poses[i] = it->second->parent_from_frame;
  }
  if (!missing.empty()) {
    std::string msg =
        "the frame set lacks " + std::to_string(missing.size()) + " frame(s) the dataset needs:";
    for (size_t i = 0; i < missing.size() && i < 10; ++i) msg += " " + missing[i];
    if (missing.size() > 10) msg += " ...";
    throw InputError(msg);
  }
  return poses;
}

FrameSet CellProblem::ToFrameSet(const std::vector<Pose>& poses) const {
  CHECK_EQ(poses.size(), frames_.size());
  FrameSet set;
  for (size_t i = 0; i < frames_.size(); ++i)
    set.frames.push_back(
        {frames_[i].name, frames_[i].kind, frames_[i].parent.ToString(), poses[i], std::nullopt});
  return set;
}

std::vector<Pose> CellProblem::GivenPoses() const {
  std::vector<Pose> poses;
  for (const FrameInfo& f : frames_) poses.push_back(f.given.value_or(Pose::Identity()));
  return poses;
}

std::vector<CameraIntrinsics> DeclaredIntrinsics(const Cell& cell) {
  std::vector<CameraIntrinsics> out;
  for (const Camera& c : cell.cameras) out.push_back(c.intrinsics);
  return out;
}

std::vector<Eigen::Vector2d> ReprojectionErrors(const CellProblem& problem,
                                                const std::vector<Pose>& poses,
                                                const std::vector<CameraIntrinsics>& intrinsics,
                                                const std::vector<Pose>* view_corrections) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector2d> out(problem.num_observations(), Eigen::Vector2d(nan, nan));
  for (size_t k = 0; k < problem.views().size(); ++k) {
    const TargetView& v = problem.views()[k];
    const Image& image = problem.images()[v.image];
    Pose camera_from_target = WorldFrom(v.camera_chain, poses).Inverse() * WorldFrom(v.target_chain, poses);
    if (view_corrections) camera_from_target = camera_from_target * (*view_corrections)[k];
    for (int i = v.first; i < v.end; ++i) {
      const Observation& o = problem.observations()[i];
      Eigen::Vector2d uv;
      if (Project(intrinsics[image.camera], camera_from_target * problem.PointInTarget(i), &uv))
        out[i] = Eigen::Vector2d(o.u_px - uv[0], o.v_px - uv[1]);
    }
  }
  return out;
}

Eigen::Vector3d ViewCentre(const CellProblem& problem, const TargetView& view) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = view.first; i < view.end; ++i) sum += problem.PointInTarget(i);
  return view.size() > 0 ? Eigen::Vector3d(sum / view.size()) : sum;
}

std::vector<Eigen::Vector2d> ReprojectionErrors(const CellProblem& problem, const std::vector<Pose>& poses) {
  return ReprojectionErrors(problem, poses, DeclaredIntrinsics(problem.cell()));
}

}  // namespace cellcal
