// Reader of one robot pose file (io/pose_file.h): OpenCV-style matrix YAML or plain text numbers, every value
// checked, the rotation checked as a rotation, the result in the direction cell.yaml declares.
#include "io/pose_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>

#include "io/text_format.h"
#include "io/yaml_field.h"
#include "problems/errors.h"

namespace cellcal {
namespace {

std::vector<double> FlatValues(const YamlField& f) {
  // data: [a, b, ...] or data: [[a], [b], ...] (OpenCV-style rows)
  std::vector<double> v;
  for (const YamlField& e : f.Elements()) {
    if (e.IsSequence())
      for (const YamlField& x : e.Elements()) v.push_back(x.AsDouble());
    else
      v.push_back(e.AsDouble());
  }
  return v;
}

// The numbers of a .csv / .txt pose file: separated by commas, spaces or new lines ('#' starts a comment).
std::vector<double> TextValues(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open the pose file");
  std::vector<double> v;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    line = line.substr(0, line.find('#'));
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t') c = ' ';
    std::istringstream ss(line);
    std::string tok;
    while (ss >> tok) {
      const auto x = ParseDouble(tok);
      if (!x || !std::isfinite(*x))
        throw InputError(path, line_no, "", "expected a number, got '" + tok + "'");
      v.push_back(*x);
    }
  }
  return v;
}

// A file's transform in the direction cell.yaml declares for the robot's poses.
Pose AsDeclared(const Pose& reported, const Robot& robot) {
  return robot.pose_direction == PoseDirection::kWorldFromFlange ? reported : reported.Inverse();
}

// Flat key-value pose files, as ROS tools and industrial_calibration write them: x, y, z, qx, qy, qz, qw (or
// ROS's nested position {x, y, z} and orientation {x, y, z, w}); the quaternion by its keys, the translation
// in the length unit cell.yaml declares.
bool IsKeyValue(const YamlField& root) {
  return root.IsMap() && (root.Has("qw") || root.Has("position") || root.Has("orientation"));
}

Pose KeyValuePose(const YamlField& root, const Robot& robot) {
  const bool nested = root.Has("position") || root.Has("orientation");
  if (nested)
    root.CheckKeys({"position", "orientation"});
  else
    root.CheckKeys({"x", "y", "z", "qx", "qy", "qz", "qw"});
  const YamlField position = nested ? root.Get("position") : root,
                  orientation = nested ? root.Get("orientation") : root;
  if (nested) position.CheckKeys({"x", "y", "z"}), orientation.CheckKeys({"x", "y", "z", "w"});
  const char* const q_keys[4] = {nested ? "w" : "qw", nested ? "x" : "qx", nested ? "y" : "qy",
                                 nested ? "z" : "qz"};
  const Eigen::Quaterniond q(orientation.Get(q_keys[0]).AsDouble(), orientation.Get(q_keys[1]).AsDouble(),
                             orientation.Get(q_keys[2]).AsDouble(), orientation.Get(q_keys[3]).AsDouble());
  if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance)
    orientation.Fail("expected a unit quaternion, its norm is " + FormatDouble(q.norm()));
  const Eigen::Vector3d t(position.Get("x").AsDouble(), position.Get("y").AsDouble(),
                          position.Get("z").AsDouble());
  return AsDeclared(Pose(q, t * MetresPerUnit(robot.pose_length_unit)), robot);
}

// "key: value" or "key = value" lines of a text file, as a YAML map; none when its first line is not one.
std::optional<YamlField> TextKeyValues(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  YAML::Node map(YAML::NodeType::Map);
  int line_no = 0, pairs = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    line = line.substr(0, line.find('#'));
    const size_t sep = line.find_first_of(":=");
    auto trim = [](std::string t) {
      const size_t a = t.find_first_not_of(" \t\r"), b = t.find_last_not_of(" \t\r");
      return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
    };
    if (trim(line).empty()) continue;
    if (sep == std::string::npos) {
      if (pairs == 0) return std::nullopt;  // numbers, not key-value pairs
      throw InputError(path, line_no, "", "expected 'key: value' or 'key = value', got '" + trim(line) + "'");
    }
    const std::string key = trim(line.substr(0, sep)), value = trim(line.substr(sep + 1));
    if (key.empty() || value.empty())
      throw InputError(path, line_no, "", "expected 'key: value' or 'key = value', got '" + trim(line) + "'");
    if (map[key]) throw InputError(path, line_no, key, "given twice");
    map[key] = value;
    ++pairs;
  }
  if (pairs == 0) return std::nullopt;
  return YamlField(map, path, "");
}

