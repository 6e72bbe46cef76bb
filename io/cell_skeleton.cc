// A start for a new cell (io/cell_skeleton.h).
#include "io/cell_skeleton.h"

#include <glob.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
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
    if (out.empty()) out.push_back({"camera", ListImages(images, "--images")});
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
};

// What the images show, from up to 8 images per camera spread over the sequence.
Sightings Survey(const std::vector<SkeletonCamera>& cameras) {
  static const std::vector<std::pair<int, int>> layouts = {{13, 9}, {12, 9}, {11, 8}, {10, 7}, {9, 7},
                                                           {9, 6},  {8, 6},  {7, 6},  {8, 5},  {7, 5},
                                                           {6, 5},  {6, 4},  {5, 4}};
  Sightings s;
  for (const SkeletonCamera& c : cameras) {
    const size_t tries = std::min<size_t>(8, c.images.size());
    for (size_t k = 0; k < tries; ++k) {
      std::string why;
      const cv::Mat grey = ReadImage(c.images[k * c.images.size() / tries], false, &why);
      if (grey.empty()) continue;
      for (const auto& [dict, found] : MarkersOfEveryDictionary(grey))
        for (int id : found) ++s.markers[dict][id];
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
    const bool on_flange = robot && k.cameras.size() == 1;
    cell << "  - name: " << c.name << "\n"
         << "    mount: " << (on_flange ? "flange" : "world")
         << "  # CONFIRM: flange (on the robot) or world (fixed)\n"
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
         << "    mount: " << mount << "  # CONFIRM\n";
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
