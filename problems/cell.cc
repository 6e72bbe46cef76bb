// Small helpers of the cell model: mount and frame names, lookups by name.
#include "problems/cell.h"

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

std::optional<Mount> Mount::Parse(const std::string& text) {
  if (text == "world") return Mount{MountKind::kWorld, ""};
  if (text == "flange") return Mount{MountKind::kFlange, ""};
  if (text.rfind("object/", 0) == 0 && text.size() > 7) return Mount{MountKind::kObject, text.substr(7)};
  if (text.rfind("board/", 0) == 0 && text.size() > 6) return Mount{MountKind::kBoard, text.substr(6)};
  return std::nullopt;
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

std::optional<FrameKind> FrameKindFromName(const std::string& name) {
  for (FrameKind k : {FrameKind::kCamera, FrameKind::kHandEye, FrameKind::kTarget, FrameKind::kObject,
                      FrameKind::kFlange, FrameKind::kBoard})
    if (name == FrameKindName(k)) return k;
  return std::nullopt;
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

std::string MountFrameName(const Mount& m, const Dataset& d, int k) {
  const Snapshot& s = d.snapshots[k];
  switch (m.kind) {
    case MountKind::kWorld:
      return "";
    case MountKind::kFlange:
      return FlangeFrameName(s.id);
    case MountKind::kObject:
      return ObjectFrameName(m.name, d.cell.sessions[s.session]);
    case MountKind::kBoard:
      return BoardFrameName(m.name, s.id);
  }
  return "";
}

const Frame* FrameSet::Find(const std::string& name) const {
  for (const Frame& f : frames)
    if (f.name == name) return &f;
  return nullptr;
}

}  // namespace cellcal
