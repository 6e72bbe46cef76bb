// Implementation of the target specs and image listings (see target_spec.h).
#include "io/target_spec.h"

#include <glob.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "io/image_source.h"
#include "io/text_format.h"
#include "problems/errors.h"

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

}  // namespace

TargetGeometry ParseTargetSpec(const std::string& spec, const std::string& flag) {
  const auto p = Split(spec, ':');
  auto fail = [&](const std::string& why) {
    throw InputError(
        flag + "=" + spec + ": " + why +
        " (expected chessboard:COLSxROWS:SQUARE_M, "
        "charuco:SQUARES_XxSQUARES_Y:SQUARE_M:MARKER_M:DICTIONARY, circle_grid:COLSxROWS:SPACING_M "
        "or asymmetric_circle_grid:COLSxROWS:SPACING_M)");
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
  } else if (p[0] == "circle_grid" || p[0] == "asymmetric_circle_grid") {
    // As in cell.yaml: COLSxROWS centres and their spacing (the asymmetric grid's, OpenCV's convention).
    g.kind = p[0] == "circle_grid" ? TargetKind::kCircleGrid : TargetKind::kAsymmetricCircleGrid;
    const bool origin = g.kind == TargetKind::kCircleGrid && p.size() == 4 && p[3] == "origin";
    if (p.size() != 3 && !origin)
      fail("a circle grid has 3 fields (a symmetric one may end in :origin, for a larger dot at point 0)");
    if (!ParseSize(p[1], &g.cols, &g.rows)) fail("'" + p[1] + "' is not COLSxROWS circle centres");
    g.square_m = length(p[2]);
    g.origin_dot = origin;
    if (origin && g.cols == g.rows)
      fail("an origin dot resolves a half turn only: give a grid with cols != rows");
  } else {
    fail("unknown target kind '" + p[0] + "'");
  }
  return g;
}

std::vector<std::string> ListImages(const std::string& arg, const std::string& flag, int frame_step) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  auto usable = [](const fs::path& p) { return IsImageFile(p.string()) || IsVideoFile(p.string()); };
  if (fs::is_directory(arg)) {
    for (const auto& e : fs::directory_iterator(arg))
      if (e.is_regular_file() && usable(e.path())) files.push_back(e.path().string());
  } else {
    glob_t g;
    if (::glob(arg.c_str(), 0, nullptr, &g) == 0)
      for (size_t i = 0; i < g.gl_pathc; ++i)
        if (usable(g.gl_pathv[i])) files.push_back(g.gl_pathv[i]);
    ::globfree(&g);
  }
  std::sort(files.begin(), files.end(), NaturalLess);
  if (files.empty())
    throw InputError(
        flag + "=" + arg +
        ": no image files (.png, .jpg, .jpeg, .bmp, .tif) or videos (.mp4, .avi, .mov, .mkv) found "
        "there");
  std::vector<std::string> out;
  for (const std::string& f : files) {
    if (!IsVideoFile(f)) {
      out.push_back(f);
      continue;
    }
    const std::vector<std::string> frames = VideoFrameRefs(f, frame_step);
    out.insert(out.end(), frames.begin(), frames.end());
  }
  return out;
}

}  // namespace cellcal
