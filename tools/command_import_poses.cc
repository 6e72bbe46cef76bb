// `cellcal import-poses --dataset=DIR --pattern=FILES`: robot poses from one file per snapshot, as
// controllers and tools write them (an OpenCV-style matrix YAML {rows, cols, data}: 6 values translation +
// rotation as cell.yaml robot.poses declares, 7 values translation + quaternion, 12 (3x4) or 16 (4x4) values
// of a row-major transform; or flat key-value files x, y, z, qx, qy, qz, qw as ROS tools write them), into
// the dataset's snapshots.csv (io/pose_import.h). PATTERN contains {snapshot} and is relative to the dataset
// directory unless absolute; every matching file becomes a snapshot with that id, in the first session. A
// pattern without {snapshot} is one counted file of transforms (snapshots 0..N-1).
#include <cstdio>

#include "io/pose_import.h"
#include "tools/commands.h"
#include "tools/flags.h"

DEFINE_string(pattern,
              "",
              "robot pose files, one per snapshot, the snapshot id written {snapshot} (e.g. "
              "poses/pose_{snapshot}.yaml); or one file holding a count and that many 4x4 transforms");

DEFINE_string(
    joint_states,
    "",
    "also each snapshot's joint angles, one joint-state file per snapshot as ROS writes them (name: "
    "[...], position: [...] in rad; e.g. joints/joint_states_{snapshot}.yaml), by the joint names of "
    "cell.yaml's robot.kinematics");

namespace cellcal {
namespace {

int Run() {
  const ImportedPoses r =
      ImportPoses(FLAGS_dataset, FLAGS_pattern, "--pattern", FLAGS_joint_states, "--joint_states");
  if (!r.note.empty()) std::fprintf(stderr, "note: %s\n", r.note.c_str());
  std::printf("imported %zu robot poses%s (snapshots %d..%d) into %s\n", r.poses,
              FLAGS_joint_states.empty() ? "" : " with joint angles", r.first_snapshot, r.last_snapshot,
              r.snapshots_file.c_str());
  return kExitOk;
}

}  // namespace

Command ImportPosesCommand() {
  return {
      "import-poses",
      "robot poses from one file per snapshot (OpenCV-style matrix YAML) into the dataset's snapshots.csv",
      {DatasetFlag(), Flag("pattern", "=FILES_WITH_{snapshot}").Required(),
       Flag("joint_states", "=FILES_WITH_{snapshot}")},
      Run};
}

}  // namespace cellcal
