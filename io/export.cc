// Implementation of the exports (see export.h; the conventions of every format in docs/export.md).
#include "io/export.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "io/cell_reader.h"
#include "io/frame_file.h"
#include "io/intrinsics_io.h"
#include "io/localisation_io.h"
#include "io/text_format.h"
#include "io/yaml_field.h"
#include "problems/errors.h"
#include "problems/kinematics.h"

namespace cellcal {
namespace {

std::string Fmt(double v) { return FormatDouble(v == 0 ? 0.0 : v); }  // no "-0"

// A number YAML 1.1 readers (PyYAML's safe_load, as Kalibr uses) take as a float: with a decimal point in the
// mantissa ("525.0", "1.0e-05"); "525" would be an integer and "1e-05" a string.
std::string FmtYaml11Float(double v) {
  std::string s = Fmt(v);
  if (s.find_first_of("ni") != std::string::npos) return s;  // nan, inf: not written for a valid result
  const size_t e = s.find_first_of("eE");
  const std::string mantissa = s.substr(0, e);
  if (mantissa.find('.') == std::string::npos) s.insert(e == std::string::npos ? s.size() : e, ".0");
  return s;
}

// The part of a frame name after its kind: camera/NAME -> NAME, object/NAME@SESSION -> NAME, SESSION.
std::pair<std::string, std::string> NameAndSession(const std::string& frame) {
  std::string rest = frame.substr(frame.find('/') + 1);
  const size_t at = rest.find('@');
  if (at == std::string::npos) return {rest, ""};
  return {rest.substr(0, at), rest.substr(at + 1)};
}

// A frame's name for a controller program: NAME, or NAME_SESSION for an object's pose in a session.
std::string Label(const ExportFrame& f) {
  const auto [name, session] = NameAndSession(f.name);
  return session.empty() ? name : name + "_" + session;
}

// An identifier for a controller program: letters, digits and '_', starting with a letter, at most 32.
std::string Identifier(const std::string& prefix, const std::string& name) {
  std::string s = prefix;
  for (char c : name) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return s.substr(0, 32);
}

std::string Comment(const ExportFrame& f) {
  return f.name + ": " + f.parent_link + " -> " + f.link + " (" +
         (f.kind == FrameKind::kHandEye  ? "flange_from_camera"
          : f.kind == FrameKind::kCamera ? "world_from_camera"
          : f.kind == FrameKind::kObject ? "world_from_object"
                                         : "mount_from_target") +
         ")";
}

std::string Json(const std::vector<ExportFrame>& frames, const ExportOptions& opt, const Calibration& cal) {
  nlohmann::json j;
  j["format"] = "cellcal frames";
  j["version"] = 1;
  j["conventions"] = {
      {"pose", "parent_from_child: p_parent = R p_child + t"},
      {"translation", "metres"},
      {"quaternion_wxyz", "Hamilton, unit, w first"},
      {"covariance_rad_m",
       "6x6 row-major over [rotation (rad); translation (m)] in the parent frame, "
       "R' = Exp(theta) R, t' = t + dt (docs/uncertainty.md §2); null when not computed"},
      {"covariance_ros",
       "the same covariance in ROS geometry_msgs/PoseWithCovariance order: 6x6 row-major over "
       "[x, y, z (m); rotation about the parent's fixed x, y, z (rad)]"}};
  j["base_link"] = opt.base_link;
  j["flange_link"] = opt.flange_link;
  j["frames"] = nlohmann::json::array();
  for (const ExportFrame& f : frames) {
    const Pose& p = f.parent_from_child;
    nlohmann::json e = {
        {"frame", f.name},
        {"kind", FrameKindName(f.kind)},
        {"link", f.link},
        {"parent_link", f.parent_link},
        {"translation_m", {p.translation.x(), p.translation.y(), p.translation.z()}},
        {"quaternion_wxyz", {p.rotation.w(), p.rotation.x(), p.rotation.y(), p.rotation.z()}}};
    if (f.covariance) {
      std::vector<double> c(36), ros(36);
      for (int i = 0; i < 36; ++i) c[i] = (*f.covariance)(i / 6, i % 6);
      // ROS PoseWithCovariance: [x, y, z, rotation about the fixed x, y, z], translation first.
      for (int i = 0; i < 36; ++i) ros[i] = (*f.covariance)((i / 6 + 3) % 6, (i % 6 + 3) % 6);
      e["covariance_rad_m"] = c;
      e["covariance_ros"] = ros;
    } else {
      e["covariance_rad_m"] = nullptr;
      e["covariance_ros"] = nullptr;
    }
    j["frames"].push_back(e);
  }
  j["cameras"] = nlohmann::json::object();
  for (const CalibratedCamera& c : cal.cameras) {
    const CameraIntrinsics& in = c.intrinsics;
    j["cameras"][c.name] = {{"width_px", in.width_px},    {"height_px", in.height_px}, {"fx_px", in.fx_px},
                            {"fy_px", in.fy_px},          {"cx_px", in.cx_px},         {"cy_px", in.cy_px},
                            {"distortion", in.distortion}};
  }
  return j.dump(2) + "\n";
}

// The rotation from a camera's optical frame (z forward, x right, y down) to its body link (x forward, y
// left, z up; REP 103): body x = optical z, body y = -optical x, body z = -optical y.
Eigen::Quaterniond BodyFromOptical() {
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Eigen::Quaterniond(r);
}

// The frames as URDF and tf carry them: with camera_body_links, each camera NAME_optical_frame becomes
// NAME_link below its mount (at the same origin, turned to body axes) and NAME_optical_frame below that by
// the fixed optical rotation, so that the chain composes to the calibrated optical frame.
std::vector<ExportFrame> TfFrames(const std::vector<ExportFrame>& frames, const ExportOptions& opt) {
  if (!opt.camera_body_links) return frames;
  std::vector<ExportFrame> out;
  const Pose body_from_optical(BodyFromOptical(), Eigen::Vector3d::Zero());
  for (const ExportFrame& f : frames) {
    if (f.kind != FrameKind::kCamera && f.kind != FrameKind::kHandEye) {
      out.push_back(f);
      continue;
    }
    const std::string name = f.link.substr(0, f.link.size() - std::string("_optical_frame").size());
    ExportFrame body = f, optical = f;
    body.link = name + "_link";
    body.parent_from_child = f.parent_from_child * body_from_optical.Inverse();
    body.covariance.reset();
    optical.parent_link = body.link;
    optical.parent_from_child = body_from_optical;
    optical.covariance.reset();
    optical.name = "";  // the fixed optical rotation, not a calibrated frame
    out.push_back(body);
    out.push_back(optical);
  }
  return out;
}

std::string JointComment(const ExportFrame& f) {
  return f.name.empty() ? f.parent_link + " -> " + f.link + " (the optical frame: z forward, x right, y down)"
                        : Comment(f);
}

// The links and fixed joints, indented for a <robot> or a xacro macro; a parent link in `rename` is written
// under its new name (xacro: the base and tool frames as "${base_frame}", "${tool_frame}").
std::string UrdfJoints(const std::vector<ExportFrame>& frames,
                       const std::map<std::string, std::string>& rename,
                       const std::string& indent) {
  auto named = [&](const std::string& link) {
    const auto it = rename.find(link);
    return it == rename.end() ? link : it->second;
  };
  std::ostringstream o;
  for (const ExportFrame& f : frames) {
    const Eigen::Vector3d ypr = ZyxAngles(f.parent_from_child.rotation);
    const Eigen::Vector3d& t = f.parent_from_child.translation;
    o << indent << "<!-- " << JointComment(f) << " -->\n"
      << indent << "<link name=\"" << f.link << "\"/>\n"
      << indent << "<joint name=\"" << f.link << "_joint\" type=\"fixed\">\n"
      << indent << "  <parent link=\"" << named(f.parent_link) << "\"/>\n"
      << indent << "  <child link=\"" << f.link << "\"/>\n"
      << indent << "  <origin xyz=\"" << Fmt(t.x()) << " " << Fmt(t.y()) << " " << Fmt(t.z()) << "\" rpy=\""
      << Fmt(ypr[2]) << " " << Fmt(ypr[1]) << " " << Fmt(ypr[0]) << "\"/>\n"
      << indent << "</joint>\n";
  }
  return o.str();
}

// The calibrated arm of a result (its kinematic_model section) and each theta offset's correction (rad,
// from kinematic_calibration); nullopt for a result without kinematics.
struct ResultArm {
  KinematicModel model;
  std::vector<double> theta_correction_rad;
};
std::optional<ResultArm> ReadResultArm(const std::string& result_path) {
  const YamlField root = YamlField::Load(result_path, result_path);
  const auto section = root.Find("kinematic_model");
  if (!section) return std::nullopt;
  ResultArm arm;
  AngleUnit unit = AngleUnit::kRadian;
  arm.model = ReadKinematics(*section, &unit);
  arm.theta_correction_rad.assign(arm.model.num_joints(), 0.0);
  if (const auto cal = root.Find("kinematic_calibration"))
    for (const YamlField& e : cal->Elements()) {
      const std::string name = e.Get("parameter").AsString();
      for (int j = 0; j < arm.model.num_joints(); ++j)
        if (name == arm.model.joints[j].name + ".theta_offset")
          arm.theta_correction_rad[j] = DegToRad(e.Get("correction").AsDouble());
    }
  return arm;
}

// The arm as revolute joints from base_link to flange_link (JointOrigins: each joint's origin, z its axis),
// every joint's theta offset correction in <calibration rising=...> (the origins already hold it).
std::string UrdfArm(const ResultArm& arm, const ExportOptions& opt) {
  const std::vector<Pose> origins = JointOrigins(arm.model);
  std::ostringstream o;
  std::string parent = opt.base_link;
  for (size_t i = 0; i < origins.size(); ++i) {
    const bool last = i + 1 == origins.size();
    const std::string child = last ? opt.flange_link : arm.model.joints[i].name + "_link";
    const Eigen::Vector3d ypr = ZyxAngles(origins[i].rotation);
    const Eigen::Vector3d& t = origins[i].translation;
    o << "  <link name=\"" << child << "\"/>\n"
      << "  <joint name=\"" << (last ? "cellcal_flange" : arm.model.joints[i].name) << "\" type=\""
      << (last ? "fixed" : "revolute") << "\">\n"
      << "    <parent link=\"" << parent << "\"/>\n    <child link=\"" << child << "\"/>\n"
      << "    <origin xyz=\"" << Fmt(t.x()) << " " << Fmt(t.y()) << " " << Fmt(t.z()) << "\" rpy=\""
      << Fmt(ypr[2]) << " " << Fmt(ypr[1]) << " " << Fmt(ypr[0]) << "\"/>\n";
    if (!last)
      o << "    <axis xyz=\"0 0 1\"/>\n"
        << "    <limit lower=\"" << Fmt(-2 * kPi) << "\" upper=\"" << Fmt(2 * kPi)
        << "\" effort=\"0\" velocity=\"0\"/>\n"
        << "    <calibration rising=\"" << Fmt(arm.theta_correction_rad[i]) << "\"/>\n";
    o << "  </joint>\n";
    parent = child;
  }
  return o.str();
}

// The DH corrections as a UR controller's calibration holds them (delta_theta, delta_a, delta_d, delta_alpha
// per joint, rad and m; ur_calibration reads the same four lists), with their sigmas.
std::string DhDeltas(const std::string& result_path) {
  const YamlField root = YamlField::Load(result_path, result_path);
  const auto cal = root.Find("kinematic_calibration");
  if (!cal)
    throw InputError(result_path +
                     ": kinematic_calibration: missing (the solve had no kinematic model; see "
                     "docs/kinematics.md)");
  std::vector<std::string> joints;
  std::map<std::string, std::array<std::pair<double, double>, 4>> by_joint;  // (correction, sigma), SI
  for (const YamlField& e : cal->Elements()) {
    const std::string name = e.Get("parameter").AsString();
    const size_t dot = name.rfind('.');
    const std::string joint = name.substr(0, dot), parameter = name.substr(dot + 1);
    const auto at = std::find(kDhParameterNames.begin(), kDhParameterNames.end(), parameter);
    if (dot == std::string::npos || at == kDhParameterNames.end())
      e.Get("parameter").Fail("expected JOINT.a, JOINT.alpha, JOINT.d or JOINT.theta_offset");
    if (!by_joint.count(joint)) joints.push_back(joint);
    const double unit = e.Get("unit").AsString() == "mm" ? 1e-3 : DegToRad(1.0);
    by_joint[joint][at - kDhParameterNames.begin()] = {
        e.Get("correction").AsDouble() * unit, e.Has("sigma") ? e.Get("sigma").AsDouble() * unit : 0.0};
  }
  std::ostringstream o;
  o << "# cellcal export of " << result_path
    << ": the arm's DH corrections from its declared model, per joint\n"
    << "# in joint order, as a UR controller's calibration holds them (rad and m); sigma_*: 1-sigma of "
       "each.\n"
    << "joints: [";
  for (size_t i = 0; i < joints.size(); ++i) o << (i ? ", " : "") << joints[i];
  o << "]\n";
  const std::pair<const char*, int> lists[4] = {{"theta", 3}, {"a", 0}, {"d", 2}, {"alpha", 1}};
  for (const char* prefix : {"delta_", "sigma_"})
    for (const auto& [name, p] : lists) {
      o << prefix << name << ": [";
      for (size_t i = 0; i < joints.size(); ++i) {
        const auto& v = by_joint[joints[i]][p];
        o << (i ? ", " : "") << Fmt(prefix[0] == 'd' ? v.first : v.second);
      }
      o << "]\n";
    }
  return o.str();
}

bool UsesLink(const std::vector<ExportFrame>& frames, const std::string& link) {
  for (const ExportFrame& f : frames)
    if (f.parent_link == link) return true;
  return false;
}

// A complete URDF (check_urdf accepts it): the base frame is its root, the tool frame hangs from it by a
// floating joint that stands for the arm. For the robot's own URDF, use the xacro macro instead.
std::string Urdf(const std::vector<ExportFrame>& frames,
                 const ExportOptions& opt,
                 const std::string& source) {
  const std::vector<ExportFrame> tf = TfFrames(frames, opt);
  const std::optional<ResultArm> arm = ReadResultArm(source);
  std::ostringstream o;
  if (arm) {
    o << "<?xml version=\"1.0\"?>\n"
      << "<!-- cellcal export of " << source << ": the calibrated arm and frames. The arm's joints from "
      << opt.base_link << " to " << opt.flange_link << "\n     are revolute about their z, their origins the "
      << "calibrated kinematics (theta offsets included; <calibration rising> repeats each joint's\n     "
         "offset "
      << "correction in rad, for the record: do not apply it twice). Joint limits are not calibrated: take "
      << "the robot's own.\n     origin: xyz in metres, rpy = roll about x, pitch about y, yaw about z, "
      << "fixed axes (R = Rz(yaw) Ry(pitch) Rx(roll)). -->\n"
      << "<robot name=\"cellcal_arm\">\n  <link name=\"" << opt.base_link << "\"/>\n"
      << UrdfArm(*arm, opt) << UrdfJoints(tf, {}, "  ") << "</robot>\n";
    return o.str();
  }
  o << "<?xml version=\"1.0\"?>\n"
    << "<!-- cellcal export of " << source << ": the calibrated frames as fixed joints, parent -> child.\n"
    << "     A whole URDF: " << opt.base_link
    << " is the root and the joint cellcal_arm (floating) stands for "
    << "the arm\n     up to " << opt.flange_link << ". To add the frames to the robot's URDF, use "
    << "--format=xacro. origin: xyz in metres,\n     rpy = roll about x, pitch about y, yaw about z, fixed "
    << "axes (R = Rz(yaw) Ry(pitch) Rx(roll)). -->\n"
    << "<robot name=\"cellcal_frames\">\n"
    << "  <link name=\"" << opt.base_link << "\"/>\n";
  if (UsesLink(tf, opt.flange_link))
    o << "  <link name=\"" << opt.flange_link << "\"/>\n"
      << "  <joint name=\"cellcal_arm\" type=\"floating\">\n"
      << "    <parent link=\"" << opt.base_link << "\"/>\n"
      << "    <child link=\"" << opt.flange_link << "\"/>\n"
      << "  </joint>\n";
  o << UrdfJoints(tf, {}, "  ") << "</robot>\n";
  return o.str();
}

// A xacro macro to include in the robot's URDF: <xacro:cellcal_frames base_frame="..." tool_frame="..."/>
// attaches every calibrated frame to the robot's own links.
std::string Xacro(const std::vector<ExportFrame>& frames,
                  const ExportOptions& opt,
                  const std::string& source) {
  const std::vector<ExportFrame> tf = TfFrames(frames, opt);
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n"
    << "<!-- cellcal export of " << source << ": the calibrated frames as a xacro macro. In the robot's "
    << "xacro:\n       <xacro:include filename=\"THIS_FILE\"/>\n       <xacro:cellcal_frames base_frame=\""
    << opt.base_link << "\" tool_frame=\"" << opt.flange_link << "\"/>\n     base_frame is the link the "
    << "controller reports flange poses in, tool_frame the flange. -->\n"
    << "<robot xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n"
    << "  <xacro:macro name=\"cellcal_frames\" params=\"base_frame:=" << opt.base_link
    << " tool_frame:=" << opt.flange_link << "\">\n"
    << UrdfJoints(tf, {{opt.base_link, "${base_frame}"}, {opt.flange_link, "${tool_frame}"}}, "    ")
    << "  </xacro:macro>\n</robot>\n";
  return o.str();
}

std::map<std::string, std::string> Ros(const std::vector<ExportFrame>& calibrated,
                                       const ExportOptions& opt,
                                       const std::string& source) {
  const std::vector<ExportFrame> frames = TfFrames(calibrated, opt);
  std::ostringstream py, xml, tf;
  py << "# cellcal export of " << source
     << ": static transforms parent -> child (tf2: frame_id is the parent).\n"
     << "from launch import LaunchDescription\nfrom launch_ros.actions import Node\n\n\n"
     << "def generate_launch_description():\n    return LaunchDescription([\n";
  xml << "<?xml version=\"1.0\"?>\n<!-- cellcal export of " << source
      << ": static transforms parent -> child; args: x y z qx qy qz qw frame_id child_frame_id "
         "-->\n<launch>\n";
  tf << "# cellcal export of " << source
     << ": geometry_msgs/TransformStamped per frame; header.frame_id is the parent, translation in metres\n"
     << "transforms:\n";
  for (const ExportFrame& f : frames) {
    const Eigen::Vector3d& t = f.parent_from_child.translation;
    const Eigen::Quaterniond& q = f.parent_from_child.rotation;
    py << "        # " << JointComment(f) << "\n"
       << "        Node(package=\"tf2_ros\", executable=\"static_transform_publisher\", name=\"cellcal_"
       << f.link << "\",\n             arguments=[\"--x\", \"" << Fmt(t.x()) << "\", \"--y\", \""
       << Fmt(t.y()) << "\", \"--z\", \"" << Fmt(t.z()) << "\",\n                        \"--qx\", \""
       << Fmt(q.x()) << "\", \"--qy\", \"" << Fmt(q.y()) << "\", \"--qz\", \"" << Fmt(q.z())
       << "\", \"--qw\", \"" << Fmt(q.w()) << "\",\n"
       << "                        \"--frame-id\", \"" << f.parent_link << "\", \"--child-frame-id\", \""
       << f.link << "\"]),\n";
    xml << "  <!-- " << JointComment(f) << " -->\n"
        << "  <node pkg=\"tf2_ros\" type=\"static_transform_publisher\" name=\"cellcal_" << f.link << "\"\n"
        << "        args=\"" << Fmt(t.x()) << " " << Fmt(t.y()) << " " << Fmt(t.z()) << " " << Fmt(q.x())
        << " " << Fmt(q.y()) << " " << Fmt(q.z()) << " " << Fmt(q.w()) << " " << f.parent_link << " "
        << f.link << "\"/>\n";
    tf << "  - header: {frame_id: " << f.parent_link << "}\n"
       << "    child_frame_id: " << f.link << "\n"
       << "    transform:\n"
       << "      translation: {x: " << Fmt(t.x()) << ", y: " << Fmt(t.y()) << ", z: " << Fmt(t.z()) << "}\n"
       << "      rotation: {x: " << Fmt(q.x()) << ", y: " << Fmt(q.y()) << ", z: " << Fmt(q.z())
       << ", w: " << Fmt(q.w()) << "}\n";
  }
  py << "    ])\n";
  xml << "</launch>\n";
  return {{"cellcal_frames.launch.py", py.str()},
          {"cellcal_frames.launch", xml.str()},
          {"cellcal_frames_tf2.yaml", tf.str()}};
}

std::map<std::string, std::string> CameraInfo(const Calibration& cal) {
  std::map<std::string, std::string> files;
  for (const CalibratedCamera& c : cal.cameras) {
    const auto ros = RosCameraInfoText(c.intrinsics, c.name);
    if (!ros)
      throw InputError(
          "export --format=camera_info: camera " + c.name + " has " +
          std::to_string(c.intrinsics.distortion.size()) +
          " distortion coefficients, more than ROS's models (plumb_bob 5, rational_polynomial 8) hold");
    files[c.name + "_camera_info.yaml"] = *ros;
    // OpenCV FileStorage YAML, as cv::FileStorage writes it (read by cv::FileStorage and by cell.yaml's
    // intrinsics_file).
    const CameraIntrinsics& in = c.intrinsics;
    std::ostringstream o;
    o << "%YAML:1.0\n---\nimage_width: " << in.width_px << "\nimage_height: " << in.height_px
      << "\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ " << Fmt(in.fx_px)
      << ", 0., " << Fmt(in.cx_px) << ", 0., " << Fmt(in.fy_px) << ", " << Fmt(in.cy_px)
      << ", 0., 0., 1. ]\n";
    if (!in.distortion.empty()) {
      o << "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: " << in.distortion.size()
        << "\n   dt: d\n   data: [ ";
      for (size_t i = 0; i < in.distortion.size(); ++i) o << (i ? ", " : "") << Fmt(in.distortion[i]);
      o << " ]\n";
    }
    files[c.name + ".yml"] = o.str();
  }
  return files;
}

// The marker frame easy_handeye's tracker would publish: a target that does not move with the camera (on the
// flange for a camera fixed in the world, elsewhere for one on the flange); "marker" when there is none.
std::string MarkerLink(const std::vector<ExportFrame>& frames, bool eye_on_hand, const ExportOptions& opt) {
  for (const ExportFrame& f : frames)
    if (f.kind == FrameKind::kTarget && (f.parent_link == opt.flange_link) != eye_on_hand) return f.link;
  return "marker";
}

// easy_handeye's calibration files, one pair per camera (docs/export.md): ROS 1 easy_handeye's
// NAMESPACE.yaml, read by HandeyeCalibration.from_dict (parameters and x, y, z, qx, qy, qz, qw), and
// easy_handeye2's NAME.calib, a HandeyeCalibration message (parameters and a geometry_msgs/Transform). The
// transform is robot_effector_frame -> tracking_base_frame (eye on hand) or robot_base_frame ->
// tracking_base_frame (eye on base): cellcal's flange_from_camera or world_from_camera, the camera's optical
// frame being the tracking base. Numbers are YAML 1.1 floats: both read them with PyYAML, and ROS 2 message
// fields refuse an integer for a float64.
std::map<std::string, std::string> EasyHandeye(const std::vector<ExportFrame>& frames,
                                               const ExportOptions& opt,
                                               const std::string& source) {
  std::map<std::string, std::string> files;
  for (const ExportFrame& f : frames) {
    if (f.kind != FrameKind::kCamera && f.kind != FrameKind::kHandEye) continue;
    const bool on_hand = f.kind == FrameKind::kHandEye;
    const std::string camera = NameAndSession(f.name).first, marker = MarkerLink(frames, on_hand, opt);
    const std::string ros1 = camera + (on_hand ? "_eye_on_hand" : "_eye_on_base");
    const std::string ros2 = camera + (on_hand ? "_eye_in_hand" : "_eye_on_base");
    const Eigen::Vector3d& t = f.parent_from_child.translation;
    const Eigen::Quaterniond& q = f.parent_from_child.rotation;
    const std::string frames_yaml =
        "  robot_base_frame: " + opt.base_link + "\n  robot_effector_frame: " + opt.flange_link +
        "\n  tracking_base_frame: " + f.link + "\n  tracking_marker_frame: " + marker + "\n";
    std::ostringstream a, b;
    a << "# cellcal export of " << source << " for easy_handeye (ROS 1): " << Comment(f)
      << ".\n# Copy to ~/.ros/easy_handeye/ and run: roslaunch easy_handeye publish.launch namespace_prefix:="
      << camera << " eye_on_hand:=" << (on_hand ? "true" : "false") << "\nparameters:\n  namespace: /" << ros1
      << "/\n  move_group_namespace: /\n  move_group: manipulator\n  eye_on_hand: "
      << (on_hand ? "true" : "false") << "\n"
      << frames_yaml << "transformation:\n  x: " << FmtYaml11Float(t.x())
      << "\n  y: " << FmtYaml11Float(t.y()) << "\n  z: " << FmtYaml11Float(t.z())
      << "\n  qx: " << FmtYaml11Float(q.x()) << "\n  qy: " << FmtYaml11Float(q.y())
      << "\n  qz: " << FmtYaml11Float(q.z()) << "\n  qw: " << FmtYaml11Float(q.w()) << "\n";
    b << "# cellcal export of " << source << " for easy_handeye2 (ROS 2): " << Comment(f)
      << ".\n# Copy to ~/.ros2/easy_handeye2/calibrations/ and run: ros2 launch easy_handeye2 "
         "publish.launch.py name:="
      << ros2 << "\nparameters:\n  name: " << ros2
      << "\n  calibration_type: " << (on_hand ? "eye_in_hand" : "eye_on_base") << "\n"
      << frames_yaml
      << "  freehand_robot_movement: false\n  move_group_namespace: /\n  move_group: manipulator\n"
      << "transform:\n  translation:\n    x: " << FmtYaml11Float(t.x())
      << "\n    y: " << FmtYaml11Float(t.y()) << "\n    z: " << FmtYaml11Float(t.z())
      << "\n  rotation:\n    x: " << FmtYaml11Float(q.x()) << "\n    y: " << FmtYaml11Float(q.y())
      << "\n    z: " << FmtYaml11Float(q.z()) << "\n    w: " << FmtYaml11Float(q.w()) << "\n";
    files[ros1 + ".yaml"] = a.str();
    files[ros2 + ".calib"] = b.str();
  }
  if (files.empty())
    throw InputError("export --format=easy_handeye: " + source + ": the result has no camera");
  return files;
}

std::string Matrix4Rows(const Pose& p, const std::string& indent) {
  const Eigen::Matrix4d m = p.Matrix();
  std::ostringstream o;
  for (int r = 0; r < 4; ++r)
    o << indent << "- [" << FmtYaml11Float(m(r, 0)) << ", " << FmtYaml11Float(m(r, 1)) << ", "
      << FmtYaml11Float(m(r, 2)) << ", " << FmtYaml11Float(m(r, 3)) << "]\n";
  return o.str();
}

std::string Kalibr(const std::vector<ExportFrame>& frames,
                   const Calibration& cal,
                   const std::string& source) {
  std::ostringstream o;
  o << "# cellcal export of " << source << ": a Kalibr camchain of the fixed cameras, cam0 first.\n"
    << "# T_cn_cnm1 maps points of camera n-1 into camera n (4x4, metres); cellcal's world_from_cam0 is "
       "below\n"
    << "# as a comment, since Kalibr has no world frame.\n";
  int n = 0;
  const Pose* previous = nullptr;
  for (const ExportFrame& f : frames) {
    if (f.kind != FrameKind::kCamera) continue;
    const std::string name = NameAndSession(f.name).first;
    const CalibratedCamera& c = cal.cameras[cal.Find(name)];
    const CameraIntrinsics& in = c.intrinsics;
    for (size_t i = 4; i < in.distortion.size(); ++i)
      if (in.distortion[i] != 0)
        throw InputError("export --format=kalibr: camera " + name + ": distortion coefficient " +
                         std::to_string(i + 1) + " is " + Fmt(in.distortion[i]) +
                         ", and Kalibr's radtan model holds 4 (k1, k2, p1, p2): calibrate the camera with "
                         "4 coefficients (cellcal intrinsics --distortion=4) and solve again, or export it "
                         "with --format=camera_info");
    std::vector<double> d = in.distortion;
    d.resize(4, 0.0);
    o << "cam" << n << ":\n"
      << "  camera_model: pinhole\n"
      << "  intrinsics: [" << FmtYaml11Float(in.fx_px) << ", " << FmtYaml11Float(in.fy_px) << ", "
      << FmtYaml11Float(in.cx_px) << ", " << FmtYaml11Float(in.cy_px) << "]\n"
      << "  distortion_model: radtan\n"
      << "  distortion_coeffs: [" << FmtYaml11Float(d[0]) << ", " << FmtYaml11Float(d[1]) << ", "
      << FmtYaml11Float(d[2]) << ", " << FmtYaml11Float(d[3]) << "]\n"
      << "  resolution: [" << in.width_px << ", " << in.height_px << "]\n"
      << "  rostopic: /" << name << "/image_raw\n"
      << "  cam_overlaps: []\n";
    if (previous) {
      o << "  T_cn_cnm1:\n" << Matrix4Rows(f.parent_from_child.Inverse() * *previous, "  ");
    } else {
      std::string m = Matrix4Rows(f.parent_from_child, "  #   ");
      o << "  # world_from_cam0 (cellcal " << f.name << "):\n" << m;
    }
    previous = &f.parent_from_child;
    ++n;
  }
  if (n == 0) throw InputError("export --format=kalibr: the result has no camera fixed in the world");
  for (const ExportFrame& f : frames)
    if (f.kind == FrameKind::kHandEye)
      o << "# " << f.name
        << " is on the flange: not part of a fixed camera chain (see --format=urdf or ros)\n";
  return o.str();
}

// The controllers' frames: work objects (objects, and targets fixed in the world) and tools (cameras and
// targets on the flange).
std::vector<const ExportFrame*> WorkObjects(const std::vector<ExportFrame>& frames,
                                            const ExportOptions& opt) {
  std::vector<const ExportFrame*> out;
  for (const ExportFrame& f : frames)
    // Objects, targets fixed in the world, and the fixed cameras (a vision frame in the robot's base: a
    // camera's measurements turned into robot coordinates through it).
    if (f.kind == FrameKind::kObject ||
        ((f.kind == FrameKind::kTarget || f.kind == FrameKind::kCamera) && f.parent_link == opt.base_link))
      out.push_back(&f);
  return out;
}
std::vector<const ExportFrame*> Tools(const std::vector<ExportFrame>& frames, const ExportOptions& opt) {
  std::vector<const ExportFrame*> out;
  for (const ExportFrame& f : frames)
    if (f.parent_link == opt.flange_link) out.push_back(&f);
  return out;
}

void RequireControllerFrames(const std::vector<const ExportFrame*>& a,
                             const std::vector<const ExportFrame*>& b,
                             const std::string& format) {
  if (a.empty() && b.empty())
    throw InputError(
        "export --format=" + format +
        ": the result has no work object (an object, or a target fixed in the world) and no tool (a "
        "camera or target on the flange)");
}

std::string Abb(const std::vector<ExportFrame>& frames, const ExportOptions& opt, const std::string& source) {
  const auto wobjs = WorkObjects(frames, opt), tools = Tools(frames, opt);
  RequireControllerFrames(wobjs, tools, "abb");
  std::ostringstream o;
  auto pose = [](const Pose& p) {
    const Eigen::Vector3d t = p.translation * 1e3;
    const Eigen::Quaterniond& q = p.rotation;
    return "[[" + Fmt(t.x()) + ", " + Fmt(t.y()) + ", " + Fmt(t.z()) + "], [" + Fmt(q.w()) + ", " +
           Fmt(q.x()) + ", " + Fmt(q.y()) + ", " + Fmt(q.z()) + "]]";
  };
  o << "MODULE cellcal_frames\n"
    << "  ! cellcal export of " << source
    << ". pose: [[x, y, z] mm, [q1, q2, q3, q4]] with q1 the scalar part.\n"
    << "  ! wobjdata: [robhold, ufprog, ufmec, uframe, oframe]: uframe = the frame in the robot's base "
       "(world)\n"
    << "  ! frame, oframe identity. tooldata: [robhold, tframe, tload]: tframe = the frame in the flange "
       "(tool0);\n"
    << "  ! tload's mass (kg) and centre of gravity (mm) are placeholders to set before using the tool.\n";
  for (const ExportFrame* f : wobjs)
    o << "  ! " << Comment(*f) << "\n  PERS wobjdata " << Identifier("wobj_", Label(*f))
      << " := [FALSE, TRUE, \"\", " << pose(f->parent_from_child) << ", [[0, 0, 0], [1, 0, 0, 0]]];\n";
  for (const ExportFrame* f : tools)
    o << "  ! " << Comment(*f) << "\n  PERS tooldata " << Identifier("tool_", NameAndSession(f->name).first)
      << " := [TRUE, " << pose(f->parent_from_child) << ", [0.001, [0, 0, 0.001], [1, 0, 0, 0], 0, 0, 0]];\n";
  o << "ENDMODULE\n";
  return o.str();
}

// X, Y, Z (mm) and three angles (deg) in the given order of ZyxAngles' (a, b, c).
std::string XyzAngles(const Pose& p,
                      const char* names[6],
                      const int order[3],
                      const std::string& separator,
                      const std::string& assign) {
  const Eigen::Vector3d t = p.translation * 1e3;
  const Eigen::Vector3d abc = ZyxAngles(p.rotation) * (180.0 / kPi);
  const double v[6] = {t.x(), t.y(), t.z(), abc[order[0]], abc[order[1]], abc[order[2]]};
  std::string s;
  for (int i = 0; i < 6; ++i) s += (i ? separator : "") + std::string(names[i]) + assign + Fmt(v[i]);
  return s;
}

std::string Kuka(const std::vector<ExportFrame>& frames,
                 const ExportOptions& opt,
                 const std::string& source) {
  const auto bases = WorkObjects(frames, opt), tools = Tools(frames, opt);
  RequireControllerFrames(bases, tools, "kuka");
  const char* names[6] = {"X", "Y", "Z", "A", "B", "C"};
  const int order[3] = {0, 1, 2};
  std::ostringstream o;
  o << "; cellcal export of " << source << ": frames for KUKA KRC ($config.dat), X, Y, Z in mm, A, B, C in\n"
    << "; degrees: A about Z, then B about the new Y, then C about the newest X (R = Rz(A) Ry(B) Rx(C)).\n"
    << "; BASE_DATA: the frame in the robot's base (world) frame; TOOL_DATA: the frame in the flange.\n";
  int n = 0;
  for (const ExportFrame* f : bases)
    o << "; " << Comment(*f) << "\nBASE_DATA[" << ++n << "]={"
      << XyzAngles(f->parent_from_child, names, order, ",", " ") << "}\n";
  n = 0;
  for (const ExportFrame* f : tools)
    o << "; " << Comment(*f) << "\nTOOL_DATA[" << ++n << "]={"
      << XyzAngles(f->parent_from_child, names, order, ",", " ") << "}\n";
  return o.str();
}

std::string Fanuc(const std::vector<ExportFrame>& frames,
                  const ExportOptions& opt,
                  const std::string& source) {
  const auto users = WorkObjects(frames, opt), tools = Tools(frames, opt);
  RequireControllerFrames(users, tools, "fanuc");
  const char* names[6] = {"X", "Y", "Z", "W", "P", "R"};
  const int order[3] = {2, 1, 0};  // W about X, P about Y, R about Z (fixed axes): (c, b, a)
  std::ostringstream o;
  o << "! cellcal export of " << source << ": frames for a Fanuc controller, X, Y, Z in mm, W, P, R in\n"
    << "! degrees: W about the fixed X, then P about the fixed Y, then R about the fixed Z (R = Rz(R) Ry(P) "
       "Rx(W)).\n"
    << "! UFRAME: a user frame in the robot's world frame; UTOOL: a tool frame in the faceplate.\n";
  int n = 0;
  for (const ExportFrame* f : users)
    o << "! " << Comment(*f) << "\nUFRAME[" << ++n
      << "]: " << XyzAngles(f->parent_from_child, names, order, " ", " ") << "\n";
  n = 0;
  for (const ExportFrame* f : tools)
    o << "! " << Comment(*f) << "\nUTOOL[" << ++n
      << "]: " << XyzAngles(f->parent_from_child, names, order, " ", " ") << "\n";
  return o.str();
}

std::string Ur(const std::vector<ExportFrame>& frames, const ExportOptions& opt, const std::string& source) {
  const auto features = WorkObjects(frames, opt), tools = Tools(frames, opt);
  RequireControllerFrames(features, tools, "ur");
  auto pose = [](const Pose& p) {
    const Eigen::Vector3d r = RotationVectorFromQuaternion(p.rotation);
    const Eigen::Vector3d& t = p.translation;
    return "p[" + Fmt(t.x()) + ", " + Fmt(t.y()) + ", " + Fmt(t.z()) + ", " + Fmt(r.x()) + ", " + Fmt(r.y()) +
           ", " + Fmt(r.z()) + "]";
  };
  std::ostringstream o;
  o << "# cellcal export of " << source
    << ": poses for URScript, p[x, y, z, rx, ry, rz] in metres and a rotation\n"
    << "# vector (axis times angle, radians). Features are in the robot's base frame; TCPs in the tool "
       "flange\n"
    << "# (set_tcp).\n";
  for (const ExportFrame* f : features)
    o << "# " << Comment(*f) << "\n"
      << Identifier("feature_", Label(*f)) << " = " << pose(f->parent_from_child) << "\n";
  for (const ExportFrame* f : tools)
    o << "# " << Comment(*f) << "\n"
      << Identifier("tcp_", NameAndSession(f->name).first) << " = " << pose(f->parent_from_child) << "\n";
  return o.str();
}

}  // namespace

Eigen::Vector3d ZyxAngles(const Eigen::Quaterniond& q) { return EulerZyxIntrinsicFromQuaternion(q); }

Eigen::Quaterniond FromZyxAngles(const Eigen::Vector3d& abc) {
  return QuaternionFromEuler("ZYX", EulerFrame::kIntrinsic, abc);
}

std::vector<ExportFrame> ExportFrames(const std::string& result_path, const ExportOptions& opt) {
  const Truth t = ReadTruth(result_path);
  std::set<std::string> sessions;
  for (const Frame& f : t.frames.frames)
    if (f.kind == FrameKind::kObject) sessions.insert(NameAndSession(f.name).second);
  auto link_of_mount = [&](const std::string& mount) -> std::string {
    if (mount == "world") return opt.base_link;
    if (mount == "flange") return opt.flange_link;
    return NameAndSession(mount).first;  // object/NAME: the object's link (its first session's)
  };
  std::vector<ExportFrame> out;
  for (const Frame& f : t.frames.frames) {
    if (f.kind == FrameKind::kFlange || f.kind == FrameKind::kBoard) continue;
    if (f.kind == FrameKind::kTarget && f.parent.rfind("board/", 0) == 0) continue;  // moves with its board
    ExportFrame e;
    e.name = f.name;
    e.kind = f.kind;
    e.parent_from_child = f.parent_from_frame;
    e.covariance = f.covariance;
    const auto [name, session] = NameAndSession(f.name);
    if (f.kind == FrameKind::kCamera || f.kind == FrameKind::kHandEye) {
      e.link = name + "_optical_frame";
      e.parent_link = link_of_mount(f.parent);
    } else if (f.kind == FrameKind::kObject) {
      e.link = sessions.size() > 1 ? name + "_" + session : name;
      e.parent_link = opt.base_link;
    } else {
      e.link = name;
      e.parent_link = f.parent.rfind("object/", 0) == 0 && sessions.size() > 1
                          ? NameAndSession(f.parent).first + "_" + *sessions.begin()
                          : link_of_mount(f.parent);
    }
    out.push_back(e);
  }
  if (out.empty()) throw InputError(result_path + ": frames: no static frame to export");
  return out;
}

const std::vector<std::string>& ExportFormats() {
  static const std::vector<std::string> f = {"json",        "urdf",   "xacro",        "ros",
                                             "camera_info", "kalibr", "easy_handeye", "abb",
                                             "kuka",        "ur",     "fanuc",        "dh_deltas"};
  return f;
}

bool ExportWritesDirectory(const std::string& format) {
  return format == "ros" || format == "camera_info" || format == "easy_handeye";
}

std::map<std::string, std::string> ExportFiles(const std::string& result_path,
                                               const std::string& format,
                                               const ExportOptions& opt) {
  if (format == "dh_deltas") return {{"", DhDeltas(result_path)}};
  const std::vector<ExportFrame> frames = ExportFrames(result_path, opt);
  if (format == "ros") return Ros(frames, opt, result_path);
  if (format == "easy_handeye") return EasyHandeye(frames, opt, result_path);
  if (format == "urdf") return {{"", Urdf(frames, opt, result_path)}};
  if (format == "xacro") return {{"", Xacro(frames, opt, result_path)}};
  if (format == "abb") return {{"", Abb(frames, opt, result_path)}};
  if (format == "kuka") return {{"", Kuka(frames, opt, result_path)}};
  if (format == "fanuc") return {{"", Fanuc(frames, opt, result_path)}};
  if (format == "ur") return {{"", Ur(frames, opt, result_path)}};
  const Calibration cal = ReadCalibration(result_path);
  if (format == "json") return {{"", Json(frames, opt, cal)}};
  if (format == "camera_info") return CameraInfo(cal);
  if (format == "kalibr") return {{"", Kalibr(frames, cal, result_path)}};
  std::string all;
  for (const std::string& f : ExportFormats()) all += (all.empty() ? "" : ", ") + f;
  throw InputError("--format=" + format + ": expected one of " + all);
}

}  // namespace cellcal
