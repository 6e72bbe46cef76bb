// A start for a new cell (io/cell_skeleton.h).
#include "io/cell_skeleton.h"

#include <glob.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

#include "detect/detection.h"
#include "io/image_source.h"
#include "io/pose_file.h"
#include "io/target_spec.h"
#include "io/text_format.h"
#include "problems/errors.h"
#include "problems/geometry.h"
#include "problems/targets.h"

namespace cellcal {
namespace {
namespace fs = std::filesystem;

std::string CameraName(const std::string& stem) {
  std::string s;
  for (char c : stem) s += std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ? c : '_';
  return s.empty() ? "camera" : s;
}

// A folder of images is one camera; names that fall into several numbered series of two or more images
// each ("arm_0.png", "global_0_0.png", ...: the flat layout of several cameras) are refused, naming them.
void RefuseSeveralCamerasInOneFolder(const std::string& folder, const std::vector<std::string>& images) {
  std::map<std::string, int> series;
  for (const std::string& image : images) {
    std::string stem = fs::path(image).stem().string();
    // The last number (the snapshot's) and the separator before it go; the rest names the series.
    while (!stem.empty() && std::isdigit(static_cast<unsigned char>(stem.back()))) stem.pop_back();
    if (!stem.empty() && (stem.back() == '_' || stem.back() == '-' || stem.back() == '.')) stem.pop_back();
    ++series[stem];
  }
  std::string names;
  int several = 0;
  for (const auto& [prefix, n] : series)
    if (n >= 2)
      names += (several++ ? ", " : "") + (prefix.empty() ? std::string("(numbers)") : prefix) + "_*";
  if (several >= 2)
    throw InputError(
        "--images=" + folder + ": the image names fall into " + std::to_string(several) +
        " numbered series (" + names +
        "), and a folder of images is one camera: put each camera's images in a folder of its own "
        "(" +
        folder + "/CAMERA/...), as cellcal render writes them");
}

// One camera per sub-folder with images or per video; a folder of images alone is one camera.
std::vector<SkeletonCamera> FindCameras(const std::string& images) {
  std::vector<SkeletonCamera> out;
  if (fs::is_directory(images)) {
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(images)) entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());
    for (const fs::path& p : entries) {
      if (fs::is_directory(p)) {
        bool has_images = false;
        for (const auto& e : fs::directory_iterator(p)) has_images |= IsImageFile(e.path().string());
        if (has_images)
          out.push_back({CameraName(p.filename().string()), ListImages(p.string(), "--images")});
      } else if (IsVideoFile(p.string())) {
        out.push_back({CameraName(p.stem().string()), VideoFrameRefs(p.string(), 1)});
      }
    }
    if (out.empty()) {
      out.push_back({"camera", ListImages(images, "--images")});
      RefuseSeveralCamerasInOneFolder(images, out.front().images);
    }
  } else if (IsVideoFile(images)) {
    out.push_back({CameraName(fs::path(images).stem().string()), VideoFrameRefs(images, 1)});
  } else {
    throw InputError("--images=" + images +
                     ": expected a folder (of images, of one folder or video per camera) or a video");
  }
  for (SkeletonCamera& c : out) {
    std::string why;
    const cv::Mat first = ReadImage(c.images.front(), false, &why);
    if (first.empty()) throw InputError(c.images.front() + ": " + why);
    c.width = first.cols, c.height = first.rows;
  }
  return out;
}

// The snapshot ids: the number in every image name of a single camera when each has its own (so that pose
// files numbered alike pair with them), else 0, 1, 2, ... in order.
std::vector<int> SnapshotIds(const std::vector<SkeletonCamera>& cameras) {
  const size_t n = cameras.front().images.size();
  std::vector<int> ids(n);
  for (size_t i = 0; i < n; ++i) ids[i] = static_cast<int>(i);
  if (cameras.size() != 1) return ids;
  std::set<int> seen;
  std::vector<int> named;
  for (const std::string& ref : cameras.front().images) {
    const std::string stem = fs::path(SplitFrameRef(ref).first).stem().string();
    if (SplitFrameRef(ref).second >= 0) return ids;
    const size_t end = stem.find_last_of("0123456789");
    if (end == std::string::npos) return ids;
    size_t start = end;
    while (start > 0 && std::isdigit(static_cast<unsigned char>(stem[start - 1]))) --start;
    const auto v = ParseInt(stem.substr(start, end - start + 1));
    if (!v || *v > kMaxId || !seen.insert(static_cast<int>(*v)).second) return ids;
    named.push_back(static_cast<int>(*v));
  }
  return named;
}

