// Implementation of the cell.yaml reader (see cell_reader.h).
#include "io/cell_reader.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <set>
#include <utility>

#include "io/frame_file.h"
#include "io/input_errors.h"
#include "io/intrinsics_io.h"
#include "io/names.h"
#include "io/text_format.h"
#include "io/yaml_field.h"

namespace cellcal {
namespace fs = std::filesystem;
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

namespace {

// A 1-sigma read where a division by it follows: 0 (exact, where allowed) or within [low, high] of its unit
// (docs/format.md §2.2), so that neither 1e-300 nor 1e300 reaches the solver.
double ReadSigma(const YamlField& v, double low, double high, bool zero_allowed, const char* unit) {
  const double x = zero_allowed ? v.AsNonNegative() : v.AsPositive();
  if ((x != 0 || !zero_allowed) && (x < low || x > high))
    v.Fail("expected " + std::string(zero_allowed ? "0 (exact) or " : "") + "a sigma in [" +
           FormatDouble(low) + ", " + FormatDouble(high) + "] " + unit + ", got " + FormatDouble(x));
  return x;
}

// pixel_noise_px: a sigma in px, or `learn` (none declared: learned by the solve from a start value).
void ReadPixelNoise(const YamlField& noise, Camera* c) {
  if (noise.IsScalar() && noise.node().Scalar() == "learn") {
    c->pixel_noise_px = kLearnedPixelNoiseStartPx;
    c->pixel_noise_learned = true;
  } else {
    c->pixel_noise_px = ReadSigma(noise, 1e-3, 1e3, false, "px");
  }
}

Camera ReadCamera(const YamlField& f, const std::string& dir) {
  f.CheckKeys({"name", "mount", "intrinsics", "intrinsics_file", "intrinsics_sigma", "intrinsics_covariance",
               "pixel_noise_px", "extrinsics", "fixed"});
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
      else if (s == "visp")
        format = IntrinsicsFormat::kVisp;
      else
        fmt->Fail("expected opencv, ros or visp, got '" + s + "'");
    }
    const fs::path p = fs::path(rel).is_absolute() ? fs::path(rel) : fs::path(dir) / rel;
    if (!fs::exists(p)) fi.Get("path").Fail("file '" + p.string() + "' does not exist");
    c.intrinsics = ReadIntrinsicsFile(p.string(), format, p.string(), &c.intrinsics_covariance);
    c.intrinsics_file = p.string();
    if (format == IntrinsicsFormat::kOpenCv || format == IntrinsicsFormat::kAuto)
      c.intrinsics_flagged_images = ReadFlaggedImages(p.string());
  }
  ReadPixelNoise(f.Get("pixel_noise_px"), &c);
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
  if (auto cov = f.Find("intrinsics_covariance")) {
    if (c.intrinsics_sigma) cov->Fail("give intrinsics_sigma or intrinsics_covariance, not both");
    const int n = 4 + static_cast<int>(c.intrinsics.distortion.size());
    const std::vector<double> v = cov->AsDoubles(n * n);
    Eigen::MatrixXd m =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(v.data(), n,
                                                                                                 n);
    if (!IsCovariance(m))
      cov->Fail("expected a symmetric positive semi-definite " + std::to_string(n) + "x" + std::to_string(n) +
                " matrix, row-major over fx, fy, cx, cy (px) and the distortion coefficients");
    c.intrinsics_covariance = m;
  }
  if (auto e = f.Find("extrinsics")) c.mount_from_camera = e->AsPose();
  if (auto fx = f.Find("fixed")) c.fixed = fx->AsBool();
  if (c.fixed && !c.mount_from_camera)
    throw InputError(f.file(), f.line(), f.path() + ".extrinsics",
                     "missing field (a fixed camera needs its extrinsics)");
  return c;
}

// Counts and ids of a target's layout: bounded (docs/format.md §3.5) so that no layout allocates billions of
// points and no marker id overflows.
constexpr int kMaxLayoutCount = 1000, kMaxMarkerId = 100000;

