// Implementation of YamlField: typed, checked access to YAML with file/line/field error messages.
#include "io/yaml_field.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace cellcal {

YamlField::YamlField(YAML::Node node, std::string file, std::string path, int fallback_line)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)), fallback_line_(fallback_line) {}

namespace {

// yaml-cpp keeps every pair of a map but looks up the first: a key written twice would be read silently once.
void RefuseDuplicateKeys(const YAML::Node& node, const std::string& file, const std::string& path) {
  if (node.IsMap()) {
    std::map<std::string, int> lines;
    for (const auto& kv : node) {
      const int line = kv.first.Mark().is_null() ? 0 : kv.first.Mark().line + 1;
      if (!kv.first.IsScalar())
        throw InputError(file, line, path.empty() ? "(top level)" : path,
                         "a key that is a list or a map (expected a name)");
      const std::string key = kv.first.Scalar();
      const std::string child = path.empty() ? key : path + "." + key;
      if (const auto [it, inserted] = lines.emplace(key, line); !inserted)
        throw InputError(file, line, child,
                         "duplicate key (also on line " + std::to_string(it->second) + "): write it once");
      RefuseDuplicateKeys(kv.second, file, child);
    }
  } else if (node.IsSequence()) {
    int i = 0;
    for (const auto& e : node) RefuseDuplicateKeys(e, file, path + "[" + std::to_string(i++) + "]");
  }
}

// Records where a document starts and ignores its content: used to find a second document without
// YAML::LoadAll, which loops forever (allocating without bound) on text such as a line starting with ','.
class DocumentStarts : public YAML::EventHandler {
 public:
  int first_line = 0;
  void OnDocumentStart(const YAML::Mark& mark) override { first_line = mark.is_null() ? 0 : mark.line + 1; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&,
                       const std::string&,
                       YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
  }
  void OnMapEnd() override {}
};

// The first line holding something other than blanks, comments and document markers, or 0.
int FirstContentLine(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const size_t at = line.find_first_not_of(" \t\r");
    if (at == std::string::npos || line[at] == '#' || line.compare(at, 3, "---") == 0 ||
        line.compare(at, 3, "...") == 0 || line.compare(at, 5, "%YAML") == 0)
      continue;
    return n;
  }
  return 0;
}

}  // namespace

YamlField YamlField::Load(const std::string& path, const std::string& display_name) {
  if (std::filesystem::is_directory(path))
    throw InputError(display_name, 0, "", "is a directory (expected a YAML file)");
  std::ifstream in(path);
  if (!in) throw InputError(display_name, 0, "", "cannot open the file (does it exist and is it readable?)");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    std::istringstream first(text);
    YAML::Node root = YAML::Load(first);
    RefuseDuplicateKeys(root, display_name, "");
    if (!root.IsDefined() || root.IsNull()) {
      if (const int line = FirstContentLine(text))
        throw InputError(display_name, line, "",
                         "YAML syntax error: no document could be read (a stray character such as ',' "
                         "where a key belongs?)");
      throw InputError(display_name, 0, "", "the file is empty (expected a YAML map)");
    }
    // At most two documents are parsed (a second one is refused), so a parser that keeps finding empty
    // documents cannot loop.
    std::istringstream events(text);
    YAML::Parser parser(events);
    DocumentStarts starts;
    if (parser.HandleNextDocument(starts) && parser.HandleNextDocument(starts))
      throw InputError(display_name, starts.first_line, "",
                       "a second YAML document (---): the file must hold one");
    if (!root.IsMap()) throw InputError(display_name, 1, "", "expected a YAML map at the top level");
    return YamlField(root, display_name, "", 1);
  } catch (const YAML::Exception& e) {
    // yaml-cpp reports a document it gives up on (nesting too deep for it, binary content) as "bad file".
    if (e.msg == "bad file")
      throw InputError(display_name, 0, "",
                       "cannot be read as YAML (nested too deeply, or not a YAML text file)");
    throw InputError(display_name, e.mark.is_null() ? 0 : e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
}

int YamlField::line() const {
  if (node_.IsDefined() && !node_.Mark().is_null()) return node_.Mark().line + 1;
  return fallback_line_;
}

void YamlField::Fail(const std::string& message) const {
  throw InputError(file_, line(), path_.empty() ? "(top level)" : path_, message);
}

std::optional<YamlField> YamlField::Find(const std::string& key) const {
  if (!node_.IsMap()) Fail("expected a map with field '" + key + "'");
  YAML::Node child = node_[key];
  if (!child.IsDefined()) return std::nullopt;
  return YamlField(child, file_, path_.empty() ? key : path_ + "." + key, line());
}

bool YamlField::Has(const std::string& key) const { return node_.IsMap() && node_[key].IsDefined(); }

YamlField YamlField::Get(const std::string& key) const {
  auto f = Find(key);
  if (!f) throw InputError(file_, line(), path_.empty() ? key : path_ + "." + key, "missing field");
  return *f;
}

std::vector<YamlField> YamlField::Elements() const {
  if (!node_.IsSequence()) Fail("expected a list");
  std::vector<YamlField> out;
  for (size_t i = 0; i < node_.size(); ++i)
    out.emplace_back(node_[i], file_, path_ + "[" + std::to_string(i) + "]", line());
  return out;
}

void YamlField::CheckKeys(const std::vector<std::string>& allowed) const {
  if (!node_.IsMap()) Fail("expected a map");
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == key;
    if (!ok) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      YamlField(it->second, file_, path_.empty() ? key : path_ + "." + key, line())
          .Fail("unknown field (expected one of: " + list + ")");
    }
  }
}

