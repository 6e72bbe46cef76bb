// The robot poses of a dataset from one pose file per snapshot (io/pose_import.h).
#include "io/pose_import.h"

#include <glob.h>

#include <cctype>
#include <filesystem>
#include <map>
#include <vector>

#include "io/atomic_file.h"
#include "io/cell_reader.h"
#include "io/dataset_io.h"
#include "io/pose_file.h"
#include "io/text_format.h"
#include "io/yaml_field.h"
#include "problems/errors.h"

namespace cellcal {
namespace {

// The files matching the pattern with its snapshot field as "*".
std::vector<std::string> Matches(const std::string& pattern) {
  glob_t g;
  std::vector<std::string> out;
  if (::glob(ReplaceSnapshotField(pattern, FindSnapshotField(pattern), "*").c_str(), 0, nullptr, &g) == 0)
    for (size_t i = 0; i < g.gl_pathc; ++i) out.push_back(g.gl_pathv[i]);
  ::globfree(&g);
  return out;
}

// Snapshot id -> file. The id is the run of digits where {snapshot} stands (the rest of the pattern may hold
// glob characters); p_3 and p_03 name the same snapshot: refused, never one silently replacing the other.
std::map<int, std::string> FilesById(const std::string& pattern) {
  const size_t prefix = FindSnapshotField(pattern).at;
  std::map<int, std::string> files;
  std::vector<std::string> bad;
  for (const std::string& p : Matches(pattern)) {
    size_t end = prefix;
    while (end < p.size() && std::isdigit(static_cast<unsigned char>(p[end]))) ++end;
    const auto id = ParseInt(p.substr(prefix, end - prefix));
    if (!id || *id < 0 || *id > kMaxId) {
      bad.push_back(p + ": the snapshot id where {snapshot} stands is not an integer in [0, " +
                    std::to_string(kMaxId) + "]");
      continue;
    }
    if (const auto [it, inserted] = files.emplace(static_cast<int>(*id), p); !inserted)
      bad.push_back(p + ": snapshot " + std::to_string(*id) + " is also named by " + it->second);
  }
  if (!bad.empty()) throw InputErrors(bad);
  return files;
}

// The pattern as used: relative to the dataset directory, or to the current directory where only that
// matches (said in *note).
std::string UsedPattern(const std::string& dataset_dir,
                        const std::string& pattern,
                        const std::string& flag,
                        std::string* note) {
  namespace fs = std::filesystem;
  if (!fs::path(pattern).is_relative()) return pattern;
  const std::string in_dataset = (fs::path(dataset_dir) / pattern).string();
  if (!Matches(in_dataset).empty() || Matches(pattern).empty()) return in_dataset;
  *note = flag + "=" + pattern + " matches nothing in " + dataset_dir +
          "; the files relative to the current directory are used";
  return pattern;
}

// One joint-state file: the model's joints' positions (rad), each found by its name or NAME_joint.
std::vector<double> ReadJointState(const std::string& path, const KinematicModel& model) {
  const YamlField root = YamlField::Load(path, path);
  const YamlField names = root.Get("name"), positions = root.Get("position");
  const std::vector<YamlField> n = names.Elements(), p = positions.Elements();
  if (n.size() != p.size())
    positions.Fail("expected one position per name (" + std::to_string(n.size()) + " names, " +
                   std::to_string(p.size()) + " positions)");
  std::vector<double> q;
  for (const DhJoint& j : model.joints) {
    size_t at = n.size();
    for (size_t i = 0; i < n.size() && at == n.size(); ++i)
      if (n[i].AsString() == j.name || n[i].AsString() == j.name + "_joint") at = i;
    if (at == n.size())
      names.Fail("no joint named " + j.name + " or " + j.name + "_joint (robot.kinematics)");
    q.push_back(p[at].AsDouble());
  }
  return q;
}

// Every snapshot's joint angles from the joint-state files of `pattern`, one per snapshot id of `d`.
void ImportJointStates(const std::string& dataset_dir,
                       const std::string& pattern,
                       const std::string& flag,
                       Dataset* d,
                       std::string* note) {
  if (!d->cell.robot.kinematics)
    throw InputError(dataset_dir + "/cell.yaml", 0, "robot.kinematics",
                     "missing field (" + flag + " needs the arm's model: its joint names and joint_unit)");
  if (FindSnapshotField(pattern).at == std::string::npos)
    throw InputError(flag + "=" + pattern + ": expected a file pattern containing {snapshot}");
  const std::string used = UsedPattern(dataset_dir, pattern, flag, note);
  const std::map<int, std::string> files = FilesById(used);
  std::vector<std::string> missing;
  for (Snapshot& s : d->snapshots) {
    const auto f = files.find(s.id);
    if (f == files.end()) {
      missing.push_back(flag + "=" + pattern + ": no joint-state file for snapshot " + std::to_string(s.id));
      continue;
    }
    s.joint_angles_rad = ReadJointState(f->second, *d->cell.robot.kinematics);
  }
  if (!missing.empty()) throw InputErrors(missing);
}

}  // namespace

ImportedPoses ImportPoses(const std::string& dataset_dir,
                          const std::string& pattern,
                          const std::string& flag,
                          const std::string& joint_states_pattern,
                          const std::string& joint_states_flag) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dataset_dir))
    throw InputError(dataset_dir, 0, "", "not a directory (expected a dataset directory holding cell.yaml)");
  // The robot section only: the snapshots file is what this writes, and the cameras' files may come later.
  Dataset d;
  d.cell = ReadCellRobot(dataset_dir);
  if (!d.cell.robot.present)
    throw InputError(dataset_dir + "/cell.yaml", 0, "robot",
                     "missing field (the robot section declares how the pose files are written)");
  ImportedPoses out;
  out.snapshots_file = (fs::path(dataset_dir) / "snapshots.csv").string();
  if (FindSnapshotField(pattern).at == std::string::npos) {
    // One file of many poses: a count, then that many transforms; snapshot ids 0, 1, ... in its order.
    std::string file = pattern;
    if (fs::path(pattern).is_relative() && fs::is_regular_file(fs::path(dataset_dir) / pattern))
      file = (fs::path(dataset_dir) / pattern).string();
    if (!fs::is_regular_file(file))
      throw InputError(flag + "=" + pattern +
                       ": expected a file pattern containing {snapshot} (one pose file per snapshot), or one "
                       "file holding a count and that many transforms; no such file");
    const std::vector<Pose> poses = ReadCountedPoseFile(file, d.cell.robot);
    for (size_t k = 0; k < poses.size(); ++k)
      d.snapshots.push_back({static_cast<int>(k), 0, poses[k], {}, std::nullopt, {}});
    if (!joint_states_pattern.empty())
      ImportJointStates(dataset_dir, joint_states_pattern, joint_states_flag, &d, &out.note);
    WriteFileAtomically(out.snapshots_file, SnapshotsCsvText(d, /*as_read=*/true));
    out.poses = poses.size();
    out.first_snapshot = 0;
    out.last_snapshot = static_cast<int>(poses.size()) - 1;
    out.note = file + ": one file of " + std::to_string(poses.size()) +
               " transforms, taken as snapshots 0.." + std::to_string(poses.size() - 1) + " in its order";
    return out;
  }
  // A relative pattern is relative to the dataset directory, as cell.yaml's image pattern is; where nothing
  // matches there but something does from the current directory, that is used, and said.
  const std::string used = UsedPattern(dataset_dir, pattern, flag, &out.note);
  const std::map<int, std::string> files = FilesById(used);
  if (files.empty()) {
    throw InputError(flag + "=" + pattern + ": no file matches (looked for " +
                     ReplaceSnapshotField(used, FindSnapshotField(used), "*") + ")");
  }
  for (const auto& [id, path] : files)
    d.snapshots.push_back({id, 0, ReadPoseFile(path, d.cell.robot), {}, std::nullopt, {}});
  if (!joint_states_pattern.empty())
    ImportJointStates(dataset_dir, joint_states_pattern, joint_states_flag, &d, &out.note);
  WriteFileAtomically(out.snapshots_file, SnapshotsCsvText(d, /*as_read=*/true));
  out.poses = files.size();
  out.first_snapshot = files.begin()->first;
  out.last_snapshot = files.rbegin()->first;
  return out;
}

}  // namespace cellcal