int ReadCount(const YamlField& f, const char* key, int min_value, int max_value = kMaxLayoutCount) {
  const YamlField v = f.Get(key);
  const int n = v.AsInt();
  if (n < min_value || n > max_value)
    v.Fail("expected an integer in [" + std::to_string(min_value) + ", " + std::to_string(max_value) +
           "], got " + std::to_string(n));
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

// A points target's points: unique ids >= 0, each at position_m or position_mm.
std::vector<TargetPoint> ReadPoints(const YamlField& pts) {
  std::vector<TargetPoint> points;
  std::set<int> ids;
  for (const YamlField& p : pts.Elements()) {
    p.CheckKeys({"id", "position_m", "position_mm"});
    TargetPoint tp;
    const YamlField id = p.Get("id");
    tp.id = id.AsInt();
    if (tp.id < 0) id.Fail("expected an id >= 0");
    if (!ids.insert(tp.id).second) id.Fail("duplicate point id " + std::to_string(tp.id));
    const bool m = p.Has("position_m"), mm = p.Has("position_mm");
    if (m == mm)
      p.Fail(m ? "give position_m or position_mm, not both" : "missing field position_m (or position_mm)");
    const auto v = p.Get(m ? "position_m" : "position_mm").AsDoubles(3);
    tp.position_m = Eigen::Vector3d(v[0], v[1], v[2]) * (m ? 1.0 : 1e-3);
    points.push_back(tp);
  }
  if (points.empty()) pts.Fail("expected at least one point");
  return points;
}

// The target's marker ids within its dictionary.
void CheckIdsInDictionary(const YamlField& f, const TargetGeometry& g) {
  if (g.dictionary.empty()) return;
  const int size = *DictionarySize(g.dictionary);
  const auto ids = g.MarkerIds();
  if (!ids.empty() && ids.back() >= size)
    f.Get(g.kind == TargetKind::kMarker ? "id" : "first_id")
        .Fail("marker id " + std::to_string(ids.back()) + " is beyond " + g.dictionary +
              ", which has ids 0.." + std::to_string(size - 1));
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
      g.marker_id = ReadCount(f, "id", 0, kMaxMarkerId);
      g.marker_side_m = f.LengthField("side");
      break;
    case TargetKind::kArucoGrid:
      allow({"dictionary", "first_id", "markers_x", "markers_y", "side_m", "side_mm", "separation_m",
             "separation_mm"});
      g.dictionary = ReadDictionary(f);
      g.marker_id = f.Has("first_id") ? ReadCount(f, "first_id", 0, kMaxMarkerId) : 0;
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
      g.marker_id = f.Has("first_id") ? ReadCount(f, "first_id", 0, kMaxMarkerId) : 0;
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
      if (kind == TargetKind::kCircleGrid) allow({"origin_dot"});
      g.cols = ReadCount(f, "cols", 2);
      g.rows = ReadCount(f, "rows", 2);
      g.square_m = f.LengthField("spacing");
      if (auto od = f.Find("origin_dot")) {
        g.origin_dot = od->AsBool();
        if (g.origin_dot && g.cols == g.rows)
          od->Fail("an origin dot resolves a half turn only: give a grid with cols != rows");
      }
      break;
    case TargetKind::kPoints:
      allow({"points"});
      g.points = ReadPoints(f.Get("points"));
      break;
  }
  f.CheckKeys(keys);
  CheckIdsInDictionary(f, g);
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
  const auto mount = ParseMount(mf.AsString());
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
      t.prior_sigma_translation_m = ReadSigma(p->Get("translation_mm"), 1e-6, 1e4, true, "mm") * 1e-3;
      t.prior_sigma_rotation_rad = DegToRad(ReadSigma(p->Get("rotation_deg"), 1e-6, 90, true, "degrees"));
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

// A 6x6 pose covariance, row-major over [rx, ry, rz (rad), tx, ty, tz (m)] in the child frame: symmetric,
// positive semi-definite; a component known exactly (variance 0) is uncorrelated, and the rotation is exact
// as a whole or not at all.
Matrix6d ReadPoseCovariance(const YamlField& f) {
  const std::vector<double> v = f.AsDoubles(36);
  Matrix6d m;
  for (int i = 0; i < 36; ++i) m(i / 6, i % 6) = v[i];
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(1e-300, m.cwiseAbs().maxCoeff()))
    f.Fail("expected a symmetric 6x6 matrix (row-major, rotation rad then translation m)");
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(m);
  if (es.eigenvalues().minCoeff() < -1e-12 * std::max(1e-300, es.eigenvalues().maxCoeff()))
    f.Fail("expected a positive semi-definite covariance (an eigenvalue is negative)");
  const Eigen::Vector3d rotation_variance = m.diagonal().head<3>();
  if (rotation_variance.minCoeff() == 0 && rotation_variance.maxCoeff() > 0)
    f.Fail(
        "the rotation variances are 0 on some axes only: give all three or none as 0 (an exactly known "
        "rotation)");
  for (int i = 0; i < 6; ++i)
    if (m(i, i) == 0 && (m.row(i).cwiseAbs().maxCoeff() > 0 || m.col(i).cwiseAbs().maxCoeff() > 0))
      f.Fail("component " + std::to_string(i) +
             " has variance 0 (known exactly) but a nonzero covariance with another");
  return m;
}

