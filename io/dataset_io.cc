// Implementation of the dataset readers and writers (docs/format.md is the specification).
#include "io/dataset_io.h"

#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "io/errors.h"
#include "io/intrinsics_io.h"
#include "io/text_format.h"
#include "io/yaml_field.h"

namespace cellcal {
namespace fs = std::filesystem;

namespace {

constexpr int kMaxReportedErrors = 20;

// Collects independent errors so that a user sees them all at once.
class Errors {
 public:
  template <typename F>
  void Try(F f) {
    try {
      f();
    } catch (const InputError& e) {
      Add(e.what());
    }
  }
  void Add(const std::string& m) {
    if (messages_.size() < kMaxReportedErrors)
      messages_.push_back(m);
    else
      truncated_ = true;
  }
  bool empty() const { return messages_.empty(); }
  bool full() const { return messages_.size() >= kMaxReportedErrors; }
  void ThrowIfAny() {
    if (messages_.empty()) return;
    if (truncated_) messages_.push_back("(more errors not shown)");
    if (messages_.size() == 1) throw InputError(messages_[0]);
    throw InputErrors(messages_);
  }

 private:
  std::vector<std::string> messages_;
  bool truncated_ = false;
};

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& e : v) s += (s.empty() ? "" : ", ") + e;
  return s;
}

// ----- cell.yaml -----

CameraIntrinsics ReadInlineIntrinsics(const YamlField& f) {
  f.CheckKeys({"width_px", "height_px", "fx_px", "fy_px", "cx_px", "cy_px", "distortion"});
  CameraIntrinsics in;
  const YamlField w = f.Get("width_px"), h = f.Get("height_px");
  in.width_px = w.AsInt();
  in.height_px = h.AsInt();
  if (in.width_px <= 0) w.Fail("expected a positive image width in pixels");
  if (in.height_px <= 0) h.Fail("expected a positive image height in pixels");
  in.fx_px = f.Get("fx_px").AsPositive();
  in.fy_px = f.Get("fy_px").AsPositive();
  in.cx_px = f.Get("cx_px").AsDouble();
  in.cy_px = f.Get("cy_px").AsDouble();
  if (auto d = f.Find("distortion")) {
    in.distortion = d->AsDoubles();
    if (!IsValidDistortionCount(static_cast<int>(in.distortion.size())))
      d->Fail(
          "expected 0, 4, 5, 8, 12 or 14 coefficients (cv::projectPoints order k1, k2, p1, p2, k3, k4, k5, "
          "k6, s1, s2, s3, s4, tau_x, tau_y), got " +
          std::to_string(in.distortion.size()));
  }
  return in;
}

Camera ReadCamera(const YamlField& f, const std::string& dir) {
  f.CheckKeys({"name", "mount", "intrinsics", "intrinsics_file", "intrinsics_sigma", "pixel_noise_px",
               "extrinsics", "fixed"});
  Camera c;
  c.name = f.Get("name").AsName();
  const YamlField mount = f.Get("mount");
  const std::string m = mount.AsString();
  if (m == "world")
    c.mount = Mount{MountKind::kWorld, ""};
  else if (m == "flange")
    c.mount = Mount{MountKind::kFlange, ""};
  else
    mount.Fail("expected world (a global camera) or flange (the arm camera), got '" + m + "'");
  const bool inline_in = f.Has("intrinsics"), file_in = f.Has("intrinsics_file");
  if (inline_in == file_in)
    f.Fail(inline_in ? "give intrinsics or intrinsics_file, not both"
                     : "missing field intrinsics (or intrinsics_file)");
  if (inline_in) {
    c.intrinsics = ReadInlineIntrinsics(f.Get("intrinsics"));
  } else {
    const YamlField fi = f.Get("intrinsics_file");
    fi.CheckKeys({"path", "format"});
    const std::string rel = fi.Get("path").AsString();
    IntrinsicsFormat format = IntrinsicsFormat::kAuto;
    if (auto fmt = fi.Find("format")) {
      const std::string s = fmt->AsString();
      if (s == "opencv")
        format = IntrinsicsFormat::kOpenCv;
      else if (s == "ros")
        format = IntrinsicsFormat::kRos;
      else
        fmt->Fail("expected opencv or ros, got '" + s + "'");
    }
    const fs::path p = fs::path(rel).is_absolute() ? fs::path(rel) : fs::path(dir) / rel;
    if (!fs::exists(p)) fi.Get("path").Fail("file '" + p.string() + "' does not exist");
    c.intrinsics = ReadIntrinsicsFile(p.string(), format, p.string());
  }
  c.pixel_noise_px = f.Get("pixel_noise_px").AsPositive();
  if (auto s = f.Find("intrinsics_sigma")) {
    s->CheckKeys({"focal_px", "center_px", "distortion"});
    Camera::IntrinsicsSigma sig;
    sig.focal_px = s->Get("focal_px").AsPositive();
    sig.center_px = s->Get("center_px").AsPositive();
    if (auto d = s->Find("distortion")) {
      sig.distortion = d->AsDoubles(static_cast<int>(c.intrinsics.distortion.size()));
      for (double v : sig.distortion)
        if (!(v > 0)) d->Fail("expected positive sigmas, one per distortion coefficient");
    } else if (!c.intrinsics.distortion.empty()) {
      s->Fail("missing field distortion (one sigma per distortion coefficient, " +
              std::to_string(c.intrinsics.distortion.size()) + " here)");
    }
    c.intrinsics_sigma = sig;
  }
  if (auto e = f.Find("extrinsics")) c.mount_from_camera = e->AsPose();
  if (auto fx = f.Find("fixed")) c.fixed = fx->AsBool();
  if (c.fixed && !c.mount_from_camera)
    throw InputError(f.file(), f.line(), f.path() + ".extrinsics",
                     "missing field (a fixed camera needs its extrinsics)");
  return c;
}