// A row-major 3x4 or 4x4 transform of `n` (12 or 16) values, its translation in the declared length unit;
// `fail` throws with the message.
template <typename Fail>
Pose MatrixPose(const double* v, int n, const Robot& robot, const Fail& fail) {
  const double unit = MetresPerUnit(robot.pose_length_unit);
  Eigen::Matrix3d r;
  r << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-5 || r.determinant() < 0)
    fail("the 3x3 part is not a rotation matrix (row-major transform expected)");
  // A homogeneous 4x4 ends in 0 0 0 1; a column-major one carries its translation there instead.
  if (n == 16 && (std::abs(v[12]) > 1e-9 || std::abs(v[13]) > 1e-9 || std::abs(v[14]) > 1e-9 ||
                  std::abs(v[15] - 1) > 1e-9)) {
    const bool column_major = std::abs(v[3]) < 1e-12 && std::abs(v[7]) < 1e-12 && std::abs(v[11]) < 1e-12 &&
                              std::abs(v[15] - 1) < 1e-9;
    fail("the bottom row of the 4x4 transform must be 0 0 0 1, got " + FormatDouble(v[12]) + " " +
         FormatDouble(v[13]) + " " + FormatDouble(v[14]) + " " + FormatDouble(v[15]) +
         (column_major
              ? " (the matrix looks column-major: write it row by row, translation in the last column)"
              : ""));
  }
  return AsDeclared(Pose(r, Eigen::Vector3d(v[3], v[7], v[11]) * unit), robot);
}

}  // namespace

std::vector<double> PoseFileNumbers(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".csv" || ext == ".txt") {
    if (const auto kv = TextKeyValues(path); kv && IsKeyValue(*kv)) return {};
    return TextValues(path);
  }
  const YamlField root = YamlField::Load(path, path);
  if (IsKeyValue(root)) return {};
  return FlatValues(root.Get("data"));
}

Pose ReadPoseFile(const std::string& path, const Robot& robot) {
  std::string ext = std::filesystem::path(path).extension().string();
  const bool text = ext == ".csv" || ext == ".txt";
  if (text)
    if (const auto kv = TextKeyValues(path); kv && IsKeyValue(*kv)) return KeyValuePose(*kv, robot);
  const std::optional<YamlField> root =
      text ? std::nullopt : std::optional<YamlField>(YamlField::Load(path, path));
  if (root && IsKeyValue(*root)) return KeyValuePose(*root, robot);
  const std::optional<YamlField> data = text ? std::nullopt : std::optional<YamlField>(root->Get("data"));
  const std::vector<double> v = text ? TextValues(path) : FlatValues(*data);
  auto fail = [&](const std::string& m) {
    if (data) data->Fail(m);
    throw InputError(path, 0, "", m);
  };
  if (v.size() == 12 || v.size() == 16) return MatrixPose(v.data(), static_cast<int>(v.size()), robot, fail);
  const double unit = MetresPerUnit(robot.pose_length_unit);
  RotationConvention c = robot.pose_rotation;
  if (v.size() == 7 && c.NumValues() != 4) c.type = RotationType::kQuaternionWxyz;
  if (v.size() != static_cast<size_t>(3 + c.NumValues()))
    fail(
        "expected 6 values (translation, rotation as cell.yaml robot.poses declares), 7 (translation, "
        "quaternion), 12 or 16, got " +
        std::to_string(v.size()));
  std::string error;
  const auto q = RotationFromValues(c, v.data() + 3, &error);
  if (!q) fail(error);
  return AsDeclared(Pose(*q, Eigen::Vector3d(v[0], v[1], v[2]) * unit), robot);
}

std::vector<Pose> ReadCountedPoseFile(const std::string& path, const Robot& robot) {
  const std::vector<double> v = TextValues(path);
  const std::string expected =
      "expected a count N, then N row-major transforms of 16 (4x4) or 12 (3x4) numbers each";
  if (v.empty() || v[0] != std::floor(v[0]) || v[0] < 1 || v[0] > kMaxId)
    throw InputError(
        path, 0, "",
        expected + (v.empty() ? ", got an empty file" : ", got a first number " + FormatDouble(v[0])));
  const size_t n = static_cast<size_t>(v[0]), rest = v.size() - 1;
  if (rest != 16 * n && rest != 12 * n)
    throw InputError(path, 0, "",
                     expected + ": the count is " + std::to_string(n) + ", so 16 x " + std::to_string(n) +
                         " or 12 x " + std::to_string(n) + " numbers, got " + std::to_string(rest));
  const int per = static_cast<int>(rest / n);
  std::vector<Pose> out;
  for (size_t k = 0; k < n; ++k)
    out.push_back(MatrixPose(v.data() + 1 + k * per, per, robot, [&](const std::string& m) {
      throw InputError(path, 0, "", "transform " + std::to_string(k) + " of " + std::to_string(n) + ": " + m);
    }));
  return out;
}

}  // namespace cellcal
