// A YAML node that knows its file and its path in the document ("cameras[1].intrinsics.fx_px"), so that every
// failed check produces an InputError naming the file, line, field and expectation. Also reads poses written
// in any declared convention (translation_m / translation_mm; quaternion_wxyz, quaternion_xyzw,
// rotation_vector_rad / _deg, euler_rad / _deg with euler_sequence and euler_frame, matrix).
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "problems/cell.h"
#include "problems/errors.h"
#include "problems/pose_values.h"

namespace cellcal {

class YamlField {
 public:
  YamlField(YAML::Node node, std::string file, std::string path, int fallback_line = 0);

  // Loads a YAML file; a missing file or a syntax error becomes an InputError.
  static YamlField Load(const std::string& path, const std::string& display_name);

  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  int line() const;
  bool IsMap() const { return node_.IsMap(); }
  bool IsSequence() const { return node_.IsSequence(); }
  bool IsScalar() const { return node_.IsScalar(); }
  bool IsNull() const { return !node_.IsDefined() || node_.IsNull(); }
  const YAML::Node& node() const { return node_; }

  [[noreturn]] void Fail(const std::string& message) const;
  // Child `key` of a map; fails "missing field" when absent.
  YamlField Get(const std::string& key) const;
  std::optional<YamlField> Find(const std::string& key) const;
  bool Has(const std::string& key) const;
  // Elements of a sequence (fails when not a sequence).
  std::vector<YamlField> Elements() const;
  // Fails on any key not in `allowed` (catches typos such as pixel_nosie_px).
  void CheckKeys(std::initializer_list<const char*> allowed) const;
  void CheckKeys(const std::vector<std::string>& allowed) const;

  std::string AsString() const;
  std::string AsName()
      const;  // non-empty; no space, tab, '/', '@', ',' or '"' (names go into frame names and CSV)
  double AsDouble() const;  // finite
  double AsPositive() const;
  double AsNonNegative() const;
  int AsInt() const;
  bool AsBool() const;
  std::vector<double> AsDoubles(int expected_size = -1) const;  // finite values

  // A pose map (see the file comment). `Pose` rotation is normalised; a quaternion whose norm is off by more
  // than kQuaternionNormTolerance is refused. Translation is returned in metres.
  Pose AsPose() const;
  // A rotation convention map: {rotation: quaternion_wxyz | ... , euler_sequence: ZYX, euler_frame:
  // intrinsic}.
  RotationConvention AsRotationConvention() const;
  // A length given as KEY_m or KEY_mm (exactly one); returns metres.
  double LengthField(const std::string& key, bool positive = true) const;
  std::optional<double> OptionalLengthField(const std::string& key, bool positive = true) const;
  // An angle given as KEY_deg or KEY_rad (exactly one); returns radians.
  double AngleField(const std::string& key) const;
  std::optional<double> OptionalAngleField(const std::string& key) const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
  int fallback_line_;
};

// The convention a name stands for ("quaternion_wxyz", ...; problems/pose_values.h names them).
std::optional<RotationType> RotationTypeFromName(const std::string& name);

}  // namespace cellcal