int ReadCount(const YamlField& f, const char* key, int min_value) {
  const YamlField v = f.Get(key);
  const int n = v.AsInt();
  if (n < min_value)
    v.Fail("expected an integer >= " + std::to_string(min_value) + ", got " + std::to_string(n));
  return n;
}

std::string ReadDictionary(const YamlField& f) {
  const YamlField d = f.Get("dictionary");
  const std::string name = d.AsString();
  if (!DictionarySize(name))
    d.Fail("unknown dictionary '" + name +
           "' (expected an OpenCV predefined dictionary: " + Join(DictionaryNames()) + ")");
  return name;
}

TargetGeometry ReadGeometry(const YamlField& f, TargetKind kind) {
  TargetGeometry g;
  g.kind = kind;
  std::vector<std::string> keys = {"name", "kind", "mount", "offset", "offset_prior"};
  auto allow = [&](std::initializer_list<const char*> k) { keys.insert(keys.end(), k.begin(), k.end()); };
  switch (kind) {
    case TargetKind::kMarker:
      allow({"dictionary", "id", "side_m", "side_mm"});
      g.dictionary = ReadDictionary(f);
      g.marker_id = ReadCount(f, "id", 0);
      g.marker_side_m = f.LengthField("side");
      break;
    case TargetKind::kArucoGrid:
      allow({"dictionary", "first_id", "markers_x", "markers_y", "side_m", "side_mm", "separation_m",
             "separation_mm"});
      g.dictionary = ReadDictionary(f);
      g.marker_id = f.Has("first_id") ? ReadCount(f, "first_id", 0) : 0;
      g.cols = ReadCount(f, "markers_x", 1);
      g.rows = ReadCount(f, "markers_y", 1);
      g.marker_side_m = f.LengthField("side");
      g.separation_m = f.LengthField("separation");
      break;
    case TargetKind::kChessboard:
      allow({"cols", "rows", "square_m", "square_mm"});
      g.cols = ReadCount(f, "cols", 2);
      g.rows = ReadCount(f, "rows", 2);
      g.square_m = f.LengthField("square");
      break;
    case TargetKind::kCharuco:
      allow({"dictionary", "first_id", "squares_x", "squares_y", "square_m", "square_mm", "marker_side_m",
             "marker_side_mm"});
      g.dictionary = ReadDictionary(f);
      g.marker_id = f.Has("first_id") ? ReadCount(f, "first_id", 0) : 0;
      g.cols = ReadCount(f, "squares_x", 2);
      g.rows = ReadCount(f, "squares_y", 2);
      g.square_m = f.LengthField("square");
      g.marker_side_m = f.LengthField("marker_side");
      if (g.marker_side_m >= g.square_m)
        f.Get(f.Has("marker_side_m") ? "marker_side_m" : "marker_side_mm")
            .Fail("expected a marker smaller than the square");
      break;
    case TargetKind::kCircleGrid:
    case TargetKind::kAsymmetricCircleGrid:
      allow({"cols", "rows", "spacing_m", "spacing_mm"});
      g.cols = ReadCount(f, "cols", 2);
      g.rows = ReadCount(f, "rows", 2);
      g.square_m = f.LengthField("spacing");
      break;
    case TargetKind::kPoints: {
      allow({"points"});
      std::set<int> ids;
      const YamlField pts = f.Get("points");
      for (const YamlField& p : pts.Elements()) {
        p.CheckKeys({"id", "position_m", "position_mm"});
        TargetPoint tp;
        const YamlField id = p.Get("id");
        tp.id = id.AsInt();
        if (tp.id < 0) id.Fail("expected an id >= 0");
        if (!ids.insert(tp.id).second) id.Fail("duplicate point id " + std::to_string(tp.id));
        const bool m = p.Has("position_m"), mm = p.Has("position_mm");
        if (m == mm)
          p.Fail(m ? "give position_m or position_mm, not both"
                   : "missing field position_m (or position_mm)");
        const auto v = p.Get(m ? "position_m" : "position_mm").AsDoubles(3);
        tp.position_m = Eigen::Vector3d(v[0], v[1], v[2]) * (m ? 1.0 : 1e-3);
        g.points.push_back(tp);
      }
      if (g.points.empty()) pts.Fail("expected at least one point");
      break;
    }
  }
  f.CheckKeys(keys);
  if (!g.dictionary.empty()) {
    const int size = *DictionarySize(g.dictionary);
    const auto ids = g.MarkerIds();
    if (!ids.empty() && ids.back() >= size)
      f.Get(kind == TargetKind::kMarker ? "id" : "first_id")
          .Fail("marker id " + std::to_string(ids.back()) + " is beyond " + g.dictionary +
                ", which has ids 0.." + std::to_string(size - 1));
  }
  return g;
}

