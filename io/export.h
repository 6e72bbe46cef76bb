// The frames of a result where they are used (docs/export.md): URDF joints, ROS static transforms (ROS 2
// launch.py, ROS 1 launch XML, a tf2 YAML), camera_info and OpenCV intrinsics files, a Kalibr camchain, the
// work-object and tool frames of ABB, KUKA, UR and Fanuc controllers in their own conventions, and JSON with
// every covariance. Each format's conventions are written once in docs/export.md; the readers of the tests
// read every file back.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

struct ExportOptions {
  // The link of `world`: the frame the controller reports flange poses in, ROS-Industrial's `base` (REP 199;
  // on a UR, ur_description's base_link is rotated by pi about z from it).
  std::string base_link = "base";
  std::string flange_link = "tool0";  // the link of `flange` (ROS-Industrial's name for the flange)
  // URDF, xacro and ROS: a camera as the chain drivers publish, NAME_link (x forward, y left, z up; REP 103)
  // with NAME_optical_frame below it; false: the optical frame alone, below its mount.
  bool camera_body_links = true;
};

// One frame of the result as it is exported: a link below its parent link.
struct ExportFrame {
  std::string name;  // the cellcal frame: camera/NAME, target/NAME, object/NAME@SESSION
  FrameKind kind = FrameKind::kCamera;
  std::string link, parent_link;
  Pose parent_from_child;
  std::optional<Matrix6d> covariance;  // docs/uncertainty.md §2
};

// The static frames of a result file (cameras, hand-eye, targets, objects; not the per-snapshot flange and
// board poses), with their links: a camera's is NAME_optical_frame (OpenCV's axes: z forward, x right, y
// down, as ROS's optical frames), a target's NAME, an object's NAME (NAME_SESSION with several sessions).
std::vector<ExportFrame> ExportFrames(const std::string& result_path, const ExportOptions& options);

// The formats, and whether a format writes several files (into a directory) rather than one.
const std::vector<std::string>& ExportFormats();
bool ExportWritesDirectory(const std::string& format);

// The files of `format` (file name -> text; one file named "" for the single-file formats). Throws
// InputError for what a format cannot hold (naming the frame or the camera).
std::map<std::string, std::string> ExportFiles(const std::string& result_path,
                                               const std::string& format,
                                               const ExportOptions& options);

// Euler angles of the controllers and URDF: R = Rz(a) Ry(b) Rx(c), returned as (a, b, c) in radians (KUKA A,
// B, C; Fanuc R, P, W; URDF yaw, pitch, roll).
Eigen::Vector3d ZyxAngles(const Eigen::Quaterniond& q);
Eigen::Quaterniond FromZyxAngles(const Eigen::Vector3d& abc_rad);

}  // namespace cellcal