void YamlField::CheckKeys(std::initializer_list<const char*> allowed) const {
  CheckKeys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

std::string YamlField::AsString() const {
  if (!node_.IsScalar()) Fail("expected a text value");
  return node_.Scalar();
}

std::string YamlField::AsName() const {
  const std::string s = AsString();
  if (s.empty()) Fail("expected a non-empty name");
  for (char c : s)
    if (c == ' ' || c == '\t' || c == '/' || c == '@' || c == ',' || c == '"')
      Fail("expected a name without spaces, '/', '@', ',' or quotes, got '" + s + "'");
  return s;
}

double YamlField::AsDouble() const {
  if (!node_.IsScalar()) Fail("expected a number");
  double v;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    Fail("expected a number, got '" + node_.Scalar() + "'");
  }
  if (!std::isfinite(v)) Fail("expected a finite number, got '" + node_.Scalar() + "'");
  return v;
}

double YamlField::AsPositive() const {
  const double v = AsDouble();
  if (!(v > 0)) Fail("expected a positive number, got '" + node_.Scalar() + "'");
  return v;
}

double YamlField::AsNonNegative() const {
  const double v = AsDouble();
  if (!(v >= 0)) Fail("expected a number >= 0, got '" + node_.Scalar() + "'");
  return v;
}

int YamlField::AsInt() const {
  if (!node_.IsScalar()) Fail("expected an integer");
  try {
    return node_.as<int>();
  } catch (const YAML::Exception&) {
    Fail("expected an integer, got '" + node_.Scalar() + "'");
  }
}

bool YamlField::AsBool() const {
  // YAML 1.1's yes/no/on/off are not the format's booleans (docs/format.md §2.2).
  if (!node_.IsScalar() || (node_.Scalar() != "true" && node_.Scalar() != "false"))
    Fail("expected true or false, got '" +
         (node_.IsScalar() ? node_.Scalar() : std::string("a list or map")) + "'");
  return node_.Scalar() == "true";
}

std::vector<double> YamlField::AsDoubles(int expected_size) const {
  if (!node_.IsSequence())
    Fail(expected_size > 0 ? "expected a list of " + std::to_string(expected_size) + " numbers"
                           : "expected a list of numbers");
  if (expected_size >= 0 && static_cast<int>(node_.size()) != expected_size)
    Fail("expected " + std::to_string(expected_size) + " numbers, got " + std::to_string(node_.size()));
  std::vector<double> v;
  for (const YamlField& e : Elements()) v.push_back(e.AsDouble());
  return v;
}

double YamlField::LengthField(const std::string& key, bool positive) const {
  auto v = OptionalLengthField(key, positive);
  if (!v)
    throw InputError(file_, line(), (path_.empty() ? "" : path_ + ".") + key + "_m",
                     "missing field (give " + key + "_m in metres or " + key + "_mm in millimetres)");
  return *v;
}

std::optional<double> YamlField::OptionalLengthField(const std::string& key, bool positive) const {
  const bool m = Has(key + "_m"), mm = Has(key + "_mm");
  if (m && mm) Get(key + "_mm").Fail("give " + key + "_m or " + key + "_mm, not both");
  if (!m && !mm) return std::nullopt;
  const YamlField f = Get(m ? key + "_m" : key + "_mm");
  const double v = positive ? f.AsPositive() : f.AsDouble();
  return m ? v : v * 1e-3;
}

double YamlField::AngleField(const std::string& key) const {
  auto v = OptionalAngleField(key);
  if (!v)
    throw InputError(file_, line(), (path_.empty() ? "" : path_ + ".") + key + "_deg",
                     "missing field (give " + key + "_deg in degrees or " + key + "_rad in radians)");
  return *v;
}

std::optional<double> YamlField::OptionalAngleField(const std::string& key) const {
  const bool deg = Has(key + "_deg"), rad = Has(key + "_rad");
  if (deg && rad) Get(key + "_rad").Fail("give " + key + "_deg or " + key + "_rad, not both");
  if (!deg && !rad) return std::nullopt;
  const double v = Get(deg ? key + "_deg" : key + "_rad").AsDouble();
  return deg ? DegToRad(v) : v;
}

