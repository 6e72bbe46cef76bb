// Implementation of target detection and target specs (see detection.h).
#include "io/detection.h"

#include <glob.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <tuple>

#include "io/errors.h"
#include "io/text_format.h"

namespace cellcal {
namespace {

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t p = s.find(sep, start);
    out.push_back(s.substr(start, p == std::string::npos ? std::string::npos : p - start));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  return out;
}

bool ParseSize(const std::string& s, int* a, int* b) {
  const auto parts = Split(s, 'x');
  if (parts.size() != 2) return false;
  const auto x = ParseInt(parts[0]), y = ParseInt(parts[1]);
  if (!x || !y || *x < 2 || *y < 2 || *x > 1000 || *y > 1000) return false;
  *a = static_cast<int>(*x), *b = static_cast<int>(*y);
  return true;
}

std::vector<cv::Point2f> FindChessboard(const cv::Mat& image, const TargetGeometry& target) {
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(image, cv::Size(target.cols, target.rows), corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return {};
  double spacing = 1e9;
  for (int r = 0; r < target.rows; ++r)
    for (int c = 0; c + 1 < target.cols; ++c)
      spacing = std::min(spacing,
                         (double)cv::norm(corners[r * target.cols + c] - corners[r * target.cols + c + 1]));
  const int half = spacing >= 12 ? 11 : std::max(2, static_cast<int>(spacing / 2) - 1);
  cv::cornerSubPix(image, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-4));
  // A chessboard is symmetric under a half turn: take the order whose first row runs left to right in the
  // image, so that the same board gets the same corner ids in every view (views rolled by more than 90
  // degrees excepted).
  if (corners[target.cols - 1].x < corners[0].x) std::reverse(corners.begin(), corners.end());
  return corners;
}

}  // namespace

TargetGeometry ParseTargetSpec(const std::string& spec, const std::string& flag) {
  const auto p = Split(spec, ':');
  auto fail = [&](const std::string& why) {
    throw InputError(flag + "=" + spec + ": " + why +
                     " (expected chessboard:COLSxROWS:SQUARE_M or "
                     "charuco:SQUARES_XxSQUARES_Y:SQUARE_M:MARKER_M:DICTIONARY)");
  };
  TargetGeometry g;
  if (p.empty()) fail("empty");
  auto length = [&](const std::string& s) {
    const auto v = ParseDouble(s);
    if (!v || !(*v > 0) || !std::isfinite(*v)) fail("'" + s + "' is not a positive length in metres");
    return *v;
  };
  if (p[0] == "chessboard") {
    if (p.size() != 3) fail("a chessboard has 3 fields");
    g.kind = TargetKind::kChessboard;
    if (!ParseSize(p[1], &g.cols, &g.rows)) fail("'" + p[1] + "' is not COLSxROWS inner corners");
    g.square_m = length(p[2]);
  } else if (p[0] == "charuco") {
    if (p.size() != 5) fail("a ChArUco board has 5 fields");
    g.kind = TargetKind::kCharuco;
    if (!ParseSize(p[1], &g.cols, &g.rows)) fail("'" + p[1] + "' is not SQUARES_XxSQUARES_Y");
    g.square_m = length(p[2]);
    g.marker_side_m = length(p[3]);
    if (g.marker_side_m >= g.square_m) fail("the marker must be smaller than the square");
    g.dictionary = p[4];
    if (!DictionarySize(g.dictionary)) fail("unknown dictionary '" + g.dictionary + "'");
    if (static_cast<int>(g.MarkerIds().size()) > *DictionarySize(g.dictionary))
      fail("the board needs more markers than " + g.dictionary + " has");
  } else {
    fail("unknown target kind '" + p[0] + "'");
  }
  return g;
}

std::vector<std::string> ListImages(const std::string& arg, const std::string& flag) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  auto is_image = [](const fs::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(), ::tolower);
    return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".tif" || e == ".tiff";
  };
  if (fs::is_directory(arg)) {
    for (const auto& e : fs::directory_iterator(arg))
      if (e.is_regular_file() && is_image(e.path())) out.push_back(e.path().string());
  } else {
    glob_t g;
    if (::glob(arg.c_str(), 0, nullptr, &g) == 0)
      for (size_t i = 0; i < g.gl_pathc; ++i)
        if (is_image(g.gl_pathv[i])) out.push_back(g.gl_pathv[i]);
    ::globfree(&g);
  }
  std::sort(out.begin(), out.end());
  if (out.empty())
    throw InputError(flag + "=" + arg + ": no image files (.png, .jpg, .jpeg, .bmp, .tif) found there");
  return out;
}