Target ReadTarget(const YamlField& f, const Cell& cell) {
  Target t;
  t.name = f.Get("name").AsName();
  const YamlField kf = f.Get("kind");
  const auto kind = TargetKindFromName(kf.AsString());
  if (!kind)
    kf.Fail("unknown target kind '" + kf.AsString() +
            "' (expected marker, aruco_grid, chessboard, charuco, circle_grid, asymmetric_circle_grid or "
            "points)");
  t.geometry = ReadGeometry(f, *kind);
  const YamlField mf = f.Get("mount");
  const auto mount = Mount::Parse(mf.AsString());
  if (!mount) mf.Fail("expected world, flange, object/NAME or board/NAME, got '" + mf.AsString() + "'");
  if (mount->kind == MountKind::kObject &&
      std::find(cell.objects.begin(), cell.objects.end(), mount->name) == cell.objects.end())
    mf.Fail("unknown object '" + mount->name +
            "' (objects: " + (cell.objects.empty() ? "none declared" : Join(cell.objects)) + ")");
  if (mount->kind == MountKind::kBoard &&
      std::find(cell.boards.begin(), cell.boards.end(), mount->name) == cell.boards.end())
    mf.Fail("unknown board '" + mount->name +
            "' (boards: " + (cell.boards.empty() ? "none declared" : Join(cell.boards)) + ")");
  t.mount = *mount;
  if (auto o = f.Find("offset")) t.mount_from_target = o->AsPose();
  if (auto p = f.Find("offset_prior")) {
    if (p->IsScalar()) {
      const std::string s = p->AsString();
      if (s == "free")
        t.prior = OffsetPrior::kFree;
      else if (s == "fixed")
        t.prior = OffsetPrior::kFixed;
      else
        p->Fail("expected free, fixed or {translation_mm: SIGMA, rotation_deg: SIGMA}, got '" + s + "'");
    } else {
      p->CheckKeys({"translation_mm", "rotation_deg"});
      t.prior = OffsetPrior::kPrior;
      t.prior_sigma_translation_m = p->Get("translation_mm").AsNonNegative() * 1e-3;
      t.prior_sigma_rotation_rad = DegToRad(p->Get("rotation_deg").AsNonNegative());
      if (t.prior_sigma_translation_m == 0 && t.prior_sigma_rotation_rad == 0)
        p->Fail("both sigmas are 0: write offset_prior: fixed for an exactly known offset");
    }
    if (t.prior != OffsetPrior::kFree && !t.mount_from_target)
      throw InputError(f.file(), p->line(), f.path() + ".offset",
                       "missing field (offset_prior " +
                           std::string(t.prior == OffsetPrior::kFixed ? "fixed" : "with sigmas") +
                           " needs the nominal offset)");
  }
  return t;
}

std::vector<std::string> ReadNameList(const YamlField& root,
                                      const char* key,
                                      std::vector<std::string> fallback) {
  auto f = root.Find(key);
  if (!f) return fallback;
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (const YamlField& e : f->Elements()) {
    const std::string n = e.AsName();
    if (!seen.insert(n).second) e.Fail("duplicate name '" + n + "'");
    names.push_back(n);
  }
  return names;
}

Robot ReadRobot(const YamlField& f) {
  f.CheckKeys({"noise", "poses"});
  Robot r;
  r.present = true;
  const YamlField noise = f.Get("noise");
  noise.CheckKeys({"translation_mm", "rotation_deg"});
  r.noise_translation_m = noise.Get("translation_mm").AsNonNegative() * 1e-3;
  r.noise_rotation_rad = DegToRad(noise.Get("rotation_deg").AsNonNegative());
  const YamlField poses = f.Get("poses");
  poses.CheckKeys({"length_unit", "rotation", "euler_sequence", "euler_frame"});
  const YamlField lu = poses.Get("length_unit");
  const std::string u = lu.AsString();
  if (u == "m")
    r.pose_length_unit = LengthUnit::kMetre;
  else if (u == "mm")
    r.pose_length_unit = LengthUnit::kMillimetre;
  else
    lu.Fail("expected m or mm, got '" + u + "'");
  r.pose_rotation = poses.AsRotationConvention();
  return r;
}

struct CellFiles {
  std::string snapshots = "snapshots.csv";
  std::string observations = "observations.csv";
};

Cell ReadCell(const std::string& dir, CellFiles* files) {
  const std::string path = (fs::path(dir) / "cell.yaml").string();
  const YamlField root = YamlField::Load(path, path);
  Errors errors;
  Cell cell;
  root.CheckKeys(
      {"format", "sessions", "objects", "boards", "robot", "cameras", "targets", "files", "images"});
  const YamlField ver = root.Get("format");
  cell.format_version = ver.AsInt();
  if (cell.format_version != kFormatVersion)
    ver.Fail("unsupported format version " + std::to_string(cell.format_version) +
             " (this cellcal reads version " + std::to_string(kFormatVersion) + ")");
  errors.Try([&] {
    cell.sessions = ReadNameList(root, "sessions", {"default"});
    if (cell.sessions.empty()) root.Get("sessions").Fail("expected at least one session name");
  });
  errors.Try([&] { cell.objects = ReadNameList(root, "objects", {}); });
  errors.Try([&] { cell.boards = ReadNameList(root, "boards", {}); });
  errors.Try([&] {
    if (auto r = root.Find("robot")) cell.robot = ReadRobot(*r);
  });
  errors.Try([&] {
    const YamlField cams = root.Get("cameras");
    const auto elems = cams.Elements();
    if (elems.empty()) cams.Fail("expected at least one camera");
    for (const YamlField& c : elems)
      errors.Try([&] {
        Camera cam = ReadCamera(c, dir);
        if (cell.CameraIndex(cam.name) >= 0) c.Get("name").Fail("duplicate camera name '" + cam.name + "'");
        if (cam.mount.kind == MountKind::kFlange && !cell.robot.present)
          c.Get("mount").Fail(
              "a camera on the flange needs a robot: add a robot section with the flange poses");
        cell.cameras.push_back(cam);
      });
  });
  errors.Try([&] {
    const YamlField tgts = root.Get("targets");
    const auto elems = tgts.Elements();
    if (elems.empty()) tgts.Fail("expected at least one target");
    std::map<std::pair<std::string, int>, std::string> marker_owner;
    for (const YamlField& t : elems)
      errors.Try([&] {
        Target tg = ReadTarget(t, cell);
        if (cell.TargetIndex(tg.name) >= 0) t.Get("name").Fail("duplicate target name '" + tg.name + "'");
        if (tg.mount.kind == MountKind::kFlange && !cell.robot.present)
          t.Get("mount").Fail(
              "a target on the flange needs a robot: add a robot section with the flange poses");
        for (int id : tg.geometry.MarkerIds()) {
          auto [it, inserted] = marker_owner.emplace(std::make_pair(tg.geometry.dictionary, id), tg.name);
          if (!inserted)
            t.Get(tg.geometry.kind == TargetKind::kMarker ? "id"
                  : t.Has("first_id")                     ? "first_id"
                                                          : "dictionary")
                .Fail("duplicate marker id " + std::to_string(id) + " of " + tg.geometry.dictionary +
                      ": target '" + it->second +
                      "' carries it too, so a detection could not tell them apart");
        }
        cell.targets.push_back(tg);
      });
  });
  errors.Try([&] {
    if (auto f = root.Find("files")) {
      f->CheckKeys({"snapshots", "observations"});
      if (auto s = f->Find("snapshots")) files->snapshots = s->AsString();
      if (auto o = f->Find("observations")) files->observations = o->AsString();
    }
  });
  errors.ThrowIfAny();
  return cell;
}

