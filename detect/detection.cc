// Implementation of target detection (see detection.h).
#include "detect/detection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>  // IMREAD_* flags only; files through image_codecs.h
#include <opencv2/imgproc.hpp>
#include <set>

#include "detect/marker_corners.h"
#include "problems/images/image_codecs.h"

namespace cellcal {

OpenCvThreadsOff::OpenCvThreadsOff() : threads_(cv::getNumThreads()) { cv::setNumThreads(0); }
OpenCvThreadsOff::~OpenCvThreadsOff() { cv::setNumThreads(threads_); }

namespace {

// Mean grey level in a square window around p; nullopt when the window leaves the image.
std::optional<double> MeanAround(const cv::Mat& image, const cv::Point2f& p, int half) {
  const int x = static_cast<int>(std::lround(p.x)), y = static_cast<int>(std::lround(p.y));
  if (x - half < 0 || y - half < 0 || x + half >= image.cols || y + half >= image.rows) return std::nullopt;
  return cv::mean(image(cv::Rect(x - half, y - half, 2 * half + 1, 2 * half + 1)))[0];
}

// A board with cols + rows odd is not symmetric under a half turn: the outer squares at its four corners are
// two black and two white, and the half turn swaps them. The target frame puts a black square outside corner
// 0 (docs/conventions.md; render draws it so). True when the detector's order must be reversed to get there;
// the order is kept when the colours cannot be told apart.
bool ReversedByColour(
    const cv::Mat& image, const std::vector<cv::Point2f>& c, int cols, int rows, double spacing) {
  auto at = [&](int r, int col) { return c[r * cols + col]; };
  // Each image corner of the board: its corner point, its inner diagonal neighbour, whether its outer square
  // is black in the target frame (the square outside corner (r, col) has the colour of square (r', col') with
  // r' = r ? r + 1 : 0 and col' = col ? col + 1 : 0, black where r' + col' is even).
  struct Corner {
    int r, col, inner_r, inner_col;
  };
  const Corner corners[4] = {{0, 0, 1, 1},
                             {0, cols - 1, 1, cols - 2},
                             {rows - 1, 0, rows - 2, 1},
                             {rows - 1, cols - 1, rows - 2, cols - 2}};
  const int half = std::max(1, static_cast<int>(spacing / 4));
  double dark = 0, light = 0;
  int n_dark = 0, n_light = 0;
  for (const Corner& k : corners) {
    const cv::Point2f p = at(k.r, k.col), q = at(k.inner_r, k.inner_col);
    const auto value = MeanAround(image, p + 0.5f * (p - q), half);
    if (!value) continue;
    const int outer_r = k.r ? k.r + 1 : 0, outer_col = k.col ? k.col + 1 : 0;
    if ((outer_r + outer_col) % 2 == 0)
      dark += *value, ++n_dark;
    else
      light += *value, ++n_light;
  }
  if (n_dark == 0 || n_light == 0) return false;
  const double contrast = light / n_light - dark / n_dark;  // positive when the order is right
  return contrast < -20.0;
}

std::vector<cv::Point2f> FindChessboard(const cv::Mat& image, const TargetGeometry& target) {
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(image, cv::Size(target.cols, target.rows), corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return {};
  double spacing = 1e9;
  for (int r = 0; r < target.rows; ++r)
    for (int c = 0; c + 1 < target.cols; ++c)
      spacing = std::min(spacing, static_cast<double>(cv::norm(corners[r * target.cols + c] -
                                                               corners[r * target.cols + c + 1])));
  const int half = spacing >= 12 ? 11 : std::max(2, static_cast<int>(spacing / 2) - 1);
  cv::cornerSubPix(image, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-4));
  if ((target.cols + target.rows) % 2 == 1) {
    if (ReversedByColour(image, corners, target.cols, target.rows, spacing))
      std::reverse(corners.begin(), corners.end());
    return corners;
  }
  // A symmetric board: take the order whose first row runs left to right in the image, so that views rolled
  // by less than 90 degrees agree (cellcal detect renumbers the others from the geometry).
  if (corners[target.cols - 1].x < corners[0].x) std::reverse(corners.begin(), corners.end());
  return corners;
}

// RMS (px) of the least-squares homography from the board plane to the corners of the markers found
// (`index`: each marker's place on the board).
double HomographyRms(const std::vector<std::vector<cv::Point2f>>& corners,
                     const std::vector<int>& index,
                     const cv::aruco::Board& board) {
  std::vector<cv::Point2f> plane, image;
  for (size_t i = 0; i < index.size(); ++i)
    for (int c = 0; c < 4; ++c) {
      const cv::Point3f& p = board.objPoints[index[i]][c];
      plane.emplace_back(p.x, p.y), image.push_back(corners[i][c]);
    }
  const cv::Mat h = cv::findHomography(plane, image, 0);
  if (h.empty()) return std::numeric_limits<double>::infinity();
  std::vector<cv::Point2f> mapped;
  cv::perspectiveTransform(plane, mapped, h);
  double sum = 0;
  for (size_t i = 0; i < image.size(); ++i)
    sum += cv::norm(mapped[i] - image[i]) * cv::norm(mapped[i] - image[i]);
  return std::sqrt(sum / (2.0 * image.size()));
}

// Board objects of OpenCV 4.6 for a grid or ChArUco geometry, with `cols` and `rows` as given.
cv::Ptr<cv::aruco::Board> BoardOf(const TargetGeometry& g,
                                  int cols,
                                  int rows,
                                  const cv::Ptr<cv::aruco::Dictionary>& dict) {
  if (g.kind == TargetKind::kCharuco)
    return cv::aruco::CharucoBoard::create(cols, rows, static_cast<float>(g.square_m),
                                           static_cast<float>(g.marker_side_m), dict);
  return cv::aruco::GridBoard::create(cols, rows, static_cast<float>(g.marker_side_m),
                                      static_cast<float>(g.separation_m), dict);
}

void Add(TargetDetection* d, int id, const cv::Point2f& p) {
  d->ids.push_back(id);
  d->pixels_px.emplace_back(p.x, p.y);
}

// Markers, marker grids and ChArUco boards of one dictionary.
// The markers of one dictionary in the image, white-on-black prints too, corners refined with a window scaled
// to each marker and then by the marker's edges.
void FindMarkers(const cv::Mat& image,
                 const CameraIntrinsics* intrinsics,
                 const cv::Ptr<cv::aruco::Dictionary>& dict,
                 std::vector<std::vector<cv::Point2f>>* corners,
                 std::vector<int>* ids) {
  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;  // refined below, with a window per marker
  cv::aruco::detectMarkers(image, dict, *corners, *ids, params);
  // White-on-black prints: the markers of the inverted image that the image itself did not show. (OpenCV's
  // own detectInvertedMarker reads the white squares around ChArUco markers as inverted copies of them, and
  // the duplicates cost 40 % of a board's corners.)
  std::vector<std::vector<cv::Point2f>> inverted_corners;
  std::vector<int> inverted_ids;
  cv::aruco::detectMarkers(255 - image, dict, inverted_corners, inverted_ids, params);
  const std::set<int> seen(ids->begin(), ids->end());
  for (size_t i = 0; i < inverted_ids.size(); ++i)
    if (!seen.count(inverted_ids[i]))
      ids->push_back(inverted_ids[i]), corners->push_back(inverted_corners[i]);
  for (std::vector<cv::Point2f>& c : *corners) {
    // OpenCV 4.6's SUBPIX window is fixed in pixels and spills past a bit cell on small markers: scale it.
    const double side = 0.25 * (cv::norm(c[0] - c[1]) + cv::norm(c[1] - c[2]) + cv::norm(c[2] - c[3]) +
                                cv::norm(c[3] - c[0]));
    const int half = std::max(1, std::min(5, static_cast<int>(side / 16)));
    cv::cornerSubPix(image, c, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
    // The gradient refiner pulls convex corners toward the dark side; the edges are not biased.
    RefineMarkerCornersByEdges(image, dict->markerSize + 2, intrinsics, &c);
  }
}

// A board's layout against its swap, from the markers alone (a swapped ChArUco layout spoils the
// interpolated corners, the markers keep their ids): none with fewer than 4 of its markers.
std::optional<LayoutEvidence> BoardLayoutEvidence(const TargetGeometry& g,
                                                  int target,
                                                  const std::vector<std::vector<cv::Point2f>>& corners,
                                                  const std::vector<int>& ids,
                                                  const std::map<int, int>& id_count,
                                                  const cv::Ptr<cv::aruco::Dictionary>& dict) {
  std::vector<std::vector<cv::Point2f>> mine;
  std::vector<int> index;
  const int n = static_cast<int>(g.MarkerIds().size());
  for (size_t i = 0; i < ids.size(); ++i) {
    const int m = ids[i] - g.marker_id;
    if (m >= 0 && m < n && id_count.at(ids[i]) == 1) mine.push_back(corners[i]), index.push_back(m);
  }
  if (mine.size() < 4) return std::nullopt;
  LayoutEvidence e;
  e.target = target;
  e.markers = static_cast<int>(mine.size());
  e.declared_px = HomographyRms(mine, index, *BoardOf(g, g.cols, g.rows, dict));
  e.swapped_px = HomographyRms(mine, index, *BoardOf(g, g.rows, g.cols, dict));
  return e;
}

// A ChArUco board's corners interpolated from its markers found once each (marking them used); none below 6.
void AddCharucoCorners(const cv::Mat& image,
                       const TargetGeometry& g,
                       const std::vector<std::vector<cv::Point2f>>& corners,
                       const std::vector<int>& ids,
                       const std::map<int, int>& id_count,
                       const cv::Ptr<cv::aruco::Dictionary>& dict,
                       std::vector<bool>* used,
                       TargetDetection* d) {
  std::vector<std::vector<cv::Point2f>> mine;
  std::vector<int> mine_ids;
  const int n = static_cast<int>(g.MarkerIds().size());
  for (size_t i = 0; i < ids.size(); ++i) {
    const int m = ids[i] - g.marker_id;
    if (m < 0 || m >= n || id_count.at(ids[i]) > 1) continue;
    (*used)[i] = true;
    mine.push_back(corners[i]), mine_ids.push_back(m);
  }
  if (mine.empty()) return;
  auto board = cv::aruco::CharucoBoard::create(g.cols, g.rows, static_cast<float>(g.square_m),
                                               static_cast<float>(g.marker_side_m), dict);
  std::vector<cv::Point2f> cc;
  std::vector<int> cids;
  cv::aruco::interpolateCornersCharuco(mine, mine_ids, image, board, cc, cids);
  if (cids.size() < 6) return;  // too few corners to interpolate a board pose
  std::vector<std::pair<int, cv::Point2f>> sorted;
  for (size_t i = 0; i < cids.size(); ++i) sorted.emplace_back(cids[i], cc[i]);
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [id, p] : sorted) Add(d, id, p);
}

void DetectDictionary(const cv::Mat& image,
                      const CameraIntrinsics* intrinsics,
                      const std::string& dict_name,
                      const std::vector<TargetGeometry>& targets,
                      std::map<int, TargetDetection>* found,
                      std::vector<LayoutEvidence>* layouts,
                      ImageDetections* out) {
  auto dict = cv::aruco::getPredefinedDictionary(DictionaryIndex(dict_name));
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  FindMarkers(image, intrinsics, dict, &corners, &ids);
  // The same id twice in one image cannot be told apart: drop every copy (counted as duplicated).
  std::map<int, int> id_count;
  for (int id : ids) ++id_count[id];
  std::vector<bool> used(ids.size(), false);
  for (size_t t = 0; t < targets.size(); ++t) {
    const TargetGeometry& g = targets[t];
    if (g.dictionary != dict_name) continue;
    TargetDetection d;
    d.target = static_cast<int>(t);
    if ((g.kind == TargetKind::kCharuco || g.kind == TargetKind::kArucoGrid) && g.cols != g.rows)
      if (const auto e = BoardLayoutEvidence(g, d.target, corners, ids, id_count, dict))
        layouts->push_back(*e);
    if (g.kind == TargetKind::kMarker || g.kind == TargetKind::kArucoGrid) {
      const int n = g.kind == TargetKind::kMarker ? 1 : g.cols * g.rows;
      std::vector<std::pair<int, size_t>> mine;  // marker index in the target -> detection
      for (size_t i = 0; i < ids.size(); ++i) {
        const int m = ids[i] - g.marker_id;
        if (m < 0 || m >= n || id_count[ids[i]] > 1) continue;
        used[i] = true;
        mine.emplace_back(m, i);
      }
      std::sort(mine.begin(), mine.end());
      for (const auto& [m, i] : mine)
        for (int c = 0; c < 4; ++c) Add(&d, 4 * m + c, corners[i][c]);
    } else if (g.kind == TargetKind::kCharuco) {
      AddCharucoCorners(image, g, corners, ids, id_count, dict, &used, &d);
    }
    if (!d.ids.empty()) (*found)[d.target] = d;
  }
  std::set<int> duplicates;
  for (size_t i = 0; i < used.size(); ++i) {
    if (used[i]) continue;
    if (id_count[ids[i]] > 1) {
      ++out->duplicated_markers;
      if (duplicates.insert(ids[i]).second) out->duplicated_ids.emplace_back(dict_name, ids[i]);
    } else {
      ++out->unconfigured_markers, out->unconfigured_ids.emplace_back(dict_name, ids[i]);
    }
  }
}

// The dark area (px) of the dot centred at `centre`: pixels darker than the midpoint of the window's
// extremes, in a window of 0.45 of the spacing of the grid's first two centres.
double DotArea(const cv::Mat& image, const cv::Point2f& centre, const std::vector<cv::Point2f>& grid) {
  const double spacing = cv::norm(grid[1] - grid[0]);
  const int r = std::max(2, static_cast<int>(0.45 * spacing));
  const cv::Rect window =
      cv::Rect(static_cast<int>(centre.x) - r, static_cast<int>(centre.y) - r, 2 * r + 1, 2 * r + 1) &
      cv::Rect(0, 0, image.cols, image.rows);
  if (window.area() == 0) return 0;
  const cv::Mat patch = image(window);
  double lo = 0, hi = 0;
  cv::minMaxLoc(patch, &lo, &hi);
  cv::Mat dark;
  cv::compare(patch, (lo + hi) / 2, dark, cv::CMP_LT);
  return cv::countNonZero(dark);
}

}  // namespace

ImageDetections DetectTargets(const cv::Mat& image,
                              const std::vector<TargetGeometry>& targets,
                              const CameraIntrinsics* intrinsics) {
  ImageDetections out;
  out.width_px = image.cols, out.height_px = image.rows;
  std::map<int, TargetDetection> found;
  std::set<std::string> dictionaries;
  for (const TargetGeometry& g : targets)
    if (!g.dictionary.empty()) dictionaries.insert(g.dictionary);
  for (const std::string& dict : dictionaries)
    DetectDictionary(image, intrinsics, dict, targets, &found, &out.layouts, &out);
  for (size_t t = 0; t < targets.size(); ++t) {
    const TargetGeometry& g = targets[t];
    std::vector<cv::Point2f> c;
    if (g.kind == TargetKind::kChessboard) {
      c = FindChessboard(image, g);
    } else if (g.kind == TargetKind::kCircleGrid || g.kind == TargetKind::kAsymmetricCircleGrid) {
      if (!cv::findCirclesGrid(
              image, cv::Size(g.cols, g.rows), c,
              g.kind == TargetKind::kCircleGrid ? cv::CALIB_CB_SYMMETRIC_GRID : cv::CALIB_CB_ASYMMETRIC_GRID))
        c.clear();
      // The larger dot is point 0: a grid found from its other end is renumbered.
      if (g.origin_dot && c.size() > 1 && DotArea(image, c.back(), c) > DotArea(image, c.front(), c))
        std::reverse(c.begin(), c.end());
    }
    if (c.empty()) continue;
    TargetDetection d;
    d.target = static_cast<int>(t);
    for (size_t i = 0; i < c.size(); ++i) Add(&d, static_cast<int>(i), c[i]);
    found[d.target] = d;
  }
  for (auto& [t, d] : found) out.targets.push_back(std::move(d));
  return out;
}

std::vector<LayoutEvidence> SwappedBoardLayouts(const std::vector<ImageDetections>& images) {
  std::map<int, std::pair<std::vector<double>, std::vector<double>>> per_target;
  std::map<int, int> markers;
  for (const ImageDetections& d : images)
    for (const LayoutEvidence& e : d.layouts) {
      per_target[e.target].first.push_back(e.declared_px);
      per_target[e.target].second.push_back(e.swapped_px);
      markers[e.target] += e.markers;
    }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::vector<LayoutEvidence> out;
  for (auto& [t, fits] : per_target) {
    LayoutEvidence e;
    e.target = t;
    e.markers = markers[t];
    e.images = static_cast<int>(fits.first.size());
    e.declared_px = median(fits.first), e.swapped_px = median(fits.second);
    // As the solver's convention check: a right layout fits within a few pixels, a swapped one is off by
    // squares.
    if (e.declared_px > 3.0 && e.swapped_px * 5.0 < e.declared_px) out.push_back(e);
  }
  return out;
}

bool DetectInImageFile(const std::string& path,
                       const std::vector<TargetGeometry>& targets,
                       ImageDetections* out,
                       std::string* error,
                       const CameraIntrinsics* intrinsics) {
  cv::Mat image;
  try {
    image = ReadImageFile(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    *error = "unreadable image: " + std::string(e.msg);
    return false;
  }
  if (image.empty()) {
    *error = "unreadable image (not an image file, or corrupt)";
    return false;
  }
  return DetectInImage(image, targets, out, error, intrinsics);
}

bool DetectInImage(const cv::Mat& image,
                   const std::vector<TargetGeometry>& targets,
                   ImageDetections* out,
                   std::string* error,
                   const CameraIntrinsics* intrinsics) {
  // Below this the detectors' windows do not fit (OpenCV asserts on them): no target can be found anyway.
  constexpr int kMinSidePx = 32;
  if (image.cols < kMinSidePx || image.rows < kMinSidePx) {
    *error = "the image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
             " px, too small to find a target in (at least " + std::to_string(kMinSidePx) + " px a side)";
    return false;
  }
  try {
    *out = DetectTargets(image, targets, intrinsics);
  } catch (const cv::Exception& e) {
    // OpenCV's detectors refuse some images (too small for their windows, for one).
    *error = "the detectors cannot read this " + std::to_string(image.cols) + "x" +
             std::to_string(image.rows) + " px image: " + e.msg;
    return false;
  }
  return true;
}

bool WriteAnnotatedImage(cv::Mat image,
                         const std::vector<std::string>& target_names,
                         const ImageDetections& detections,
                         const std::string& out_path) {
  if (image.empty()) return false;
  for (const TargetDetection& d : detections.targets) {
    const int t = d.target;
    const cv::Scalar colour((t * 97) % 256, (t * 57 + 128) % 256, (t * 31 + 64) % 256);
    for (size_t i = 0; i < d.ids.size(); ++i) {
      const cv::Point p(static_cast<int>(std::lround(d.pixels_px[i].x())),
                        static_cast<int>(std::lround(d.pixels_px[i].y())));
      cv::drawMarker(image, p, colour, cv::MARKER_CROSS, 8, 1);
      cv::putText(image, target_names[t] + ":" + std::to_string(d.ids[i]), p + cv::Point(3, -3),
                  cv::FONT_HERSHEY_PLAIN, 0.7, colour);
    }
  }
  try {
    return WriteImageFile(out_path, image);
  } catch (const cv::Exception&) {
    return false;
  }
}

std::map<std::string, std::map<int, Eigen::Vector2d>> MarkersOfEveryDictionary(const cv::Mat& grey) {
  std::map<std::string, std::map<int, Eigen::Vector2d>> out;
  auto params = cv::aruco::DetectorParameters::create();
  for (const std::string& name : DictionaryNames()) {
    const auto dict = cv::aruco::getPredefinedDictionary(DictionaryIndex(name));
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(grey, dict, corners, ids, params);
    for (size_t i = 0; i < ids.size(); ++i) {
      Eigen::Vector2d centre = Eigen::Vector2d::Zero();
      for (const cv::Point2f& p : corners[i]) centre += 0.25 * Eigen::Vector2d(p.x, p.y);
      out[name].emplace(ids[i], centre);
    }
  }
  return out;
}

std::vector<std::pair<int, int>> ChessboardLayoutsFound(const cv::Mat& grey, const TargetGeometry& declared) {
  // Largest first, and the first found only: a board also shows every smaller board inside it.
  std::set<std::pair<int, int>> tried;
  std::vector<std::pair<int, int>> candidates;
  for (const auto& [a, b] :
       {std::make_pair(declared.cols, declared.rows), std::make_pair(declared.rows, declared.cols)})
    for (int dc = -2; dc <= 2; ++dc)
      for (int dr = -2; dr <= 2; ++dr) {
        const int cols = a + dc, rows = b + dr;
        if (cols >= 3 && rows >= 3 && tried.insert({std::min(cols, rows), std::max(cols, rows)}).second)
          candidates.emplace_back(cols, rows);
      }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const auto& x, const auto& y) { return x.first * x.second > y.first * y.second; });
  if (const auto found = FirstChessboardFound(grey, candidates)) return {*found};
  return {};
}

std::optional<std::pair<int, int>> FirstChessboardFound(const cv::Mat& grey,
                                                        const std::vector<std::pair<int, int>>& layouts) {
  for (const auto& [cols, rows] : layouts) {
    std::vector<cv::Point2f> corners;
    if (cv::findChessboardCorners(
            grey, cv::Size(cols, rows), corners,
            cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK))
      return std::make_pair(cols, rows);
  }
  return std::nullopt;
}

}  // namespace cellcal