struct Sightings {
  std::map<std::string, std::map<int, int>> markers;  // dictionary -> id -> images
  std::map<std::pair<int, int>, int> boards;          // chessboard layout -> images
  // dictionary -> camera -> id -> its centre in each image tried that shows it (px)
  std::map<std::string, std::map<int, std::map<int, std::vector<Eigen::Vector2d>>>> centres;
};

// What the images show, from up to 8 images per camera spread over the sequence.
Sightings Survey(const std::vector<SkeletonCamera>& cameras) {
  static const std::vector<std::pair<int, int>> layouts = {{13, 9}, {12, 9}, {11, 8}, {10, 7}, {9, 7},
                                                           {9, 6},  {8, 6},  {7, 6},  {8, 5},  {7, 5},
                                                           {6, 5},  {6, 4},  {5, 4}};
  Sightings s;
  for (size_t ci = 0; ci < cameras.size(); ++ci) {
    const SkeletonCamera& c = cameras[ci];
    const size_t tries = std::min<size_t>(8, c.images.size());
    for (size_t k = 0; k < tries; ++k) {
      std::string why;
      const cv::Mat grey = ReadImage(c.images[k * c.images.size() / tries], false, &why);
      if (grey.empty()) continue;
      for (const auto& [dict, found] : MarkersOfEveryDictionary(grey))
        for (const auto& [id, centre] : found) {
          ++s.markers[dict][id];
          s.centres[dict][static_cast<int>(ci)][id].push_back(centre);
        }
      // The largest found: a board shows every smaller one inside it.
      if (const auto board = FirstChessboardFound(grey, layouts)) ++s.boards[*board];
    }
  }
  return s;
}

// The dictionary with the most sightings, among equals the smallest (4X4_50 before 4X4_1000); its markers
// seen in many of the images tried (a false detection, ARUCO_ORIGINAL's codes being close to each other and
// to plain squares, in a few).
void ChooseMarkers(const Sightings& s, CellSkeleton* out) {
  long best = 0;
  for (const std::string& d : DictionaryNames()) {
    const auto m = s.markers.find(d);
    if (m == s.markers.end()) continue;
    long hits = 0;
    for (const auto& [id, n] : m->second) hits += n;
    if (hits > best || (hits == best && DictionarySize(d) < DictionarySize(out->dictionary)))
      best = hits, out->dictionary = d;
  }
  if (out->dictionary.empty()) return;
  const std::map<int, int>& seen = s.markers.at(out->dictionary);
  int most = 0;
  for (const auto& [id, n] : seen) most = std::max(most, n);
  for (const auto& [id, n] : seen)
    if (n >= std::max(2.0, 0.25 * most)) out->marker_ids.insert(id);
}

// Whether a marker keeps its place in a camera's images (seen in two or more of the images tried, its centre
// within 1 % of the image width of its mean in all of them) or moves; none when seen once.
std::optional<bool> StaysStill(const std::vector<Eigen::Vector2d>& centres, int width_px) {
  if (centres.size() < 2) return std::nullopt;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& c : centres) mean += c / static_cast<double>(centres.size());
  double largest = 0;
  for (const Eigen::Vector2d& c : centres) largest = std::max(largest, (c - mean).norm());
  return largest < std::max(3.0, 0.01 * width_px);
}