std::optional<Detection> DetectTarget(
    const std::string& path, const TargetGeometry& target, int* width, int* height, std::string* error) {
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    *error = "unreadable image: " + std::string(e.msg);
    return std::nullopt;
  }
  if (image.empty()) {
    *error = "unreadable image (not an image file, or corrupt)";
    return std::nullopt;
  }
  *width = image.cols, *height = image.rows;
  Detection d;
  if (target.kind == TargetKind::kChessboard) {
    const std::vector<cv::Point2f> corners = FindChessboard(image, target);
    if (corners.empty()) {
      *error = "chessboard not found";
      return std::nullopt;
    }
    for (size_t i = 0; i < corners.size(); ++i)
      d.ids.push_back(static_cast<int>(i)), d.pixels.emplace_back(corners[i].x, corners[i].y);
    return d;
  }
  if (target.kind == TargetKind::kCharuco) {
    auto dict = cv::aruco::getPredefinedDictionary(DictionaryIndex(target.dictionary));
    auto board =
        cv::aruco::CharucoBoard::create(target.cols, target.rows, static_cast<float>(target.square_m),
                                        static_cast<float>(target.marker_side_m), dict);
    std::vector<std::vector<cv::Point2f>> marker_corners;
    std::vector<int> marker_ids;
    cv::aruco::detectMarkers(image, dict, marker_corners, marker_ids,
                             cv::aruco::DetectorParameters::create());
    if (marker_ids.empty()) {
      *error = "no ChArUco marker found";
      return std::nullopt;
    }
    std::vector<cv::Point2f> corners;
    std::vector<int> ids;
    cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, image, board, corners, ids);
    if (ids.size() < 6) {
      *error = "fewer than 6 ChArUco corners found";
      return std::nullopt;
    }
    for (size_t i = 0; i < ids.size(); ++i)
      d.ids.push_back(ids[i]), d.pixels.emplace_back(corners[i].x, corners[i].y);
    return d;
  }
  *error = std::string("detection of ") + TargetKindName(target.kind) + " targets is not supported here";
  return std::nullopt;
}