// The value a text field names among `choices`; fails "expected EXPECTED, got 'TEXT'" otherwise.
template <typename E>
E ReadChoice(const YamlField& f,
             std::initializer_list<std::pair<const char*, E>> choices,
             const std::string& expected) {
  const std::string v = f.AsString();
  for (const auto& choice : choices)
    if (v == choice.first) return choice.second;
  f.Fail("expected " + expected + ", got '" + v + "'");
}

// robot.kinematics: the arm's Denavit-Hartenberg model (problems/kinematics.h, docs/kinematics.md).
Robot ReadRobot(const YamlField& f) {
  f.CheckKeys({"noise", "poses", "kinematics"});
  Robot r;
  r.present = true;
  if (auto k = f.Find("kinematics")) r.kinematics = ReadKinematics(*k, &r.joint_unit);
  const YamlField noise = f.Get("noise");
  noise.CheckKeys({"translation_mm", "rotation_deg", "covariance_rad_m"});
  if (auto c = noise.Find("covariance_rad_m")) {
    if (noise.Has("translation_mm") || noise.Has("rotation_deg"))
      c->Fail("give either translation_mm and rotation_deg (per axis) or covariance_rad_m, not both");
    r.noise_covariance = ReadPoseCovariance(*c);
    r.noise_translation_m = std::sqrt(r.noise_covariance->diagonal().tail<3>().maxCoeff());
    r.noise_rotation_rad = std::sqrt(r.noise_covariance->diagonal().head<3>().maxCoeff());
  } else {
    r.noise_translation_m = ReadSigma(noise.Get("translation_mm"), 1e-6, 1e4, true, "mm") * 1e-3;
    r.noise_rotation_rad = DegToRad(ReadSigma(noise.Get("rotation_deg"), 1e-6, 90, true, "degrees"));
  }
  const YamlField poses = f.Get("poses");
  poses.CheckKeys({"length_unit", "rotation", "euler_sequence", "euler_frame", "direction"});
  if (auto d = poses.Find("direction"))
    r.pose_direction = ReadChoice<PoseDirection>(*d,
                                                 {{"world_from_flange", PoseDirection::kWorldFromFlange},
                                                  {"flange_from_world", PoseDirection::kFlangeFromWorld}},
                                                 "world_from_flange (the flange in the robot base, as most "
                                                 "controllers report it) or flange_from_world");
  r.pose_length_unit = ReadChoice<LengthUnit>(
      poses.Get("length_unit"), {{"m", LengthUnit::kMetre}, {"mm", LengthUnit::kMillimetre}}, "m or mm");
  r.pose_rotation = poses.AsRotationConvention();
  return r;
}

std::vector<std::string> ReadSessions(const YamlField& root) {
  std::vector<std::string> sessions = ReadNameList(root, "sessions", {"default"});
  if (sessions.empty()) root.Get("sessions").Fail("expected at least one session name");
  return sessions;
}

