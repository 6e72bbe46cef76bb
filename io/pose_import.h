// The robot poses of a dataset from one file per snapshot (io/pose_file.h reads each), matched by a pattern
// with {snapshot} where the id stands, written into the dataset's snapshots.csv (`cellcal import-poses`, and
// `cellcal init` with --poses).
#pragma once

#include <string>

namespace cellcal {

struct ImportedPoses {
  size_t poses = 0;
  int first_snapshot = 0, last_snapshot = 0;
  std::string snapshots_file;  // the file written
  std::string note;            // how a relative pattern was read, when not from the dataset directory
};

// Every file matching `pattern` becomes a snapshot with the id where {snapshot} stands, in the first session;
// a relative pattern is relative to the dataset directory (else to the current directory, when only that
// matches: said in `note`). Throws InputError(s) naming `flag` (the flag that gave the pattern) or the file:
// no file matching, an id that is not an integer, two files for one id, a bad pose file. A pattern without
// {snapshot} is one counted file (io/pose_file.h ReadCountedPoseFile): snapshots 0..N-1, said in `note`.
// Reads only cell.yaml's sessions and robot section.
// With `joint_states_pattern` (a pattern with {snapshot}; `joint_states_flag` names it), each snapshot's
// joint angles too, from a joint-state file as ROS writes one (`name: [...]`, `position: [...]` in rad, a
// sensor_msgs/JointState): every joint of cell.yaml's robot.kinematics found by its name or NAME_joint. Every
// pose file needs its joint-state file of the same id; the angles go into the q_ columns.
ImportedPoses ImportPoses(const std::string& dataset_dir,
                          const std::string& pattern,
                          const std::string& flag,
                          const std::string& joint_states_pattern = "",
                          const std::string& joint_states_flag = "");

}  // namespace cellcal