// ----- CSV -----

struct CsvFile {
  std::string name;  // for messages
  std::string text;
};

CsvFile LoadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open the file (does it exist and is it readable?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return {path, ss.str()};
}

// Calls f(line_number, fields) for every non-empty, non-comment line after the header; checks the header.
template <typename F>
void ForEachRow(const CsvFile& file, const std::vector<std::string>& header, Errors* errors, F f) {
  const std::string& t = file.text;
  size_t pos = 0;
  int line_no = 0;
  bool header_seen = false;
  std::vector<std::string_view> fields;
  while (pos < t.size() && !errors->full()) {
    size_t end = t.find('\n', pos);
    if (end == std::string::npos) end = t.size();
    std::string_view line(t.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line[0] == '#') continue;
    fields.clear();
    size_t s = 0;
    while (true) {
      size_t c = line.find(',', s);
      fields.push_back(line.substr(s, c == std::string_view::npos ? std::string_view::npos : c - s));
      if (c == std::string_view::npos) break;
      s = c + 1;
    }
    if (!header_seen) {
      header_seen = true;
      std::string got(line);
      std::string want;
      for (const auto& h : header) want += (want.empty() ? "" : ",") + h;
      if (got != want) {
        errors->Add(
            InputError::Format(file.name, line_no, "header", "expected '" + want + "', got '" + got + "'"));
        return;
      }
      continue;
    }
    if (fields.size() != header.size()) {
      errors->Add(InputError::Format(file.name, line_no, "",
                                     "expected " + std::to_string(header.size()) +
                                         " comma-separated values (" + Join(header) + "), got " +
                                         std::to_string(fields.size())));
      continue;
    }
    errors->Try([&] { f(line_no, fields); });
  }
  if (!header_seen)
    errors->Add(InputError::Format(file.name, 0, "", "the file is empty (expected the header line)"));
}

std::vector<std::string> SnapshotHeader(const Robot& robot) {
  std::vector<std::string> h = {"snapshot", "session"};
  if (robot.present) {
    for (const char* c : {"tx", "ty", "tz"}) h.push_back(c);
    for (int i = 0; i < robot.pose_rotation.NumValues(); ++i) h.push_back("r" + std::to_string(i + 1));
  }
  return h;
}

std::vector<Snapshot> ReadSnapshots(const std::string& path, const Cell& cell) {
  const CsvFile file = LoadText(path);
  const auto header = SnapshotHeader(cell.robot);
  Errors errors;
  std::vector<Snapshot> snaps;
  std::unordered_set<int> ids;
  ForEachRow(file, header, &errors, [&](int line, const std::vector<std::string_view>& f) {
    auto fail = [&](size_t col, const std::string& m) {
      throw InputError(file.name, line, "column " + header[col], m);
    };
    Snapshot s;
    const auto id = ParseInt(f[0]);
    if (!id || *id < 0 || *id > 1000000000)
      fail(0, "expected a snapshot id (integer >= 0), got '" + std::string(f[0]) + "'");
    s.id = static_cast<int>(*id);
    if (!ids.insert(s.id).second) fail(0, "duplicate snapshot id " + std::to_string(s.id));
    s.session = cell.SessionIndex(std::string(f[1]));
    if (s.session < 0)
      fail(1,
           "unknown session '" + std::string(f[1]) + "' (cell.yaml sessions: " + Join(cell.sessions) + ")");
    if (cell.robot.present) {
      double v[7];
      for (size_t i = 2; i < f.size(); ++i) {
        const auto d = ParseDouble(f[i]);
        if (!d || !std::isfinite(*d)) fail(i, "expected a finite number, got '" + std::string(f[i]) + "'");
        v[i - 2] = *d;
      }
      std::string error;
      const auto q = RotationFromValues(cell.robot.pose_rotation, v + 3, &error);
      if (!q)
        fail(5, error + " (rotation " + RotationTypeName(cell.robot.pose_rotation.type) +
                    " as cell.yaml robot.poses declares)");
      s.measured_world_from_flange =
          Pose(*q, Eigen::Vector3d(v[0], v[1], v[2]) * MetresPerUnit(cell.robot.pose_length_unit));
    }
    snaps.push_back(s);
  });
  if (errors.empty() && snaps.empty())
    errors.Add(InputError::Format(file.name, 0, "", "no snapshots (expected at least one row)"));
  errors.ThrowIfAny();
  return snaps;
}