// The image manifest is read by detect (image_manifest.cc); its form is checked with the rest of the cell.
void CheckImagesField(const YamlField& root) {
  const auto im = root.Find("images");
  if (!im) return;
  if (!im->IsMap()) im->Fail("expected {manifest: FILE}, {pattern: P, camera: NAME} or {per_camera: DIR}");
  im->CheckKeys({"manifest", "pattern", "camera", "per_camera", "frame_step"});
  if (im->Has("manifest") + im->Has("pattern") + im->Has("per_camera") != 1)
    im->Fail("give exactly one of manifest, pattern (with camera) or per_camera");
  if (im->Has("pattern") != im->Has("camera")) im->Fail("pattern and camera go together");
}

// A camera or target (`what`) on the flange needs a robot. A robot section that failed to read has its own
// error: no second, wrong one here.
void RequireRobotForFlange(const YamlField& root,
                           const YamlField& element,
                           const Mount& mount,
                           const Cell& cell,
                           const std::string& what) {
  if (mount.kind == MountKind::kFlange && !cell.robot.present && !root.Has("robot"))
    element.Get("mount").Fail("a " + what +
                              " on the flange needs a robot: add a robot section with the flange poses");
}

// Every camera into cell->cameras (each one's errors collected apart); after the robot section.
void ReadCameras(const YamlField& root, const std::string& dir, Cell* cell_out, ErrorCollector* errors_out) {
  Cell& cell = *cell_out;
  ErrorCollector& errors = *errors_out;
  const YamlField cams = root.Get("cameras");
  const auto elems = cams.Elements();
  if (elems.empty()) cams.Fail("expected at least one camera");
  for (const YamlField& c : elems)
    errors.Try([&] {
      Camera cam = ReadCamera(c, dir);
      if (cell.CameraIndex(cam.name) >= 0) c.Get("name").Fail("duplicate camera name '" + cam.name + "'");
      RequireRobotForFlange(root, c, cam.mount, cell, "camera");
      cell.cameras.push_back(cam);
    });
}

// Every target into cell->targets, no marker id of a dictionary carried twice; after the cameras.
void ReadTargets(const YamlField& root, Cell* cell_out, ErrorCollector* errors_out) {
  Cell& cell = *cell_out;
  ErrorCollector& errors = *errors_out;
  const YamlField tgts = root.Get("targets");
  const auto elems = tgts.Elements();
  if (elems.empty()) tgts.Fail("expected at least one target");
  std::map<std::pair<std::string, int>, std::string> marker_owner;
  for (const YamlField& t : elems)
    errors.Try([&] {
      Target tg = ReadTarget(t, cell);
      if (cell.TargetIndex(tg.name) >= 0) t.Get("name").Fail("duplicate target name '" + tg.name + "'");
      RequireRobotForFlange(root, t, tg.mount, cell, "target");
      for (int id : tg.geometry.MarkerIds()) {
        auto [it, inserted] = marker_owner.emplace(std::make_pair(tg.geometry.dictionary, id), tg.name);
        if (!inserted)
          t.Get(tg.geometry.kind == TargetKind::kMarker ? "id"
                : t.Has("first_id")                     ? "first_id"
                                                        : "dictionary")
              .Fail("duplicate marker id " + std::to_string(id) + " of " + tg.geometry.dictionary +
                    ": target '" + it->second + "' carries it too, so a detection could not tell them apart");
      }
      cell.targets.push_back(tg);
    });
}

}  // namespace

namespace {

// A joint's `estimate` list (which of a, alpha, d, theta_offset to estimate) and its prior sigmas on the
// corrections: sigma_mm on a and d, sigma_deg on alpha and the theta offset.
void ReadJointCalibration(const YamlField& e, DhJoint* j) {
  if (auto list = e.Find("estimate")) {
    if (!list->IsSequence()) list->Fail("expected a list of a, alpha, d, theta_offset");
    std::array<bool, kDhParametersPerJoint> mask{};
    for (const YamlField& item : list->Elements()) {
      const std::string name = item.AsName();
      const auto at = std::find(kDhParameterNames.begin(), kDhParameterNames.end(), name);
      if (at == kDhParameterNames.end()) item.Fail("'" + name + "': expected a, alpha, d or theta_offset");
      mask[at - kDhParameterNames.begin()] = true;
    }
    j->estimate = mask;
  }
  if (auto s = e.Find("sigma_mm")) {
    const double sigma_m = ReadSigma(*s, 1e-6, 1e4, false, "mm") * 1e-3;
    j->prior_sigma[0] = j->prior_sigma[2] = sigma_m;
  }
  if (auto s = e.Find("sigma_deg")) {
    const double sigma_rad = DegToRad(ReadSigma(*s, 1e-6, 90, false, "degrees"));
    j->prior_sigma[1] = j->prior_sigma[3] = sigma_rad;
  }
}

}  // namespace