bool DetectInImage(const std::string& path,
                   const Cell& cell,
                   int snapshot,
                   int camera,
                   ImageDetections* out,
                   std::string* error) {
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    *error = "unreadable image: " + std::string(e.msg);
    return false;
  }
  if (image.empty()) {
    *error = "unreadable image (not an image file, or corrupt)";
    return false;
  }
  out->width = image.cols, out->height = image.rows;
  auto add = [&](int target, int point, const cv::Point2f& p) {
    out->observations.push_back(
        {snapshot, camera, target, point, static_cast<double>(p.x), static_cast<double>(p.y)});
  };
  // Markers, once per dictionary.
  std::set<std::string> dictionaries;
  for (const Target& t : cell.targets)
    if (!t.geometry.dictionary.empty()) dictionaries.insert(t.geometry.dictionary);
  for (const std::string& dict_name : dictionaries) {
    auto dict = cv::aruco::getPredefinedDictionary(DictionaryIndex(dict_name));
    auto params = cv::aruco::DetectorParameters::create();
    params->cornerRefinementMethod =
        cv::aruco::CORNER_REFINE_NONE;    // refined below, with a window per marker
    params->detectInvertedMarker = true;  // white-on-black prints too
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(image, dict, corners, ids, params);
    for (auto& c : corners) {
      // OpenCV 4.6's SUBPIX window is fixed in pixels and spills past a bit cell on small markers: scale it.
      const double side = 0.25 * (cv::norm(c[0] - c[1]) + cv::norm(c[1] - c[2]) + cv::norm(c[2] - c[3]) +
                                  cv::norm(c[3] - c[0]));
      const int half = std::max(1, std::min(5, static_cast<int>(side / 16)));
      cv::cornerSubPix(image, c, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
    }
    // The same id twice in one image cannot be told apart: drop it (counted as unconfigured).
    std::map<int, int> id_count;
    for (int id : ids) ++id_count[id];
    std::vector<bool> used(ids.size(), false);
    for (size_t ti = 0; ti < cell.targets.size(); ++ti) {
      const TargetGeometry& g = cell.targets[ti].geometry;
      if (g.dictionary != dict_name) continue;
      const int t = static_cast<int>(ti);
      if (g.kind == TargetKind::kMarker || g.kind == TargetKind::kArucoGrid) {
        const int n = g.kind == TargetKind::kMarker ? 1 : g.cols * g.rows;
        for (size_t i = 0; i < ids.size(); ++i) {
          const int m = ids[i] - g.marker_id;
          if (m < 0 || m >= n || id_count[ids[i]] > 1) continue;
          used[i] = true;
          for (int c = 0; c < 4; ++c) add(t, 4 * m + c, corners[i][c]);
        }
      } else if (g.kind == TargetKind::kCharuco) {
        std::vector<std::vector<cv::Point2f>> mine;
        std::vector<int> mine_ids;
        const int n = static_cast<int>(g.MarkerIds().size());
        for (size_t i = 0; i < ids.size(); ++i) {
          const int m = ids[i] - g.marker_id;
          if (m < 0 || m >= n || id_count[ids[i]] > 1) continue;
          used[i] = true;
          mine.push_back(corners[i]), mine_ids.push_back(m);
        }
        if (mine.empty()) continue;
        auto board = cv::aruco::CharucoBoard::create(g.cols, g.rows, static_cast<float>(g.square_m),
                                                     static_cast<float>(g.marker_side_m), dict);
        std::vector<cv::Point2f> cc;
        std::vector<int> cids;
        cv::aruco::interpolateCornersCharuco(mine, mine_ids, image, board, cc, cids);
        if (cids.size() < 6) continue;
        std::vector<std::pair<int, cv::Point2f>> sorted;
        for (size_t i = 0; i < cids.size(); ++i) sorted.emplace_back(cids[i], cc[i]);
        std::sort(sorted.begin(), sorted.end(),
                  [](const auto& a, const auto& b) { return a.first < b.first; });
        for (const auto& [id, p] : sorted) add(t, id, p);
      }
    }
    for (bool u : used) out->unconfigured_markers += !u;
  }
  for (size_t ti = 0; ti < cell.targets.size(); ++ti) {
    const TargetGeometry& g = cell.targets[ti].geometry;
    const int t = static_cast<int>(ti);
    if (g.kind == TargetKind::kChessboard) {
      const auto c = FindChessboard(image, g);
      for (size_t i = 0; i < c.size(); ++i) add(t, static_cast<int>(i), c[i]);
    } else if (g.kind == TargetKind::kCircleGrid || g.kind == TargetKind::kAsymmetricCircleGrid) {
      std::vector<cv::Point2f> c;
      if (cv::findCirclesGrid(
              image, cv::Size(g.cols, g.rows), c,
              g.kind == TargetKind::kCircleGrid ? cv::CALIB_CB_SYMMETRIC_GRID : cv::CALIB_CB_ASYMMETRIC_GRID))
        for (size_t i = 0; i < c.size(); ++i) add(t, static_cast<int>(i), c[i]);
    }
  }
  std::sort(out->observations.begin(), out->observations.end(),
            [](const Observation& a, const Observation& b) {
              return std::tie(a.target, a.point) < std::tie(b.target, b.point);
            });
  return true;
}

bool WriteAnnotatedImage(const std::string& image_path,
                         const Cell& cell,
                         const std::vector<Observation>& obs,
                         const std::string& out_path) {
  cv::Mat image = cv::imread(image_path, cv::IMREAD_COLOR);
  if (image.empty()) return false;
  for (const Observation& o : obs) {
    const int t = o.target;
    const cv::Scalar colour((t * 97) % 256, (t * 57 + 128) % 256, (t * 31 + 64) % 256);
    const cv::Point p(static_cast<int>(std::lround(o.u_px)), static_cast<int>(std::lround(o.v_px)));
    cv::drawMarker(image, p, colour, cv::MARKER_CROSS, 8, 1);
    cv::putText(image, cell.targets[t].name + ":" + std::to_string(o.point), p + cv::Point(3, -3),
                cv::FONT_HERSHEY_PLAIN, 0.7, colour);
  }
  return cv::imwrite(out_path, image);
}

}  // namespace cellcal
