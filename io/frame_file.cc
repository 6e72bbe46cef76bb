// Implementation of the frame file writer and reader (see frame_file.h).
#include "io/frame_file.h"

#include <functional>
#include <set>
#include <sstream>

#include "io/input_errors.h"
#include "io/names.h"
#include "io/text_format.h"
#include "io/yaml_field.h"
#include "io/yaml_writer.h"

namespace cellcal {
namespace {

// Indices into the key tables, in the order written.
enum TopKey { kFormat, kKind, kProvenance, kPixelNoise, kFrames, kOutliers, kKinematics };
enum FrameKey { kName, kFrameKind, kParent, kPose, kSigmaRotation, kSigmaTranslation, kCovariance };
enum OutlierKey { kSnapshot, kCamera, kTarget, kPoint, kOutlierKind };

const std::string& Top(TopKey k) { return FrameFileSchema::TopKeys()[k]; }
const std::string& Key(FrameKey k) { return FrameFileSchema::FrameKeys()[k]; }
const std::string& Out(OutlierKey k) { return FrameFileSchema::OutlierKeys()[k]; }

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

const std::vector<std::string>& FrameFileSchema::TopKeys() {
  static const std::vector<std::string> keys = {"format", "kind",     "provenance", "pixel_noise_px",
                                                "frames", "outliers", "kinematics"};
  return keys;
}
const std::vector<std::string>& FrameFileSchema::ResultKeys() {
  static const std::vector<std::string> keys = {"solver",
                                                "intrinsics",
                                                "reprojection_rms_px",
                                                "noise",
                                                "robot_corrections",
                                                "dropped_fraction",
                                                "dropped_snapshots",
                                                "dropped_images",
                                                "dropped",
                                                "drop_influence",
                                                "residual_structure",
                                                "model_check",
                                                "target_scale",
                                                "unknowns",
                                                "kinematic_calibration",
                                                "kinematic_model",
                                                "uncertainty",
                                                "points",
                                                "baseline",
                                                "verdict",
                                                "cross_validation",
                                                "coverage"};
  return keys;
}
const std::vector<std::string>& FrameFileSchema::FrameKeys() {
  static const std::vector<std::string> keys = {
      "name", "kind", "parent", "pose", "sigma_rotation_deg", "sigma_translation_mm", "covariance"};
  return keys;
}
const std::vector<std::string>& FrameFileSchema::OutlierKeys() {
  static const std::vector<std::string> keys = {"snapshot", "camera", "target", "point", "kind"};
  return keys;
}

std::string TruthYamlText(const Truth& t, const std::string& kind) {
  std::ostringstream o;
  o << "# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.\n";
  o << Top(kFormat) << ": " << kFormatVersion << "\n" << Top(kKind) << ": " << kind << "\n";
  if (!t.provenance.empty()) {
    o << Top(kProvenance) << ":\n";
    for (const auto& [k, v] : t.provenance) o << "  " << k << ": \"" << v << "\"\n";
  }
  if (!t.pixel_noise_px.empty()) {
    o << Top(kPixelNoise) << ":\n";
    for (const auto& [k, v] : t.pixel_noise_px) o << "  " << k << ": " << FormatDouble(v) << "\n";
  }
  o << Top(kFrames) << ":\n";
  for (const Frame& f : t.frames.frames) {
    o << "  - {" << Key(kName) << ": \"" << f.name << "\", " << Key(kFrameKind) << ": "
      << FrameKindName(f.kind) << ", " << Key(kParent) << ": \"" << f.parent << "\", " << Key(kPose) << ": "
      << PoseYaml(f.parent_from_frame);
    if (f.covariance) {
      const Matrix6d& c = *f.covariance;
      const Eigen::Vector3d sr = c.diagonal().head<3>().cwiseSqrt() * RadToDeg(1.0),
                            st = c.diagonal().tail<3>().cwiseSqrt() * 1e3;
      o << ",\n      " << Key(kSigmaRotation) << ": " << Vec(sr.data(), 3) << ", " << Key(kSigmaTranslation)
        << ": " << Vec(st.data(), 3) << ",\n      " << Key(kCovariance) << ": [";
      for (int i = 0; i < 36; ++i) o << (i ? ", " : "") << FormatDouble(c(i / 6, i % 6));
      o << "]";
    }
    o << "}\n";
  }
  o << Top(kOutliers) << ":" << (t.outliers.empty() ? " []" : "") << "\n";
  if (!t.kinematics.empty()) {
    o << Top(kKinematics) << ":\n";
    for (const auto& [k, v] : t.kinematics) o << "  " << k << ": " << FormatDouble(v) << "\n";
  }
  for (const auto& r : t.outliers)
    o << "  - {" << Out(kSnapshot) << ": " << r.snapshot_id << ", " << Out(kCamera) << ": " << r.camera
      << ", " << Out(kTarget) << ": " << r.target << ", " << Out(kPoint) << ": " << r.point << ", "
      << Out(kOutlierKind) << ": " << r.kind << "}\n";
  return o.str();
}

Truth ReadTruth(const std::string& path) {
  const YamlField root = YamlField::Load(path, path);
  // A result carries the solver's report after the frames; only the frames are read back.
  root.CheckKeys(Concat(FrameFileSchema::TopKeys(), FrameFileSchema::ResultKeys()));
  const YamlField ver = root.Get(Top(kFormat));
  if (ver.AsInt() != kFormatVersion)
    ver.Fail("unsupported format version " + std::to_string(ver.AsInt()) + " (expected " +
             std::to_string(kFormatVersion) + ")");
  Truth t;
  ErrorCollector errors;
  const YamlField kind = root.Get(Top(kKind));
  if (kind.AsString() != "truth" && kind.AsString() != "result")
    kind.Fail("expected truth or result, got '" + kind.AsString() + "'");
  // Maps of text and of numbers, each value checked where it stands (a list or a map is refused by name).
  auto map_of = [&](const YamlField& m,
                    const std::function<void(const std::string&, const YamlField&)>& read) {
    if (!m.IsMap()) m.Fail("expected a map of name: value");
    for (auto it = m.node().begin(); it != m.node().end(); ++it) {
      const YamlField key(it->first, path, m.path());
      if (!key.IsScalar()) key.Fail("expected a name as the key");
      const std::string name = it->first.Scalar();
      read(name, YamlField(it->second, path, m.path() + "." + name, m.line()));
    }
  };
  if (auto p = root.Find(Top(kProvenance)))
    map_of(*p, [&](const std::string& k, const YamlField& v) {
      if (!v.IsScalar()) v.Fail("expected a text value");
      t.provenance[k] = v.node().Scalar();
    });
  if (auto p = root.Find(Top(kPixelNoise)))
    map_of(*p, [&](const std::string& k, const YamlField& v) { t.pixel_noise_px[k] = v.AsNonNegative(); });
  if (auto p = root.Find(Top(kKinematics)))
    map_of(*p, [&](const std::string& k, const YamlField& v) { t.kinematics[k] = v.AsDouble(); });
  std::set<std::string> names;
  for (const YamlField& f : root.Get(Top(kFrames)).Elements())
    errors.Try([&] {
      f.CheckKeys(FrameFileSchema::FrameKeys());
      Frame fr;
      fr.name = f.Get(Key(kName)).AsString();
      if (fr.name.empty()) f.Get(Key(kName)).Fail("expected a frame name");
      if (!names.insert(fr.name).second) f.Get(Key(kName)).Fail("duplicate frame '" + fr.name + "'");
      const YamlField k = f.Get(Key(kFrameKind));
      const auto frame_kind = ParseFrameKind(k.AsString());
      if (!frame_kind)
        k.Fail("expected camera, hand_eye, target, object, flange or board, got '" + k.AsString() + "'");
      fr.kind = *frame_kind;
      const YamlField parent = f.Get(Key(kParent));
      fr.parent = parent.AsString();
      if (!ParseMount(fr.parent))
        parent.Fail("expected world, flange, object/NAME or board/NAME, got '" + fr.parent + "'");
      fr.parent_from_frame = f.Get(Key(kPose)).AsPose();
      if (auto c = f.Find(Key(kCovariance))) {
        const std::vector<double> v = c->AsDoubles(36);
        Matrix6d m;
        for (int i = 0; i < 36; ++i) m(i / 6, i % 6) = v[i];
        if ((m - m.transpose()).norm() > 1e-9 * m.norm() || m.diagonal().minCoeff() < 0)
          c->Fail(
              "expected a symmetric 6x6 covariance (row-major, rotation rad then translation m) with a "
              "non-negative diagonal");
        fr.covariance = m;
      }
      t.frames.frames.push_back(fr);
    });
  if (auto out = root.Find(Top(kOutliers)))
    for (const YamlField& f : out->Elements())
      errors.Try([&] {
        f.CheckKeys(FrameFileSchema::OutlierKeys());
        t.outliers.push_back({f.Get(Out(kSnapshot)).AsInt(), f.Get(Out(kCamera)).AsString(),
                              f.Get(Out(kTarget)).AsString(), f.Get(Out(kPoint)).AsInt(),
                              f.Get(Out(kOutlierKind)).AsString()});
        if (t.outliers.back().kind != "wrong_pixel" && t.outliers.back().kind != "swapped_id")
          f.Get(Out(kOutlierKind))
              .Fail("expected wrong_pixel or swapped_id, got '" + t.outliers.back().kind + "'");
      });
  errors.ThrowIfAny();
  return t;
}

}  // namespace cellcal