// With a robot, the mounts the markers' motion shows. A camera in which some marker keeps its place is fixed;
// a marker that moves in a fixed camera's images moves with the robot (on the flange). A camera in which
// every marker moves is on the flange when one of them keeps its place in a fixed camera (the camera moves,
// not the marker), or when no camera is fixed (one camera and a robot: the eye on the hand, the usual case;
// a camera fixed before a board on the flange looks the same); else it is fixed, looking at markers on the
// flange. A marker that keeps its place in a camera on the flange is on the flange too.
void GuessMounts(const Sightings& s, CellSkeleton* k) {
  const size_t n = k->cameras.size();
  k->camera_on_flange.assign(n, false);
  k->camera_reason.assign(n, "");
  const auto dict = s.centres.find(k->dictionary);
  std::map<int, std::map<int, bool>> still;  // camera -> marker -> keeps its place
  if (dict != s.centres.end())
    for (const auto& [c, markers] : dict->second)
      for (const auto& [id, centres] : markers)
        if (k->marker_ids.count(id))
          if (const auto v = StaysStill(centres, k->cameras[c].width)) still[c][id] = *v;
  std::vector<int> fixed_by(n, -1);  // a marker that keeps its place in the camera
  for (const auto& [c, m] : still)
    for (const auto& [id, v] : m)
      if (v && fixed_by[c] < 0) fixed_by[c] = id;
  const bool any_fixed = std::any_of(fixed_by.begin(), fixed_by.end(), [](int id) { return id >= 0; });
  for (size_t c = 0; c < n; ++c) {
    if (fixed_by[c] >= 0) {
      k->camera_reason[c] = "marker " + std::to_string(fixed_by[c]) + " keeps its place in its images";
      continue;
    }
    if (!any_fixed) {
      k->camera_on_flange[c] = true;
      k->camera_reason[c] =
          "no marker keeps its place in any camera: taken as the eye on the hand (a fixed camera before "
          "markers on the flange looks the same)";
      continue;
    }
    for (const auto& [id, v] : still[static_cast<int>(c)])
      for (size_t f = 0; f < n && !k->camera_on_flange[c]; ++f)
        if (fixed_by[f] >= 0 && still[static_cast<int>(f)].count(id) && still[static_cast<int>(f)][id]) {
          k->camera_on_flange[c] = true;
          k->camera_reason[c] = "marker " + std::to_string(id) +
                                " moves in its images and keeps its place in " + k->cameras[f].name +
                                "'s: this camera moves with the robot";
        }
    if (!k->camera_on_flange[c])
      k->camera_reason[c] = still[static_cast<int>(c)].empty()
                                ? "no marker seen in two of its images tried: guessed fixed"
                                : "every marker it sees moves in the fixed cameras too";
  }
  for (const auto& [c, m] : still)
    for (const auto& [id, v] : m) {
      const std::string& name = k->cameras[c].name;
      if (!v && !k->camera_on_flange[c] && !k->flange_markers.count(id)) {
        k->flange_markers.insert(id);
        k->marker_reason[id] = "moves in the images of the fixed camera " + name;
      } else if (v && k->camera_on_flange[c] && !k->flange_markers.count(id)) {
        k->flange_markers.insert(id);
        k->marker_reason[id] = "keeps its place in the images of " + name + ", on the flange";
      }
    }
  for (int id : k->marker_ids)
    if (!k->flange_markers.count(id) && !k->marker_reason.count(id))
      k->marker_reason[id] = "keeps its place in the world as far as the images tell";
}

