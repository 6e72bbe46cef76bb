// Detection over a whole dataset (io/dataset_detection.h).
#include "io/dataset_detection.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "io/dataset_io.h"
#include "io/image_source.h"
#include "problems/errors.h"
#include "solver/chessboard_order.h"
#include "solver/conventions.h"

namespace cellcal {
namespace {

const std::string kNothingWritten = "nothing written (the observations file is left as it is)";

// Every image's detections; `errors` per image (empty when it was read; an image of another size is not
// decoded and is reported by its size).
std::vector<ImageDetections> DetectImages(const Dataset& d,
                                          const std::vector<ImageEntry>& images,
                                          const DatasetDetectionOptions& opt,
                                          std::vector<std::string>* errors) {
  std::vector<TargetGeometry> targets;
  for (const Target& t : d.cell.targets) targets.push_back(t.geometry);
  std::vector<ImageDetections> found(images.size());
  errors->assign(images.size(), "");
  const OpenCvThreadsOff serial_opencv;  // the images are the parallelism
  ParallelFor(
      images.size(), opt.threads,
      [&](size_t i) {
        // The size from the header first: an image of another camera (or a huge one) is not decoded.
        const CameraIntrinsics& in = d.cell.cameras[images[i].camera].intrinsics;
        if (const auto size = ImageHeaderSize(images[i].path);
            size && (size->first != in.width_px || size->second != in.height_px)) {
          found[i].width_px = size->first, found[i].height_px = size->second;
          return;
        }
        std::string error;
        const cv::Mat grey = ReadImage(images[i].path, /*colour=*/false, &error);
        if (grey.empty() || !DetectInImage(grey, targets, &found[i], &error, &in))
          (*errors)[i] = error.empty() ? "cannot be read" : error;
      },
      opt.progress);
  return found;
}

// The images that cannot be used: unreadable, or not their camera's size.
std::vector<std::string> ImageProblems(const Dataset& d,
                                       const std::vector<ImageEntry>& images,
                                       const std::vector<ImageDetections>& found,
                                       const std::vector<std::string>& errors) {
  std::vector<std::string> bad;
  for (size_t i = 0; i < images.size(); ++i) {
    const Camera& camera = d.cell.cameras[images[i].camera];
    const CameraIntrinsics& in = camera.intrinsics;
    if (!errors[i].empty())
      bad.push_back(images[i].path + ": " + errors[i]);
    else if (found[i].width_px != in.width_px || found[i].height_px != in.height_px)
      bad.push_back(images[i].path + ": image is " + std::to_string(found[i].width_px) + "x" +
                    std::to_string(found[i].height_px) + " px, camera '" + camera.name + "' is " +
                    std::to_string(in.width_px) + "x" + std::to_string(in.height_px));
  }
  return bad;
}

// A board whose markers contradict its layout would give corners with wrong ids.
std::vector<std::string> SwappedLayoutProblems(const std::string& dir,
                                               const Dataset& d,
                                               const std::vector<ImageDetections>& found) {
  std::vector<std::string> bad;
  for (const LayoutEvidence& e : SwappedBoardLayouts(found)) {
    const Target& t = d.cell.targets[e.target];
    const auto keys = LayoutKeys(t.geometry.kind);
    bad.push_back(dir + "/cell.yaml: targets[" + t.name + "]." + keys.first +
                  ": the board's layout looks swapped: the markers found fit " + keys.first + ": " +
                  std::to_string(t.geometry.rows) + ", " + keys.second + ": " +
                  std::to_string(t.geometry.cols) + " (median RMS " + FormatPx(e.swapped_px) + " over " +
                  std::to_string(e.images) + " images) far better than the declared " +
                  std::to_string(t.geometry.cols) + " x " + std::to_string(t.geometry.rows) + " (" +
                  FormatPx(e.declared_px) + "): swap " + keys.first + " and " + keys.second);
  }
  return bad;
}

// The observations of every image in snapshot and camera order; the points found per target.
std::vector<int> CollectObservations(const std::vector<ImageEntry>& images,
                                     const std::vector<ImageDetections>& found,
                                     Dataset* d) {
  std::vector<size_t> order(images.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return std::tie(images[a].snapshot, images[a].camera) < std::tie(images[b].snapshot, images[b].camera);
  });
  std::vector<int> per_target(d->cell.targets.size(), 0);
  for (size_t i : order)
    for (const TargetDetection& t : found[i].targets)
      for (size_t p = 0; p < t.ids.size(); ++p) {
        d->observations.push_back({images[i].snapshot, images[i].camera, t.target, t.ids[p],
                                   t.pixels_px[p].x(), t.pixels_px[p].y()});
        ++per_target[t.target];
      }
  return per_target;
}

// The chessboard layouts near the declared one that the images tried show.
std::string ChessboardsSeen(const std::vector<cv::Mat>& tried, const TargetGeometry& g) {
  std::map<std::pair<int, int>, int> layouts;
  for (const cv::Mat& grey : tried)
    for (const auto& l : ChessboardLayoutsFound(grey, g)) ++layouts[l];
  std::string seen;
  for (const auto& [l, n] : layouts)
    seen += (seen.empty() ? "" : "; ") + std::string("cols: ") + std::to_string(l.first) +
            ", rows: " + std::to_string(l.second) + " (inner corners) in " + std::to_string(n) + " of " +
            std::to_string(tried.size()) + " images tried";
  if (seen.empty())
    return "no chessboard within 2 corners of " + std::to_string(g.cols) + " x " + std::to_string(g.rows) +
           " (inner corners, either way round)";
  return "chessboards of " + seen;
}

// The markers of every dictionary the images tried show: the dictionaries that see the most markers first;
// within a family (4X4_50, 4X4_100, ...) the smallest.
std::string MarkersSeen(const std::vector<cv::Mat>& tried) {
  std::map<std::string, std::set<int>> markers;
  std::map<std::string, int> marker_images;
  for (const cv::Mat& grey : tried)
    for (const auto& [dict, found] : MarkersOfEveryDictionary(grey)) {
      for (const auto& [id, centre] : found) markers[dict].insert(id);
      ++marker_images[dict];
    }
  std::vector<std::pair<std::string, std::set<int>>> by_count(markers.begin(), markers.end());
  std::stable_sort(by_count.begin(), by_count.end(),
                   [](const auto& a, const auto& b) { return a.second.size() > b.second.size(); });
  std::string seen;
  for (size_t i = 0; i < by_count.size() && i < 3; ++i) {
    std::string ids;
    int shown = 0;
    for (int id : by_count[i].second)
      if (shown++ < 12) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    if (by_count[i].second.size() > 12) ids += ", ...";
    seen += (seen.empty() ? "" : "; ") + by_count[i].first + " markers with ids " + ids + " (in " +
            std::to_string(marker_images[by_count[i].first]) + " of " + std::to_string(tried.size()) +
            " images tried)";
  }
  return seen.empty() ? "no ArUco or AprilTag marker of any predefined dictionary" : seen;
}

// A configured target found in no image: what the images show (the markers of every dictionary, the
// chessboard layouts near the declared one), from a few images spread over the dataset.
std::string MissingTarget(const std::string& dir,
                          const Target& target,
                          const std::vector<ImageEntry>& images) {
  const TargetGeometry& g = target.geometry;
  const size_t tries = std::min<size_t>(4, images.size());
  std::vector<cv::Mat> tried;
  for (size_t k = 0; k < tries; ++k) {
    std::string why;
    const cv::Mat grey = ReadImage(images[k * images.size() / tries].path, /*colour=*/false, &why);
    if (!grey.empty()) tried.push_back(grey);
  }
  std::string seen = "(no search for other layouts of this target kind)";
  if (g.kind == TargetKind::kChessboard)
    seen = ChessboardsSeen(tried, g);
  else if (g.kind == TargetKind::kMarker || g.kind == TargetKind::kArucoGrid ||
           g.kind == TargetKind::kCharuco)
    seen = MarkersSeen(tried);
  return dir + "/cell.yaml: targets[" + target.name + "]: found in none of the " +
         std::to_string(images.size()) + " images (declared: " + TargetKindName(g.kind) +
         (g.dictionary.empty() ? "" : ", dictionary " + g.dictionary) +
         (g.kind == TargetKind::kMarker ? ", id " + std::to_string(g.marker_id) : "") +
         "); the images show: " + seen;
}

void ThrowIfAny(std::vector<std::string> errors) {
  if (errors.empty()) return;
  errors.push_back(kNothingWritten);
  throw InputErrors(errors);
}

}  // namespace