std::optional<RotationType> RotationTypeFromName(const std::string& name) {
  for (RotationType t :
       {RotationType::kQuaternionWxyz, RotationType::kQuaternionXyzw, RotationType::kRotationVectorRad,
        RotationType::kRotationVectorDeg, RotationType::kEulerRad, RotationType::kEulerDeg})
    if (name == RotationTypeName(t)) return t;
  return std::nullopt;
}

namespace {
// Reads euler_sequence / euler_frame from `f` into `c`.
void ReadEulerSpec(const YamlField& f, RotationConvention* c) {
  const YamlField seq = f.Get("euler_sequence");
  c->euler_sequence = seq.AsString();
  if (!IsValidEulerSequence(c->euler_sequence))
    seq.Fail("expected three axis letters from X, Y, Z with no two consecutive alike (e.g. ZYX), got '" +
             c->euler_sequence + "'");
  const YamlField frame = f.Get("euler_frame");
  const std::string fr = frame.AsString();
  if (fr == "intrinsic")
    c->euler_frame = EulerFrame::kIntrinsic;
  else if (fr == "extrinsic")
    c->euler_frame = EulerFrame::kExtrinsic;
  else
    frame.Fail("expected intrinsic or extrinsic, got '" + fr + "'");
}
}  // namespace

RotationConvention YamlField::AsRotationConvention() const {
  RotationConvention c;
  const YamlField r = Get("rotation");
  const auto t = RotationTypeFromName(r.AsString());
  if (!t)
    r.Fail(
        "expected one of quaternion_wxyz, quaternion_xyzw, rotation_vector_rad, rotation_vector_deg, "
        "euler_rad, euler_deg; got '" +
        r.AsString() + "'");
  c.type = *t;
  if (c.type == RotationType::kEulerDeg || c.type == RotationType::kEulerRad)
    ReadEulerSpec(*this, &c);
  else
    for (const char* k : {"euler_sequence", "euler_frame"})
      if (Has(k))
        Get(k).Fail(std::string("only meaningful with rotation euler_deg or euler_rad, not ") + r.AsString());
  return c;
}

Pose YamlField::AsPose() const {
  if (!IsMap())
    Fail(
        "expected a pose map {translation_m: [x, y, z], quaternion_wxyz: [w, x, y, z]} (see docs/format.md)");
  CheckKeys({"translation_m", "translation_mm", "quaternion_wxyz", "quaternion_xyzw", "rotation_vector_rad",
             "rotation_vector_deg", "euler_rad", "euler_deg", "euler_sequence", "euler_frame", "matrix"});
  const bool m = Has("translation_m"), mm = Has("translation_mm");
  if (m == mm)
    Fail(m ? "give translation_m or translation_mm, not both"
           : "missing field translation_m (or translation_mm)");
  const std::vector<double> t = Get(m ? "translation_m" : "translation_mm").AsDoubles(3);
  const double scale = m ? 1.0 : 1e-3;
  std::vector<std::string> rot_keys;
  for (const char* k : {"quaternion_wxyz", "quaternion_xyzw", "rotation_vector_rad", "rotation_vector_deg",
                        "euler_rad", "euler_deg", "matrix"})
    if (Has(k)) rot_keys.push_back(k);
  if (rot_keys.size() != 1)
    Fail(rot_keys.empty() ? "missing rotation (one of quaternion_wxyz, quaternion_xyzw, rotation_vector_rad, "
                            "rotation_vector_deg, euler_rad, euler_deg, matrix)"
                          : "give exactly one rotation field, got " + rot_keys[0] + " and " + rot_keys[1]);
  const bool euler = rot_keys[0] == "euler_deg" || rot_keys[0] == "euler_rad";
  for (const char* k : {"euler_sequence", "euler_frame"})
    if (!euler && Has(k))
      Get(k).Fail(std::string("only meaningful with euler_deg or euler_rad, not with ") + rot_keys[0]);
  const YamlField rf = Get(rot_keys[0]);
  Eigen::Quaterniond q;
  if (rot_keys[0] == "matrix") {
    const std::vector<double> v = rf.AsDoubles(9);
    Eigen::Matrix3d r;
    r << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
    if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0)
      rf.Fail("expected a rotation matrix (orthonormal within 1e-6, determinant +1), row-major");
    q = Eigen::Quaterniond(r).normalized();
  } else {
    RotationConvention c;
    c.type = *RotationTypeFromName(rot_keys[0]);
    if (c.type == RotationType::kEulerDeg || c.type == RotationType::kEulerRad) ReadEulerSpec(*this, &c);
    const std::vector<double> v = rf.AsDoubles(c.NumValues());
    std::string error;
    auto r = RotationFromValues(c, v.data(), &error);
    if (!r) rf.Fail(error);
    q = *r;
  }
  return Pose(q, Eigen::Vector3d(t[0], t[1], t[2]) * scale);
}

}  // namespace cellcal