std::vector<Observation> ReadObservations(const std::string& path, const Dataset& d) {
  const CsvFile file = LoadText(path);
  const std::vector<std::string> header = {"snapshot", "camera", "target", "point", "u_px", "v_px"};
  Errors errors;
  std::vector<Observation> obs;
  std::unordered_map<int, int> snapshot_index;
  for (size_t i = 0; i < d.snapshots.size(); ++i) snapshot_index[d.snapshots[i].id] = static_cast<int>(i);
  std::unordered_map<std::string, int> camera_index, target_index;
  for (size_t i = 0; i < d.cell.cameras.size(); ++i)
    camera_index[d.cell.cameras[i].name] = static_cast<int>(i);
  for (size_t i = 0; i < d.cell.targets.size(); ++i)
    target_index[d.cell.targets[i].name] = static_cast<int>(i);
  std::vector<std::unordered_set<int>> point_ids(d.cell.targets.size());
  for (size_t t = 0; t < d.cell.targets.size(); ++t)
    for (const auto& p : d.cell.targets[t].geometry.Points()) point_ids[t].insert(p.id);
  struct KeyHash {
    size_t operator()(const std::array<int, 4>& k) const {
      size_t h = 0;
      for (int v : k) h = h * 1000003u ^ std::hash<int>()(v);
      return h;
    }
  };
  std::unordered_set<std::array<int, 4>, KeyHash> seen;
  // Fast path for repeated names: observations come grouped by image.
  std::string last_cam, last_tgt;
  int last_c = -1, last_t = -1;
  ForEachRow(file, header, &errors, [&](int line, const std::vector<std::string_view>& f) {
    auto fail = [&](size_t col, const std::string& m) {
      throw InputError(file.name, line, "column " + header[col], m);
    };
    Observation o;
    const auto id = ParseInt(f[0]);
    if (!id) fail(0, "expected a snapshot id, got '" + std::string(f[0]) + "'");
    auto si = snapshot_index.find(static_cast<int>(*id));
    if (si == snapshot_index.end())
      fail(0, "unknown snapshot " + std::to_string(*id) + " (not in the snapshots file)");
    o.snapshot = si->second;
    if (f[1] == last_cam)
      o.camera = last_c;
    else {
      auto it = camera_index.find(std::string(f[1]));
      if (it == camera_index.end()) {
        std::vector<std::string> names;
        for (const auto& c : d.cell.cameras) names.push_back(c.name);
        fail(1, "unknown camera '" + std::string(f[1]) + "' (cell.yaml cameras: " + Join(names) + ")");
      }
      o.camera = last_c = it->second;
      last_cam = std::string(f[1]);
    }
    if (f[2] == last_tgt)
      o.target = last_t;
    else {
      auto it = target_index.find(std::string(f[2]));
      if (it == target_index.end())
        fail(2, "unknown target '" + std::string(f[2]) + "' (not in cell.yaml targets)");
      o.target = last_t = it->second;
      last_tgt = std::string(f[2]);
    }
    const auto p = ParseInt(f[3]);
    if (!p) fail(3, "expected a point id (integer), got '" + std::string(f[3]) + "'");
    if (!point_ids[o.target].count(static_cast<int>(*p)))
      fail(3, "target '" + d.cell.targets[o.target].name + "' has no point " + std::to_string(*p) +
                  " (it has " + std::to_string(point_ids[o.target].size()) + " points)");
    o.point = static_cast<int>(*p);
    const auto u = ParseDouble(f[4]), v = ParseDouble(f[5]);
    const CameraIntrinsics& in = d.cell.cameras[o.camera].intrinsics;
    if (!u || !std::isfinite(*u))
      fail(4, "expected a finite pixel coordinate, got '" + std::string(f[4]) + "'");
    if (!v || !std::isfinite(*v))
      fail(5, "expected a finite pixel coordinate, got '" + std::string(f[5]) + "'");
    if (*u < -0.5 || *u > in.width_px - 0.5)
      fail(4, "pixel " + std::string(f[4]) + " is outside the image of camera '" +
                  d.cell.cameras[o.camera].name + "' (expected -0.5 <= u <= " + std::to_string(in.width_px) +
                  " - 0.5)");
    if (*v < -0.5 || *v > in.height_px - 0.5)
      fail(5, "pixel " + std::string(f[5]) + " is outside the image of camera '" +
                  d.cell.cameras[o.camera].name + "' (expected -0.5 <= v <= " + std::to_string(in.height_px) +
                  " - 0.5)");
    o.u_px = *u;
    o.v_px = *v;
    if (!seen.insert({o.snapshot, o.camera, o.target, o.point}).second)
      fail(3, "duplicate observation of this point in this image");
    obs.push_back(o);
  });
  errors.ThrowIfAny();
  return obs;
}

// ----- writers -----

std::string Vec(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + FormatDouble(v[i]);
  return s + "]";
}

std::string PoseYaml(const Pose& p) {
  const Eigen::Quaterniond q = p.rotation.normalized();
  const double qv[4] = {q.w(), q.x(), q.y(), q.z()};
  return "{translation_m: " + Vec(p.translation.data(), 3) + ", quaternion_wxyz: " + Vec(qv, 4) + "}";
}

std::string LengthKey(const std::string& key, double metres) { return key + "_m: " + FormatDouble(metres); }

void WriteFileText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw InputError(path.string(), 0, "", "cannot write the file");
}

}  // namespace

