// Implementation of the table readers (see table_reader.h).
#include "io/table_reader.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "io/csv_reader.h"
#include "io/text_format.h"
#include "io/yaml_field.h"
#include "problems/pose_values.h"

namespace cellcal {

CsvFile LoadText(const std::string& path) {
  if (std::filesystem::is_directory(path))
    throw InputError(path, 0, "", "is a directory (expected a CSV file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open the file (does it exist and is it readable?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  // A UTF-8 byte order mark (spreadsheet exports write one) is not part of the header.
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  return {path, text};
}

std::vector<std::string> SnapshotHeader(const Robot& robot) {
  std::vector<std::string> h = {"snapshot", "session"};
  if (robot.present) {
    for (const char* c : {"tx", "ty", "tz"}) h.push_back(c);
    for (int i = 0; i < robot.pose_rotation.NumValues(); ++i) h.push_back("r" + std::to_string(i + 1));
  }
  return h;
}

std::vector<std::string> JointColumns(const KinematicModel& model) {
  std::vector<std::string> out;
  for (const DhJoint& j : model.joints) out.push_back("q_" + j.name);
  return out;
}

namespace {

std::string JoinColumns(const std::vector<std::string>& columns) {
  std::string s;
  for (const auto& c : columns) s += (s.empty() ? "" : ",") + c;
  return s;
}

// The file's header line (the first line neither empty nor a comment).
std::string HeaderLine(const CsvFile& file) {
  std::istringstream in(file.text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    return line;
  }
  return "";
}

}  // namespace

std::vector<Snapshot> ReadSnapshots(const std::string& path, const Cell& cell) {
  const CsvFile file = LoadText(path);
  auto header = SnapshotHeader(cell.robot);
  // The optional columns, in this order: the joints (where a kinematic model is declared), time_s.
  const std::vector<std::string> joint_columns =
      cell.robot.kinematics ? JointColumns(*cell.robot.kinematics) : std::vector<std::string>();
  const std::string line = HeaderLine(file), base = JoinColumns(header);
  const std::string with_joints = joint_columns.empty() ? "" : base + "," + JoinColumns(joint_columns);
  const bool joints = !with_joints.empty() && (line == with_joints || line == with_joints + ",time_s");
  const bool timed = line == (joints ? with_joints : base) + ",time_s";
  if (!joints && !with_joints.empty() && !timed && line != base && !line.empty())
    throw InputError(
        file.name, 0, "header",
        "expected '" + base + "', optionally followed by the joint columns '," + JoinColumns(joint_columns) +
            "' (all of them, cell.yaml robot.kinematics) and then ',time_s'; got '" + line + "'");
  const size_t first_joint = header.size();
  if (joints) header.insert(header.end(), joint_columns.begin(), joint_columns.end());
  if (timed) header.push_back("time_s");
  ErrorCollector errors;
  std::vector<Snapshot> snaps;
  std::unordered_set<int> ids;
  ForEachRow(file, header, &errors, [&](int line, const std::vector<std::string_view>& f) {
    auto fail = [&](size_t col, const std::string& m) {
      throw InputError(file.name, line, "column " + header[col], m);
    };
    Snapshot s;
    const auto id = ParseInt(f[0]);
    if (!id || *id < 0 || *id > kMaxId)
      fail(0, "expected a snapshot id (integer in [0, " + std::to_string(kMaxId) + "]), got '" +
                  std::string(f[0]) + "'");
    s.id = static_cast<int>(*id);
    if (!ids.insert(s.id).second) fail(0, "duplicate snapshot id " + std::to_string(s.id));
    s.session = cell.SessionIndex(std::string(f[1]));
    if (s.session < 0)
      fail(1,
           "unknown session '" + std::string(f[1]) + "' (cell.yaml sessions: " + Join(cell.sessions) + ")");
    if (timed) {
      const auto t = ParseDouble(f.back());
      if (!t || !std::isfinite(*t))
        fail(f.size() - 1, "expected the snapshot's time in seconds, got '" + std::string(f.back()) + "'");
      s.time_s = *t;
    }
    if (joints) {
      const double scale = cell.robot.joint_unit == AngleUnit::kDegree ? kPi / 180.0 : 1.0;
      for (size_t i = first_joint; i < first_joint + joint_columns.size(); ++i) {
        const auto q = ParseDouble(f[i]);
        if (!q || !std::isfinite(*q))
          fail(i, "expected the joint's angle (a finite number, robot.kinematics.joint_unit), got '" +
                      std::string(f[i]) + "'");
        s.joint_angles_rad.push_back(*q * scale);
      }
    }
    if (cell.robot.present) {
      for (size_t i = 2; i < first_joint; ++i) {
        const auto d = ParseDouble(f[i]);
        if (!d || !std::isfinite(*d)) fail(i, "expected a finite number, got '" + std::string(f[i]) + "'");
        s.reported_values.push_back(*d);
      }
      std::string error;
      const auto pose = PoseFromReportedValues(cell.robot, s.reported_values, &error);
      if (!pose)
        fail(5, error + " (rotation " + RotationTypeName(cell.robot.pose_rotation.type) +
                    " as cell.yaml robot.poses declares)");
      s.measured_world_from_flange = *pose;
    }
    snaps.push_back(s);
  });
  if (errors.empty() && snaps.empty())
    errors.Add(InputError::Format(file.name, 0, "", "no snapshots (expected at least one row)"));
  errors.ThrowIfAny();
  return snaps;
}

namespace {

// Hash of an observation's key (snapshot, camera, target, point), for the duplicate check.
struct KeyHash {
  size_t operator()(const std::array<int, 4>& k) const {
    size_t h = 0;
    for (int v : k) h = h * 1000003u ^ std::hash<int>()(v);
    return h;
  }
};

// The dataset's snapshots, cameras, targets and target points by the ids and names rows use.
struct ObservationIndex {
  std::unordered_map<int, int> snapshot;
  std::unordered_map<std::string, int> camera, target;
  std::vector<std::unordered_set<int>> point_ids;  // per target
};

// Builds the index rows are resolved by.
ObservationIndex IndexDataset(const Dataset& d) {
  ObservationIndex x;
  for (size_t i = 0; i < d.snapshots.size(); ++i) x.snapshot[d.snapshots[i].id] = static_cast<int>(i);
  for (size_t i = 0; i < d.cell.cameras.size(); ++i) x.camera[d.cell.cameras[i].name] = static_cast<int>(i);
  for (size_t i = 0; i < d.cell.targets.size(); ++i) x.target[d.cell.targets[i].name] = static_cast<int>(i);
  x.point_ids.resize(d.cell.targets.size());
  for (size_t t = 0; t < d.cell.targets.size(); ++t)
    for (const auto& p : d.cell.targets[t].geometry.Points()) x.point_ids[t].insert(p.id);
  return x;
}

// Throws the error of one column of one row (file, line, column name, message).
struct RowError {
  const std::string& file;
  int line;
  const std::vector<std::string>& header;
  [[noreturn]] void operator()(size_t col, const std::string& m) const {
    throw InputError(file, line, "column " + header[col], m);
  }
};

// The last name resolved in a column: observations come grouped by image (only once a name was resolved: an
// empty field must not match the empty initial name).
struct LastName {
  std::string name;
  int index = -1;
};

// The snapshot index of a row's snapshot id.
int ResolveSnapshot(std::string_view field, const ObservationIndex& x, const RowError& fail) {
  const auto id = ParseInt(field);
  if (!id || *id < 0 || *id > kMaxId)
    fail(0, "expected a snapshot id (integer in [0, " + std::to_string(kMaxId) + "]), got '" +
                std::string(field) + "'");
  auto si = x.snapshot.find(static_cast<int>(*id));
  if (si == x.snapshot.end())
    fail(0, "unknown snapshot " + std::to_string(*id) + " (not in the snapshots file)");
  return si->second;
}

// The camera index of a row's camera name.
int ResolveCamera(std::string_view field,
                  const ObservationIndex& x,
                  const Dataset& d,
                  LastName* last,
                  const RowError& fail) {
  if (last->index >= 0 && field == last->name) return last->index;
  auto it = x.camera.find(std::string(field));
  if (it == x.camera.end()) {
    std::vector<std::string> names;
    for (const auto& c : d.cell.cameras) names.push_back(c.name);
    fail(1, "unknown camera '" + std::string(field) + "' (cell.yaml cameras: " + Join(names) + ")");
  }
  last->index = it->second;
  last->name = std::string(field);
  return last->index;
}

// The target index of a row's target name.
int ResolveTarget(std::string_view field, const ObservationIndex& x, LastName* last, const RowError& fail) {
  if (last->index >= 0 && field == last->name) return last->index;
  auto it = x.target.find(std::string(field));
  if (it == x.target.end()) fail(2, "unknown target '" + std::string(field) + "' (not in cell.yaml targets)");
  last->index = it->second;
  last->name = std::string(field);
  return last->index;
}

// A row's point id, checked against its target's points.
int ResolvePoint(
    std::string_view field, int target, const ObservationIndex& x, const Dataset& d, const RowError& fail) {
  const auto p = ParseInt(field);
  if (!p || *p < 0 || *p > kMaxId)
    fail(3, "expected a point id (integer in [0, " + std::to_string(kMaxId) + "]), got '" +
                std::string(field) + "'");
  if (!x.point_ids[target].count(static_cast<int>(*p)))
    fail(3, "target '" + d.cell.targets[target].name + "' has no point " + std::to_string(*p) + " (it has " +
                std::to_string(x.point_ids[target].size()) + " points)");
  return static_cast<int>(*p);
}

// A row's pixel (fields 4 and 5), finite and inside the image of its camera.
void ReadPixel(const std::vector<std::string_view>& f,
               const Camera& cam,
               Observation* o,
               const RowError& fail) {
  const auto u = ParseDouble(f[4]), v = ParseDouble(f[5]);
  const CameraIntrinsics& in = cam.intrinsics;
  if (!u || !std::isfinite(*u))
    fail(4, "expected a finite pixel coordinate, got '" + std::string(f[4]) + "'");
  if (!v || !std::isfinite(*v))
    fail(5, "expected a finite pixel coordinate, got '" + std::string(f[5]) + "'");
  if (*u < -0.5 || *u > in.width_px - 0.5)
    fail(4, "pixel " + std::string(f[4]) + " is outside the image of camera '" + cam.name +
                "' (expected -0.5 <= u <= " + std::to_string(in.width_px) + " - 0.5)");
  if (*v < -0.5 || *v > in.height_px - 0.5)
    fail(5, "pixel " + std::string(f[5]) + " is outside the image of camera '" + cam.name +
                "' (expected -0.5 <= v <= " + std::to_string(in.height_px) + " - 0.5)");
  o->u_px = *u;
  o->v_px = *v;
}

}  // namespace

std::vector<Observation> ReadObservations(const std::string& path, const Dataset& d) {
  const CsvFile file = LoadText(path);
  const std::vector<std::string> header = {"snapshot", "camera", "target", "point", "u_px", "v_px"};
  ErrorCollector errors;
  std::vector<Observation> obs;
  const ObservationIndex index = IndexDataset(d);
  std::unordered_set<std::array<int, 4>, KeyHash> seen;
  LastName last_camera, last_target;
  ForEachRow(file, header, &errors, [&](int line, const std::vector<std::string_view>& f) {
    const RowError fail{file.name, line, header};
    Observation o;
    o.snapshot = ResolveSnapshot(f[0], index, fail);
    o.camera = ResolveCamera(f[1], index, d, &last_camera, fail);
    o.target = ResolveTarget(f[2], index, &last_target, fail);
    o.point = ResolvePoint(f[3], o.target, index, d, fail);
    ReadPixel(f, d.cell.cameras[o.camera], &o, fail);
    if (!seen.insert({o.snapshot, o.camera, o.target, o.point}).second)
      fail(3, "duplicate observation of this point in this image");
    obs.push_back(o);
  });
  errors.ThrowIfAny();
  return obs;
}

}  // namespace cellcal