// A guess of robot.poses from the first pose file: the count of values, the size of the translation (above
// 20: millimetres), angles beyond 2 pi (degrees, as KUKA's A, B, C). solve checks the convention against the
// pixels and names a better one.
std::string GuessedConvention(const std::string& pattern) {
  const size_t at = pattern.find("{snapshot}");
  glob_t g;
  std::string first;
  if (::glob((pattern.substr(0, at) + "*" + pattern.substr(at + 10)).c_str(), 0, nullptr, &g) == 0 &&
      g.gl_pathc > 0)
    first = g.gl_pathv[0];
  ::globfree(&g);
  if (first.empty()) throw InputError("--poses=" + pattern + ": no file matches");
  const std::vector<double> v = PoseFileNumbers(first);
  const std::string from = "  # CONFIRM: guessed from " + fs::path(first).filename().string() + ": ";
  double t = 0, r = 0;
  for (size_t i = 0; i < std::min<size_t>(3, v.size()); ++i) t = std::max(t, std::abs(v[i]));
  const std::string unit = t > 20 ? "mm" : "m";
  const std::string unit_why =
      "translation up to " + FormatFixed(t, 3) + (t > 20 ? " (millimetres)" : " (metres)");
  if (v.size() == 6) {
    for (size_t i = 3; i < 6; ++i) r = std::max(r, std::abs(v[i]));
    if (r > 2 * kPi)
      return "{length_unit: " + unit + ", rotation: euler_deg, euler_sequence: ZYX, euler_frame: intrinsic}" +
             from + "6 values, " + unit_why + ", angles up to " + FormatFixed(r, 1) +
             " (degrees; ZYX as KUKA's A, B, C)";
    return "{length_unit: " + unit + ", rotation: rotation_vector_rad}" + from + "6 values, " + unit_why +
           ", angles up to " + FormatFixed(r, 3) + " (a rotation vector in radians)";
  }
  if (v.size() == 7)  // w first or last: the numbers of a unit quaternion cannot tell
    return "{length_unit: " + unit + ", rotation: quaternion_wxyz}" + from + "7 values, " + unit_why +
           ", a quaternion taken as w, x, y, z (x, y, z, w cannot be told from the numbers: solve checks the "
           "convention against the pixels and names the better one)";
  if (v.size() == 12 || v.size() == 16) {
    for (size_t i : {3, 7, 11}) t = std::max(t, std::abs(v[i]));
    return "{length_unit: " + std::string(t > 20 ? "mm" : "m") + ", rotation: quaternion_wxyz}" + from +
           std::to_string(v.size()) + " values, a transform (rotation key unused)";
  }
  return "{length_unit: m, rotation: quaternion_wxyz}" + from + "key-value pairs or another layout";
}

std::string ListText(const std::set<int>& ids) {
  std::string s;
  for (int id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
  return s;
}

void WriteCameras(const CellSkeleton& k, std::ostream& cell) {
  const bool robot = !k.poses.empty();
  cell << "cameras:\n";
  for (size_t i = 0; i < k.cameras.size(); ++i) {
    const SkeletonCamera& c = k.cameras[i];
    const bool on_flange = robot && k.camera_on_flange[i];
    cell << "  - name: " << c.name << "\n"
         << "    mount: " << (on_flange ? "flange" : "world")
         << "  # CONFIRM: flange (on the robot) or world (fixed)" << (robot ? ": " + k.camera_reason[i] : "")
         << "\n"
         << "    # CONFIRM: a guess from the image size; calibrate with cellcal intrinsics, or give "
            "intrinsics_file\n"
         << "    intrinsics: {width_px: " << c.width << ", height_px: " << c.height << ", fx_px: " << c.width
         << ", fy_px: " << c.width << ", cx_px: " << FormatDouble((c.width - 1) / 2.0)
         << ", cy_px: " << FormatDouble((c.height - 1) / 2.0) << "}\n"
         << "    pixel_noise_px: learn  # solve learns it; declare a value (px) to have it checked\n";
    if (!robot && i == 0)
      cell << "    extrinsics: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n    fixed: true  # "
              "this camera "
              "defines the world\n";
  }
}

void WriteTargets(const CellSkeleton& k, std::ostream& cell) {
  const bool robot = !k.poses.empty();
  cell << "targets:\n";
  const std::string mount = robot ? "world" : "board/board";
  if (k.board_images > 0)
    cell << "  - name: chessboard  # seen in " << k.board_images << " of the images tried\n"
         << "    kind: chessboard\n    cols: " << k.board.first << "\n    rows: " << k.board.second
         << "  # inner corners\n"
         << "    square_m: 0.025  # CONFIRM: the side of a square, metres\n"
         << "    mount: " << mount << "  # CONFIRM\n"
         << (robot ? ""
                   : "    offset: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}\n    "
                     "offset_prior: fixed\n");
  if (!k.marker_ids.empty())
    cell << "  # " << k.dictionary << " markers seen, ids " << ListText(k.marker_ids)
         << ". Markers on one object: give them mount: object/NAME (listed under objects:) and their "
            "offsets; markers\n"
         << "  # of one board (a ChArUco board or a marker grid): replace them by one target of that kind.\n";
  for (int id : k.marker_ids)
    cell << "  - name: marker_" << id << "\n    kind: marker\n    dictionary: " << k.dictionary
         << "\n    id: " << id << "\n    side_m: 0.05  # CONFIRM: the printed marker's side, metres\n"
         << "    mount: " << (k.flange_markers.count(id) ? "flange" : mount) << "  # CONFIRM"
         << (k.marker_reason.count(id) ? ": " + k.marker_reason.at(id) : "") << "\n";
}

std::string CellYaml(const CellSkeleton& k, const std::string& images, const std::string& out_dir) {
  const bool robot = !k.poses.empty();
  std::ostringstream cell;
  cell << "# cellcal cell description written by `cellcal init` from " << images << " (docs/format.md).\n"
       << "# Every value marked CONFIRM is a guess: check it against the cell, then run\n"
       << "#   cellcal detect --dataset=" << out_dir << " && cellcal solve --dataset=" << out_dir
       << " --out=result.yaml\n"
       << "format: 1\nsessions: [session_0]\n";
  if (!robot)
    cell << "boards: [board]  # CONFIRM: the targets are on a board moved in front of the cameras\n";
  if (robot)
    cell << "robot:\n"
         << "  noise: {translation_mm: 0.1, rotation_deg: 0.01}  # CONFIRM: the robot's repeatability "
            "(estimated by solve "
            "anyway)\n"
         << "  poses: " << GuessedConvention(k.poses) << "\n";
  WriteCameras(k, cell);
  WriteTargets(k, cell);
  cell << "images: {manifest: images.csv}\n";
  return cell.str();
}

}  // namespace