DatasetDetection DetectDataset(const std::string& dir, const DatasetDetectionOptions& opt) {
  DatasetDetection r;
  r.dataset = ReadDataset(dir, /*with_observations=*/false);
  Dataset& d = r.dataset;
  r.images = ReadImageManifest(dir, d);
  // Nothing to detect is no reason to replace the observations a dataset has.
  if (r.images.empty())
    throw InputError(dir + "/cell.yaml", 0, "images",
                     "the image manifest names no image: nothing to detect (observations.csv left as it is)");
  std::vector<std::string> errors;
  r.found = DetectImages(d, r.images, opt, &errors);
  std::vector<std::string> bad = ImageProblems(d, r.images, r.found, errors);
  for (const std::string& s : SwappedLayoutProblems(dir, d, r.found)) bad.push_back(s);
  ThrowIfAny(bad);
  r.points_per_target = CollectObservations(r.images, r.found, &d);
  for (size_t t = 0; t < d.cell.targets.size(); ++t)
    if (r.points_per_target[t] == 0) r.missing.push_back(MissingTarget(dir, d.cell.targets[t], r.images));
  // Nothing found at all: the declaration is wrong, and observations of nothing would only mislead. Some
  // targets found: the others may simply be out of view (a warning each).
  if (d.observations.empty()) ThrowIfAny(r.missing);
  // Chessboards are numbered from either end by the detector: make every view agree with the others.
  r.renumbered_chessboard_views = HarmonizeChessboardOrder(&d);
  for (const ImageDetections& f : r.found) {
    r.unconfigured_markers += f.unconfigured_markers;
    for (const auto& [dict, id] : f.unconfigured_ids) ++r.unconfigured_ids[dict][id];
    r.duplicated_markers += f.duplicated_markers;
    for (const auto& [dict, id] : f.duplicated_ids) ++r.duplicated_ids[dict][id];
  }
  return r;
}

std::vector<std::string> WriteAnnotatedImages(const DatasetDetection& r, const std::string& out_dir) {
  std::vector<std::string> target_names, failed;
  for (const Target& t : r.dataset.cell.targets) target_names.push_back(t.name);
  for (size_t i = 0; i < r.images.size(); ++i) {
    const ImageEntry& image = r.images[i];
    const auto [file, frame] = SplitFrameRef(image.path);
    const std::string name = std::filesystem::path(file).stem().string() +
                             (frame >= 0 ? "_frame" + std::to_string(frame) : std::string()) + "_" +
                             r.dataset.cell.cameras[image.camera].name + "_" +
                             std::to_string(r.dataset.snapshots[image.snapshot].id) + ".png";
    std::string why;
    if (!WriteAnnotatedImage(ReadImage(image.path, /*colour=*/true, &why), target_names, r.found[i],
                             (std::filesystem::path(out_dir) / name).string()))
      failed.push_back(image.path);
  }
  return failed;
}

}  // namespace cellcal