std::string CellYamlText(const Dataset& d) {
  const Cell& c = d.cell;
  std::ostringstream o;
  o << "# cellcal cell description (docs/format.md). Poses are parent_from_child: translation in metres (or\n"
       "# translation_mm), rotation as declared by its key. Noise values are 1-sigma per axis.\n";
  o << "format: " << kFormatVersion << "\n";
  auto list = [&](const char* key, const std::vector<std::string>& v) {
    o << key << ": [";
    for (size_t i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
    o << "]\n";
  };
  list("sessions", c.sessions);
  if (!c.objects.empty()) list("objects", c.objects);
  if (!c.boards.empty()) list("boards", c.boards);
  if (c.robot.present) {
    const auto& r = c.robot;
    o << "robot:\n  noise: {translation_mm: " << FormatDouble(r.noise_translation_m * 1e3)
      << ", rotation_deg: " << FormatDouble(RadToDeg(r.noise_rotation_rad)) << "}\n";
    o << "  poses: {length_unit: " << (r.pose_length_unit == LengthUnit::kMetre ? "m" : "mm")
      << ", rotation: " << RotationTypeName(r.pose_rotation.type);
    if (r.pose_rotation.type == RotationType::kEulerDeg || r.pose_rotation.type == RotationType::kEulerRad)
      o << ", euler_sequence: " << r.pose_rotation.euler_sequence << ", euler_frame: "
        << (r.pose_rotation.euler_frame == EulerFrame::kIntrinsic ? "intrinsic" : "extrinsic");
    o << "}\n";
  }
  o << "cameras:\n";
  for (const Camera& cam : c.cameras) {
    const auto& in = cam.intrinsics;
    o << "  - name: " << cam.name << "\n    mount: " << cam.mount.ToString() << "\n";
    o << "    intrinsics: {width_px: " << in.width_px << ", height_px: " << in.height_px
      << ", fx_px: " << FormatDouble(in.fx_px) << ", fy_px: " << FormatDouble(in.fy_px)
      << ", cx_px: " << FormatDouble(in.cx_px) << ", cy_px: " << FormatDouble(in.cy_px)
      << ", distortion: " << Vec(in.distortion.data(), static_cast<int>(in.distortion.size())) << "}\n";
    o << "    pixel_noise_px: " << FormatDouble(cam.pixel_noise_px) << "\n";
    if (cam.intrinsics_sigma)
      o << "    intrinsics_sigma: {focal_px: " << FormatDouble(cam.intrinsics_sigma->focal_px)
        << ", center_px: " << FormatDouble(cam.intrinsics_sigma->center_px) << ", distortion: "
        << Vec(cam.intrinsics_sigma->distortion.data(),
               static_cast<int>(cam.intrinsics_sigma->distortion.size()))
        << "}\n";
    if (cam.mount_from_camera) o << "    extrinsics: " << PoseYaml(*cam.mount_from_camera) << "\n";
    if (cam.fixed) o << "    fixed: true\n";
  }
  o << "targets:\n";
  for (const Target& t : c.targets) {
    const TargetGeometry& g = t.geometry;
    o << "  - name: " << t.name << "\n    kind: " << TargetKindName(g.kind)
      << "\n    mount: " << t.mount.ToString() << "\n";
    switch (g.kind) {
      case TargetKind::kMarker:
        o << "    dictionary: " << g.dictionary << "\n    id: " << g.marker_id << "\n    "
          << LengthKey("side", g.marker_side_m) << "\n";
        break;
      case TargetKind::kArucoGrid:
        o << "    dictionary: " << g.dictionary << "\n    first_id: " << g.marker_id
          << "\n    markers_x: " << g.cols << "\n    markers_y: " << g.rows << "\n    "
          << LengthKey("side", g.marker_side_m) << "\n    " << LengthKey("separation", g.separation_m)
          << "\n";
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
        o << "    cols: " << g.cols << "\n    rows: " << g.rows << "\n    "
          << LengthKey("spacing", g.square_m) << "\n";
        break;
      case TargetKind::kPoints:
        o << "    points:\n";
        for (const auto& p : g.points)
          o << "      - {id: " << p.id << ", position_m: " << Vec(p.position_m.data(), 3) << "}\n";
        break;
    }
    if (t.mount_from_target) o << "    offset: " << PoseYaml(*t.mount_from_target) << "\n";
    if (t.prior == OffsetPrior::kFixed) o << "    offset_prior: fixed\n";
    if (t.prior == OffsetPrior::kPrior)
      o << "    offset_prior: {translation_mm: " << FormatDouble(t.prior_sigma_translation_m * 1e3)
        << ", rotation_deg: " << FormatDouble(RadToDeg(t.prior_sigma_rotation_rad)) << "}\n";
  }
  o << "files: {snapshots: snapshots.csv, observations: observations.csv}\n";
  return o.str();
}

std::string SnapshotsCsvText(const Dataset& d) {
  const Robot& r = d.cell.robot;
  std::string s;
  if (r.present) {
    s += std::string("# measured world_from_flange: tx,ty,tz in ") +
         (r.pose_length_unit == LengthUnit::kMetre ? "m" : "mm") + ", r1.. as " +
         RotationTypeName(r.pose_rotation.type);
    if (r.pose_rotation.type == RotationType::kEulerDeg || r.pose_rotation.type == RotationType::kEulerRad)
      s += " " + r.pose_rotation.euler_sequence +
           (r.pose_rotation.euler_frame == EulerFrame::kIntrinsic ? " intrinsic" : " extrinsic");
    s += " (cell.yaml robot.poses)\n";
  }
  const auto header = SnapshotHeader(r);
  for (size_t i = 0; i < header.size(); ++i) s += (i ? "," : "") + header[i];
  s += "\n";
  for (const Snapshot& snap : d.snapshots) {
    s += std::to_string(snap.id) + "," + d.cell.sessions[snap.session];
    if (r.present) {
      const Pose& p = *snap.measured_world_from_flange;
      const double unit = 1.0 / MetresPerUnit(r.pose_length_unit);
      for (int i = 0; i < 3; ++i) s += "," + FormatDouble(p.translation[i] * unit);
      Eigen::Quaterniond q = p.rotation.normalized();
      double v[4];
      switch (r.pose_rotation.type) {
        case RotationType::kQuaternionWxyz:
          v[0] = q.w(), v[1] = q.x(), v[2] = q.y(), v[3] = q.z();
          break;
        case RotationType::kQuaternionXyzw:
          v[0] = q.x(), v[1] = q.y(), v[2] = q.z(), v[3] = q.w();
          break;
        case RotationType::kRotationVectorRad:
        case RotationType::kRotationVectorDeg: {
          Eigen::Vector3d rv = RotationVectorFromQuaternion(q);
          if (r.pose_rotation.type == RotationType::kRotationVectorDeg) rv *= RadToDeg(1.0);
          v[0] = rv[0], v[1] = rv[1], v[2] = rv[2];
          break;
        }
        default: {
          Eigen::Vector3d e =
              EulerFromQuaternion(r.pose_rotation.euler_sequence, r.pose_rotation.euler_frame, q);
          if (r.pose_rotation.type == RotationType::kEulerDeg) e *= RadToDeg(1.0);
          v[0] = e[0], v[1] = e[1], v[2] = e[2];
        }
      }
      for (int i = 0; i < r.pose_rotation.NumValues(); ++i) s += "," + FormatDouble(v[i]);
    }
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

std::string TruthYamlText(const Truth& t, const std::string& kind) {
  std::ostringstream o;
  o << "# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.\n";
  o << "format: " << kFormatVersion << "\nkind: " << kind << "\n";
  if (!t.provenance.empty()) {
    o << "provenance:\n";
    for (const auto& [k, v] : t.provenance) o << "  " << k << ": \"" << v << "\"\n";
  }
  if (!t.pixel_noise_px.empty()) {
    o << "pixel_noise_px:\n";
    for (const auto& [k, v] : t.pixel_noise_px) o << "  " << k << ": " << FormatDouble(v) << "\n";
  }
  o << "frames:\n";
  for (const Frame& f : t.frames.frames) {
    o << "  - {name: \"" << f.name << "\", kind: " << FrameKindName(f.kind) << ", parent: \"" << f.parent
      << "\", pose: " << PoseYaml(f.parent_from_frame);
    if (f.covariance) {
      const Eigen::Matrix<double, 6, 6>& c = *f.covariance;
      const Eigen::Vector3d sr = c.diagonal().head<3>().cwiseSqrt() * RadToDeg(1.0),
                            st = c.diagonal().tail<3>().cwiseSqrt() * 1e3;
      o << ",\n      sigma_rotation_deg: " << Vec(sr.data(), 3)
        << ", sigma_translation_mm: " << Vec(st.data(), 3) << ",\n      covariance: [";
      for (int i = 0; i < 36; ++i) o << (i ? ", " : "") << FormatDouble(c(i / 6, i % 6));
      o << "]";
    }
    o << "}\n";
  }
  o << "outliers:" << (t.outliers.empty() ? " []" : "") << "\n";
  for (const auto& r : t.outliers)
    o << "  - {snapshot: " << r.snapshot_id << ", camera: " << r.camera << ", target: " << r.target
      << ", point: " << r.point << ", kind: " << r.kind << "}\n";
  return o.str();
}

Dataset ReadDataset(const std::string& dir, bool with_observations) {
  if (!fs::is_directory(dir))
    throw InputError(dir, 0, "", "not a directory (expected a dataset directory holding cell.yaml)");
  Dataset d;
  CellFiles files;
  d.cell = ReadCell(dir, &files);
  d.snapshots = ReadSnapshots((fs::path(dir) / files.snapshots).string(), d.cell);
  if (with_observations) d.observations = ReadObservations((fs::path(dir) / files.observations).string(), d);
  return d;
}

Cell ReadCellOnly(const std::string& dir) {
  if (!fs::is_directory(dir))
    throw InputError(dir, 0, "", "not a directory (expected a dataset directory holding cell.yaml)");
  CellFiles files;
  return ReadCell(dir, &files);
}

std::string ObservationsPath(const std::string& dir) {
  CellFiles files;
  const YamlField root =
      YamlField::Load((fs::path(dir) / "cell.yaml").string(), (fs::path(dir) / "cell.yaml").string());
  if (auto f = root.Find("files"))
    if (auto o = f->Find("observations")) files.observations = o->AsString();
  return (fs::path(dir) / files.observations).string();
}

std::vector<ImageEntry> ReadImageManifest(const std::string& dir, const Dataset& d) {
  const std::string cell_path = (fs::path(dir) / "cell.yaml").string();
  const YamlField root = YamlField::Load(cell_path, cell_path);
  const auto images = root.Find("images");
  if (!images)
    throw InputError(cell_path, root.line(), "images",
                     "missing field (an image manifest: {manifest: FILE} or {pattern: P, camera: NAME})");
  images->CheckKeys({"manifest", "pattern", "camera"});
  std::vector<ImageEntry> out;
  auto resolve = [&](const std::string& f) {
    return fs::path(f).is_absolute() ? f : (fs::path(dir) / f).string();
  };
  Errors errors;
  if (images->Has("pattern")) {
    const YamlField pf = images->Get("pattern");
    const std::string pattern = pf.AsString();
    if (pattern.find("{snapshot}") == std::string::npos)
      pf.Fail("expected a file name pattern containing {snapshot}");
    const YamlField cf = images->Get("camera");
    const int camera = d.cell.CameraIndex(cf.AsString());
    if (camera < 0) cf.Fail("unknown camera '" + cf.AsString() + "'");
    for (size_t k = 0; k < d.snapshots.size(); ++k) {
      std::string f = pattern;
      f.replace(f.find("{snapshot}"), 10, std::to_string(d.snapshots[k].id));
      out.push_back({static_cast<int>(k), camera, resolve(f)});
    }
  } else {
    const YamlField mf = images->Get("manifest");
    const CsvFile file = LoadText(resolve(mf.AsString()));
    std::set<std::pair<int, int>> seen;
    ForEachRow(
        file, {"snapshot", "camera", "file"}, &errors, [&](int line, const std::vector<std::string_view>& f) {
          const auto id = ParseInt(f[0]);
          const int k = id ? d.SnapshotIndex(static_cast<int>(*id)) : -1;
          if (k < 0)
            throw InputError(file.name, line, "column snapshot",
                             "unknown snapshot '" + std::string(f[0]) + "' (not in the snapshots file)");
          const int c = d.cell.CameraIndex(std::string(f[1]));
          if (c < 0)
            throw InputError(file.name, line, "column camera", "unknown camera '" + std::string(f[1]) + "'");
          if (!seen.insert({k, c}).second)
            throw InputError(file.name, line, "", "a second image for this snapshot and camera");
          out.push_back({k, c, resolve(std::string(f[2]))});
        });
  }
  for (const ImageEntry& e : out)
    if (!fs::exists(e.path))
      errors.Add(InputError::Format(
          e.path, 0, "", "image file does not exist (named by the image manifest of " + cell_path + ")"));
  errors.ThrowIfAny();
  return out;
}

Truth ReadTruth(const std::string& path) {
  const YamlField root = YamlField::Load(path, path);
  // A result carries the solver's report after the frames; only the frames are read back.
  root.CheckKeys({"format", "kind", "provenance", "pixel_noise_px", "frames", "outliers", "solver",
                  "intrinsics", "reprojection_rms_px", "robot_corrections", "dropped", "uncertainty",
                  "points", "baseline"});
  const YamlField ver = root.Get("format");
  if (ver.AsInt() != kFormatVersion)
    ver.Fail("unsupported format version " + std::to_string(ver.AsInt()) + " (expected " +
             std::to_string(kFormatVersion) + ")");
  Truth t;
  Errors errors;
  const YamlField kind = root.Get("kind");
  if (kind.AsString() != "truth" && kind.AsString() != "result")
    kind.Fail("expected truth or result, got '" + kind.AsString() + "'");
  if (auto p = root.Find("provenance"))
    for (auto it = p->node().begin(); it != p->node().end(); ++it)
      t.provenance[it->first.as<std::string>()] = it->second.as<std::string>();
  if (auto p = root.Find("pixel_noise_px"))
    for (auto it = p->node().begin(); it != p->node().end(); ++it)
      t.pixel_noise_px[it->first.as<std::string>()] =
          YamlField(it->second, path, "pixel_noise_px." + it->first.as<std::string>()).AsNonNegative();
  std::set<std::string> names;
  for (const YamlField& f : root.Get("frames").Elements())
    errors.Try([&] {
      f.CheckKeys(
          {"name", "kind", "parent", "pose", "covariance", "sigma_rotation_deg", "sigma_translation_mm"});
      Frame fr;
      fr.name = f.Get("name").AsString();
      if (fr.name.empty()) f.Get("name").Fail("expected a frame name");
      if (!names.insert(fr.name).second) f.Get("name").Fail("duplicate frame '" + fr.name + "'");
      const YamlField k = f.Get("kind");
      const auto kind = FrameKindFromName(k.AsString());
      if (!kind)
        k.Fail("expected camera, hand_eye, target, object, flange or board, got '" + k.AsString() + "'");
      fr.kind = *kind;
      const YamlField parent = f.Get("parent");
      fr.parent = parent.AsString();
      if (!Mount::Parse(fr.parent))
        parent.Fail("expected world, flange, object/NAME or board/NAME, got '" + fr.parent + "'");
      fr.parent_from_frame = f.Get("pose").AsPose();
      if (auto c = f.Find("covariance")) {
        const std::vector<double> v = c->AsDoubles(36);
        Eigen::Matrix<double, 6, 6> m;
        for (int i = 0; i < 36; ++i) m(i / 6, i % 6) = v[i];
        if ((m - m.transpose()).norm() > 1e-9 * m.norm() || m.diagonal().minCoeff() < 0)
          c->Fail(
              "expected a symmetric 6x6 covariance (row-major, rotation rad then translation m) with a "
              "non-negative diagonal");
        fr.covariance = m;
      }
      t.frames.frames.push_back(fr);
    });
  if (auto out = root.Find("outliers"))
    for (const YamlField& f : out->Elements())
      errors.Try([&] {
        f.CheckKeys({"snapshot", "camera", "target", "point", "kind"});
        t.outliers.push_back({f.Get("snapshot").AsInt(), f.Get("camera").AsString(),
                              f.Get("target").AsString(), f.Get("point").AsInt(), f.Get("kind").AsString()});
        if (t.outliers.back().kind != "wrong_pixel" && t.outliers.back().kind != "swapped_id")
          f.Get("kind").Fail("expected wrong_pixel or swapped_id, got '" + t.outliers.back().kind + "'");
      });
  errors.ThrowIfAny();
  return t;
}

void WriteDataset(const std::string& dir, const Dataset& d, const Truth* truth) {
  const fs::path target(dir);
  if (fs::exists(target)) {
    if (!fs::is_directory(target))
      throw InputError(dir, 0, "", "exists and is not a directory; choose another --out");
    // Replace only what this writer wrote before: any other file (notes, intrinsics files) keeps the folder.
    for (const auto& e : fs::directory_iterator(target)) {
      const std::string name = e.path().filename().string();
      if (name != "cell.yaml" && name != "snapshots.csv" && name != "observations.csv" &&
          name != "truth.yaml")
        throw InputError(
            dir, 0, "",
            "exists and holds '" + name +
                "', which is not part of a simulated dataset: refusing to replace it; choose another --out");
    }
  }
  const fs::path tmp = target.string() + ".partial-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) throw InputError(tmp.string(), 0, "", "cannot create the directory: " + ec.message());
  try {
    WriteFileText(tmp / "cell.yaml", CellYamlText(d));
    WriteFileText(tmp / "snapshots.csv", SnapshotsCsvText(d));
    WriteFileText(tmp / "observations.csv", ObservationsCsvText(d));
    if (truth) WriteFileText(tmp / "truth.yaml", TruthYamlText(*truth));
    if (fs::exists(target)) fs::remove_all(target);
    fs::rename(tmp, target);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace cellcal