CellSkeleton SurveyCell(const std::string& images, const std::string& poses) {
  CellSkeleton out;
  out.cameras = FindCameras(images);
  for (const SkeletonCamera& c : out.cameras)
    if (c.images.size() != out.cameras.front().images.size())
      throw InputError("--images=" + images + ": camera " + c.name + " has " +
                       std::to_string(c.images.size()) + " images, camera " + out.cameras.front().name + " " +
                       std::to_string(out.cameras.front().images.size()) +
                       ": the i-th images of the cameras are one snapshot, so every camera needs as many");
  out.snapshot_ids = SnapshotIds(out.cameras);
  const Sightings s = Survey(out.cameras);
  ChooseMarkers(s, &out);
  for (const auto& [l, n] : s.boards)
    if (n > out.board_images) out.board = l, out.board_images = n;
  if (out.marker_ids.empty() && out.board_images == 0)
    throw InputError("--images=" + images +
                     ": no ArUco or AprilTag marker of any predefined dictionary and no "
                     "chessboard of a common layout in the images tried: nothing to start a cell from");
  // The pose files as given, from the current directory (the new dataset's folder is not where they are).
  if (!poses.empty()) {
    out.poses = fs::absolute(poses).string();
    if (out.poses.find("{snapshot}") == std::string::npos)
      throw InputError("--poses=" + poses + ": expected a file pattern containing {snapshot}");
    GuessMounts(s, &out);
  }
  return out;
}

std::map<std::string, std::string> CellSkeletonFiles(const CellSkeleton& k,
                                                     const std::string& images,
                                                     const std::string& out_dir) {
  std::ostringstream manifest, snapshots;
  manifest << "snapshot,camera,file\n";
  // Paths relative to the new dataset (as the manifest reads them), so that the two folders can move
  // together; absolute where no relative path leads there.
  const fs::path base = fs::absolute(out_dir).lexically_normal();
  auto path_in_manifest = [&](const std::string& image) {
    const fs::path absolute = fs::absolute(image).lexically_normal();
    const fs::path relative = absolute.lexically_relative(base);
    return relative.empty() ? absolute.string() : relative.string();
  };
  for (size_t i = 0; i < k.snapshot_ids.size(); ++i)
    for (const SkeletonCamera& c : k.cameras)
      manifest << k.snapshot_ids[i] << "," << c.name << "," << path_in_manifest(c.images[i]) << "\n";
  snapshots << "snapshot,session\n";
  for (int id : k.snapshot_ids) snapshots << id << ",session_0\n";
  return {{"cell.yaml", CellYaml(k, images, out_dir)},
          {"images.csv", manifest.str()},
          {"snapshots.csv", snapshots.str()}};
}

}  // namespace cellcal
