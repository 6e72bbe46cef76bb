// The dataset writers (docs/format.md): cell.yaml, snapshots.csv in the robot's declared units and rotation
// convention, observations.csv, and a whole dataset directory written atomically with its truth.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "io/atomic_file.h"
#include "io/dataset_io.h"
#include "io/frame_file.h"
#include "io/table_reader.h"
#include "io/text_format.h"
#include "io/yaml_field.h"
#include "io/yaml_writer.h"
#include "problems/pose_values.h"

namespace cellcal {

namespace {

// A list of names in flow style: `key: [a, b]`.
void WriteList(const char* key, const std::vector<std::string>& v, std::ostringstream& o) {
  o << key << ": [";
  for (size_t i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
  o << "]\n";
}

// A joint's estimate list and prior sigmas, as ", estimate: [...], sigma_mm: S, sigma_deg: S" (what is set).
std::string JointCalibrationYaml(const DhJoint& j) {
  std::ostringstream o;
  if (j.estimate) {
    o << ", estimate: [";
    bool first = true;
    for (int p = 0; p < kDhParametersPerJoint; ++p)
      if ((*j.estimate)[p]) o << (first ? "" : ", ") << kDhParameterNames[p], first = false;
    o << "]";
  }
  if (j.prior_sigma[0] > 0) o << ", sigma_mm: " << FormatDouble(j.prior_sigma[0] * 1e3);
  if (j.prior_sigma[1] > 0) o << ", sigma_deg: " << FormatDouble(RadToDeg(j.prior_sigma[1]));
  return o.str();
}

}  // namespace

std::string KinematicsYaml(const KinematicModel& k, AngleUnit joint_unit, const std::string& indent) {
  std::ostringstream o;
  o << indent << "convention: " << (k.convention == DhConvention::kStandard ? "dh" : "modified_dh") << "\n"
    << indent << "joint_unit: " << (joint_unit == AngleUnit::kDegree ? "deg" : "rad") << "\n"
    << indent << "base: " << PoseYaml(k.world_from_base) << "\n"
    << indent << "flange: " << PoseYaml(k.last_from_flange) << "\n"
    << indent << "joints:\n";
  for (const DhJoint& j : k.joints)
    o << indent << "  - {name: " << j.name << ", a_m: " << FormatDouble(j.a_m)
      << ", alpha_rad: " << FormatDouble(j.alpha_rad) << ", d_m: " << FormatDouble(j.d_m)
      << ", theta_offset_rad: " << FormatDouble(j.theta_offset_rad) << JointCalibrationYaml(j) << "}\n";
  return o.str();
}

namespace {

// The robot section: its repeatability and how its poses are written.
void WriteRobot(const Robot& r, std::ostringstream& o) {
  o << "robot:\n  noise: {translation_mm: " << FormatDouble(r.noise_translation_m * 1e3)
    << ", rotation_deg: " << FormatDouble(RadToDeg(r.noise_rotation_rad)) << "}\n";
  o << "  poses: {length_unit: " << (r.pose_length_unit == LengthUnit::kMetre ? "m" : "mm")
    << ", rotation: " << RotationTypeName(r.pose_rotation.type);
  if (r.pose_rotation.type == RotationType::kEulerDeg || r.pose_rotation.type == RotationType::kEulerRad)
    o << ", euler_sequence: " << r.pose_rotation.euler_sequence << ", euler_frame: "
      << (r.pose_rotation.euler_frame == EulerFrame::kIntrinsic ? "intrinsic" : "extrinsic");
  if (r.pose_direction == PoseDirection::kFlangeFromWorld) o << ", direction: flange_from_world";
  o << "}\n";
  if (r.kinematics) o << "  kinematics:\n" << KinematicsYaml(*r.kinematics, r.joint_unit, "    ");
}

// One entry of the cameras list.
void WriteCamera(const Camera& cam, std::ostringstream& o) {
  const auto& in = cam.intrinsics;
  o << "  - name: " << cam.name << "\n    mount: " << cam.mount.ToString() << "\n";
  o << "    intrinsics: {width_px: " << in.width_px << ", height_px: " << in.height_px
    << ", fx_px: " << FormatDouble(in.fx_px) << ", fy_px: " << FormatDouble(in.fy_px)
    << ", cx_px: " << FormatDouble(in.cx_px) << ", cy_px: " << FormatDouble(in.cy_px)
    << ", distortion: " << Vec(in.distortion.data(), static_cast<int>(in.distortion.size())) << "}\n";
  o << "    pixel_noise_px: " << (cam.pixel_noise_learned ? "learn" : FormatDouble(cam.pixel_noise_px))
    << "\n";
  if (cam.intrinsics_sigma)
    o << "    intrinsics_sigma: {focal_px: " << FormatDouble(cam.intrinsics_sigma->focal_px)
      << ", center_px: " << FormatDouble(cam.intrinsics_sigma->center_px) << ", distortion: "
      << Vec(cam.intrinsics_sigma->distortion.data(),
             static_cast<int>(cam.intrinsics_sigma->distortion.size()))
      << "}\n";
  if (cam.intrinsics_covariance && !cam.intrinsics_sigma) {
    const Eigen::MatrixXd& m = *cam.intrinsics_covariance;
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major = m;
    o << "    intrinsics_covariance: " << Vec(row_major.data(), static_cast<int>(m.size())) << "\n";
  }
  if (cam.mount_from_camera) o << "    extrinsics: " << PoseYaml(*cam.mount_from_camera) << "\n";
  if (cam.fixed) o << "    fixed: true\n";
}

// The keys of a target's geometry, by its kind.
void WriteGeometry(const TargetGeometry& g, std::ostringstream& o) {
  switch (g.kind) {
    case TargetKind::kMarker:
      o << "    dictionary: " << g.dictionary << "\n    id: " << g.marker_id << "\n    "
        << LengthKey("side", g.marker_side_m) << "\n";
      break;
    case TargetKind::kArucoGrid:
      o << "    dictionary: " << g.dictionary << "\n    first_id: " << g.marker_id
        << "\n    markers_x: " << g.cols << "\n    markers_y: " << g.rows << "\n    "
        << LengthKey("side", g.marker_side_m) << "\n    " << LengthKey("separation", g.separation_m) << "\n";
      break;
    case TargetKind::kChessboard:
      o << "    cols: " << g.cols << "\n    rows: " << g.rows << "\n    " << LengthKey("square", g.square_m)
        << "\n";
      break;
    case TargetKind::kCharuco:
      o << "    dictionary: " << g.dictionary << "\n    first_id: " << g.marker_id
        << "\n    squares_x: " << g.cols << "\n    squares_y: " << g.rows << "\n    "
        << LengthKey("square", g.square_m) << "\n    " << LengthKey("marker_side", g.marker_side_m) << "\n";
      break;
    case TargetKind::kCircleGrid:
    case TargetKind::kAsymmetricCircleGrid:
      o << "    cols: " << g.cols << "\n    rows: " << g.rows << "\n    " << LengthKey("spacing", g.square_m)
        << "\n";
      if (g.origin_dot) o << "    origin_dot: true\n";
      break;
    case TargetKind::kPoints:
      o << "    points:\n";
      for (const auto& p : g.points)
        o << "      - {id: " << p.id << ", position_m: " << Vec(p.position_m.data(), 3) << "}\n";
      break;
  }
}

// One entry of the targets list.
void WriteTarget(const Target& t, std::ostringstream& o) {
  o << "  - name: " << t.name << "\n    kind: " << TargetKindName(t.geometry.kind)
    << "\n    mount: " << t.mount.ToString() << "\n";
  WriteGeometry(t.geometry, o);
  if (t.mount_from_target) o << "    offset: " << PoseYaml(*t.mount_from_target) << "\n";
  if (t.prior == OffsetPrior::kFixed) o << "    offset_prior: fixed\n";
  if (t.prior == OffsetPrior::kPrior)
    o << "    offset_prior: {translation_mm: " << FormatDouble(t.prior_sigma_translation_m * 1e3)
      << ", rotation_deg: " << FormatDouble(RadToDeg(t.prior_sigma_rotation_rad)) << "}\n";
}

}  // namespace

std::string CellYamlText(const Dataset& d) {
  const Cell& c = d.cell;
  std::ostringstream o;
  o << "# cellcal cell description (docs/format.md). Poses are parent_from_child: translation in metres (or\n"
       "# translation_mm), rotation as declared by its key. Noise values are 1-sigma per axis.\n";
  o << "format: " << kFormatVersion << "\n";
  WriteList("sessions", c.sessions, o);
  if (!c.objects.empty()) WriteList("objects", c.objects, o);
  if (!c.boards.empty()) WriteList("boards", c.boards, o);
  if (c.robot.present) WriteRobot(c.robot, o);
  o << "cameras:\n";
  for (const Camera& cam : c.cameras) WriteCamera(cam, o);
  o << "targets:\n";
  for (const Target& t : c.targets) WriteTarget(t, o);
  o << "files: {snapshots: snapshots.csv, observations: observations.csv}\n";
  return o.str();
}

namespace {

// 15 significant digits where they give `v` back within 4 units in the last place, else the shortest exact
// form.
std::string FormatAsRead(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  const double back = std::strtod(buf, nullptr);
  const double ulp = std::abs(std::nextafter(v, INFINITY) - v);
  return std::abs(back - v) <= 4 * ulp ? std::string(buf) : FormatDouble(v);
}

}  // namespace

std::string SnapshotsCsvText(const Dataset& d, bool as_read) {
  const Robot& r = d.cell.robot;
  std::string s;
  if (r.present) {
    s += std::string("# measured ") +
         (r.pose_direction == PoseDirection::kWorldFromFlange ? "world_from_flange" : "flange_from_world") +
         ": tx,ty,tz in " + (r.pose_length_unit == LengthUnit::kMetre ? "m" : "mm") + ", r1.. as " +
         RotationTypeName(r.pose_rotation.type);
    if (r.pose_rotation.type == RotationType::kEulerDeg || r.pose_rotation.type == RotationType::kEulerRad)
      s += " " + r.pose_rotation.euler_sequence +
           (r.pose_rotation.euler_frame == EulerFrame::kIntrinsic ? " intrinsic" : " extrinsic");
    s += " (cell.yaml robot.poses)\n";
  }
  auto header = SnapshotHeader(r);
  const int joints = r.kinematics ? r.kinematics->num_joints() : 0;
  const bool with_joints = joints > 0 && !d.snapshots.empty() &&
                           std::all_of(d.snapshots.begin(), d.snapshots.end(), [&](const Snapshot& k) {
                             return static_cast<int>(k.joint_angles_rad.size()) == joints;
                           });
  if (with_joints)
    for (const std::string& c : JointColumns(*r.kinematics)) header.push_back(c);
  const bool timed =
      std::all_of(d.snapshots.begin(), d.snapshots.end(), [](const Snapshot& k) { return k.time_s; });
  if (timed && !d.snapshots.empty()) header.push_back("time_s");
  for (size_t i = 0; i < header.size(); ++i) s += (i ? "," : "") + header[i];
  s += "\n";
  for (const Snapshot& snap : d.snapshots) {
    s += std::to_string(snap.id) + "," + d.cell.sessions[snap.session];
    if (r.present)
      for (double v : ReportedValuesFromPose(r, *snap.measured_world_from_flange))
        s += "," + (as_read ? FormatAsRead(v) : FormatDouble(v));
    if (with_joints)
      for (double q : snap.joint_angles_rad)
        s += "," + FormatDouble(r.joint_unit == AngleUnit::kDegree ? RadToDeg(q) : q);
    if (timed) s += "," + FormatDouble(*snap.time_s);
    s += "\n";
  }
  return s;
}

std::string ObservationsCsvText(const Dataset& d) {
  std::string s = "snapshot,camera,target,point,u_px,v_px\n";
  s.reserve(d.observations.size() * 48);
  for (const Observation& o : d.observations) {
    s += std::to_string(d.snapshots[o.snapshot].id);
    s += ',';
    s += d.cell.cameras[o.camera].name;
    s += ',';
    s += d.cell.targets[o.target].name;
    s += ',';
    s += std::to_string(o.point);
    s += ',';
    s += FormatFixed(o.u_px, 6);
    s += ',';
    s += FormatFixed(o.v_px, 6);
    s += '\n';
  }
  return s;
}
void WriteDataset(const std::string& dir, const Dataset& d, const Truth* truth) {
  std::map<std::string, std::string> files = {{"cell.yaml", CellYamlText(d)},
                                              {"snapshots.csv", SnapshotsCsvText(d)},
                                              {"observations.csv", ObservationsCsvText(d)}};
  if (truth) files["truth.yaml"] = TruthYamlText(*truth);
  WriteDirectoryAtomically(dir, files, {"cell.yaml", "snapshots.csv", "observations.csv", "truth.yaml"},
                           "a simulated dataset");
}

}  // namespace cellcal
