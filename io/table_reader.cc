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

namespace {

// Whether the file's header is `header` with the optional time_s column after it.
bool HasTimeColumn(const CsvFile& file, const std::vector<std::string>& header) {
  std::string want;
  for (const auto& h : header) want += (want.empty() ? "" : ",") + h;
  std::istringstream in(file.text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    return line == want + ",time_s";
  }
  return false;
}

}  // namespace

std::vector<Snapshot> ReadSnapshots(const std::string& path, const Cell& cell) {
  const CsvFile file = LoadText(path);
  auto header = SnapshotHeader(cell.robot);
  const bool timed = HasTimeColumn(file, header);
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
    if (cell.robot.present) {
      for (size_t i = 2; i < f.size() - (timed ? 1 : 0); ++i) {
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

std::vector<Observation> ReadObservations(const std::string& path, const Dataset& d) {
  const CsvFile file = LoadText(path);
  const std::vector<std::string> header = {"snapshot", "camera", "target", "point", "u_px", "v_px"};
  ErrorCollector errors;
  std::vector<Observation> obs;
  std::unordered_map<int, int> snapshot_index;
  for (size_t i = 0; i < d.snapshots.size(); ++i) snapshot_index[d.snapshots[i].id] = static_cast<int>(i);
  std::unordered_map<std::string, int> camera_index, target_index;
  for (size_t i = 0; i < d.cell.cameras.size(); ++i)
    camera_index[d.cell.cameras[i].name] = static_cast<int>(i);
  for (size_t i = 0; i < d.cell.targets.size(); ++i)
    target_index[d.cell.targets[i].name] = static_cast<int>(i);
  std::vector<std::unordered_set<int>> point_ids(d.cell.targets.size());
  for (size_t t = 0; t < d.cell.targets.size(); ++t)
    for (const auto& p : d.cell.targets[t].geometry.Points()) point_ids[t].insert(p.id);
  struct KeyHash {
    size_t operator()(const std::array<int, 4>& k) const {
      size_t h = 0;
      for (int v : k) h = h * 1000003u ^ std::hash<int>()(v);
      return h;
    }
  };
  std::unordered_set<std::array<int, 4>, KeyHash> seen;
  // Fast path for repeated names: observations come grouped by image (only once a name was resolved: an
  // empty field must not match the empty initial name).
  std::string last_cam, last_tgt;
  int last_c = -1, last_t = -1;
  ForEachRow(file, header, &errors, [&](int line, const std::vector<std::string_view>& f) {
    auto fail = [&](size_t col, const std::string& m) {
      throw InputError(file.name, line, "column " + header[col], m);
    };
    Observation o;
    const auto id = ParseInt(f[0]);
    if (!id || *id < 0 || *id > kMaxId)
      fail(0, "expected a snapshot id (integer in [0, " + std::to_string(kMaxId) + "]), got '" +
                  std::string(f[0]) + "'");
    auto si = snapshot_index.find(static_cast<int>(*id));
    if (si == snapshot_index.end())
      fail(0, "unknown snapshot " + std::to_string(*id) + " (not in the snapshots file)");
    o.snapshot = si->second;
    if (last_c >= 0 && f[1] == last_cam)
      o.camera = last_c;
    else {
      auto it = camera_index.find(std::string(f[1]));
      if (it == camera_index.end()) {
        std::vector<std::string> names;
        for (const auto& c : d.cell.cameras) names.push_back(c.name);
        fail(1, "unknown camera '" + std::string(f[1]) + "' (cell.yaml cameras: " + Join(names) + ")");
      }
      o.camera = last_c = it->second;
      last_cam = std::string(f[1]);
    }
    if (last_t >= 0 && f[2] == last_tgt)
      o.target = last_t;
    else {
      auto it = target_index.find(std::string(f[2]));
      if (it == target_index.end())
        fail(2, "unknown target '" + std::string(f[2]) + "' (not in cell.yaml targets)");
      o.target = last_t = it->second;
      last_tgt = std::string(f[2]);
    }
    const auto p = ParseInt(f[3]);
    if (!p || *p < 0 || *p > kMaxId)
      fail(3, "expected a point id (integer in [0, " + std::to_string(kMaxId) + "]), got '" +
                  std::string(f[3]) + "'");
    if (!point_ids[o.target].count(static_cast<int>(*p)))
      fail(3, "target '" + d.cell.targets[o.target].name + "' has no point " + std::to_string(*p) +
                  " (it has " + std::to_string(point_ids[o.target].size()) + " points)");
    o.point = static_cast<int>(*p);
    const auto u = ParseDouble(f[4]), v = ParseDouble(f[5]);
    const CameraIntrinsics& in = d.cell.cameras[o.camera].intrinsics;
    if (!u || !std::isfinite(*u))
      fail(4, "expected a finite pixel coordinate, got '" + std::string(f[4]) + "'");
    if (!v || !std::isfinite(*v))
      fail(5, "expected a finite pixel coordinate, got '" + std::string(f[5]) + "'");
    if (*u < -0.5 || *u > in.width_px - 0.5)
      fail(4, "pixel " + std::string(f[4]) + " is outside the image of camera '" +
                  d.cell.cameras[o.camera].name + "' (expected -0.5 <= u <= " + std::to_string(in.width_px) +
                  " - 0.5)");
    if (*v < -0.5 || *v > in.height_px - 0.5)
      fail(5, "pixel " + std::string(f[5]) + " is outside the image of camera '" +
                  d.cell.cameras[o.camera].name + "' (expected -0.5 <= v <= " + std::to_string(in.height_px) +
                  " - 0.5)");
    o.u_px = *u;
    o.v_px = *v;
    if (!seen.insert({o.snapshot, o.camera, o.target, o.point}).second)
      fail(3, "duplicate observation of this point in this image");
    obs.push_back(o);
  });
  errors.ThrowIfAny();
  return obs;
}

}  // namespace cellcal