KinematicModel ReadKinematics(const YamlField& f, AngleUnit* joint_unit) {
  f.CheckKeys({"convention", "joint_unit", "base", "flange", "joints"});
  KinematicModel m;
  *joint_unit =
      ReadChoice<AngleUnit>(f.Get("joint_unit"), {{"deg", AngleUnit::kDegree}, {"rad", AngleUnit::kRadian}},
                            "deg or rad (the unit of the joint columns in snapshots.csv)");
  m.convention = ReadChoice<DhConvention>(
      f.Get("convention"), {{"dh", DhConvention::kStandard}, {"modified_dh", DhConvention::kModified}},
      "dh (standard Denavit-Hartenberg, as Universal Robots publish theirs) or modified_dh (Craig's, as "
      "Franka "
      "publish theirs)");
  if (auto b = f.Find("base")) m.world_from_base = b->AsPose();
  if (auto t = f.Find("flange")) m.last_from_flange = t->AsPose();
  const YamlField joints = f.Get("joints");
  const std::vector<YamlField> elements = joints.Elements();
  if (elements.empty()) joints.Fail("expected at least one joint");
  std::set<std::string> names;
  for (size_t i = 0; i < elements.size(); ++i) {
    const YamlField& e = elements[i];
    e.CheckKeys({"name", "a_m", "a_mm", "alpha_deg", "alpha_rad", "d_m", "d_mm", "theta_offset_deg",
                 "theta_offset_rad", "estimate", "sigma_mm", "sigma_deg"});
    DhJoint j;
    j.name = e.Has("name") ? e.Get("name").AsName() : "joint_" + std::to_string(i + 1);
    if (!names.insert(j.name).second) e.Get("name").Fail("a second joint named '" + j.name + "'");
    j.a_m = e.LengthField("a", false);
    j.alpha_rad = e.AngleField("alpha");
    j.d_m = e.LengthField("d", false);
    j.theta_offset_rad = e.OptionalAngleField("theta_offset").value_or(0.0);
    ReadJointCalibration(e, &j);
    m.joints.push_back(j);
  }
  return m;
}

Cell ReadCell(const std::string& dir, CellFiles* files) {
  const std::string path = (fs::path(dir) / "cell.yaml").string();
  const YamlField root = YamlField::Load(path, path);
  ErrorCollector errors;
  Cell cell;
  root.CheckKeys(
      {"format", "sessions", "objects", "boards", "robot", "cameras", "targets", "files", "images"});
  const YamlField ver = root.Get("format");
  cell.format_version = ver.AsInt();
  if (cell.format_version != kFormatVersion)
    ver.Fail("unsupported format version " + std::to_string(cell.format_version) +
             " (this cellcal reads version " + std::to_string(kFormatVersion) + ")");
  errors.Try([&] { cell.sessions = ReadSessions(root); });
  errors.Try([&] { CheckImagesField(root); });
  errors.Try([&] { cell.objects = ReadNameList(root, "objects", {}); });
  errors.Try([&] { cell.boards = ReadNameList(root, "boards", {}); });
  errors.Try([&] {
    if (auto r = root.Find("robot")) cell.robot = ReadRobot(*r);
  });
  errors.Try([&] { ReadCameras(root, dir, &cell, &errors); });
  errors.Try([&] { ReadTargets(root, &cell, &errors); });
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

Cell ReadCellRobot(const std::string& dir) {
  const std::string path = (fs::path(dir) / "cell.yaml").string();
  const YamlField root = YamlField::Load(path, path);
  Cell cell;
  cell.sessions = ReadSessions(root);
  if (auto r = root.Find("robot")) cell.robot = ReadRobot(*r);
  return cell;
}

}  // namespace cellcal
