// Point layouts of every target kind, following OpenCV 4.6:
//  - marker: corners (-s/2, s/2), (s/2, s/2), (s/2, -s/2), (-s/2, -s/2), z out of the printed face
//    (cv::aruco::estimatePoseSingleMarkers); point ids 0..3.
//  - aruco grid: cv::aruco::GridBoard::create of 4.6: origin at the top-left corner, x right, y down, marker
//    (x, y) with top-left corner (x pitch, y pitch); point id = 4 * marker index + corner; seen from -z.
//  - chessboard: inner corner (c, r) at (c * square, r * square, 0), id r * cols + c
//  (cv::findChessboardCorners
//    order); seen from -z, as OpenCV's board frames (z points away from a camera looking at the board).
//  - charuco: cv::aruco::CharucoBoard::create chessboardCorners, corner (x, y) at ((x+1) sq, (y+1) sq, 0), id
//    y * (squares_x - 1) + x; like the grid, y runs down the printed board and it is seen from -z.
//  - circle grids: symmetric (c s, r s, 0), asymmetric ((2c + r % 2) s, r s, 0), id r * cols + c; seen from
//  -z.
#include "problems/targets.h"

#include <map>

namespace cellcal {

const char* TargetKindName(TargetKind kind) {
  switch (kind) {
    case TargetKind::kMarker:
      return "marker";
    case TargetKind::kArucoGrid:
      return "aruco_grid";
    case TargetKind::kChessboard:
      return "chessboard";
    case TargetKind::kCharuco:
      return "charuco";
    case TargetKind::kCircleGrid:
      return "circle_grid";
    case TargetKind::kAsymmetricCircleGrid:
      return "asymmetric_circle_grid";
    case TargetKind::kPoints:
      return "points";
  }
  return "?";
}

std::optional<TargetKind> TargetKindFromName(const std::string& name) {
  for (TargetKind k :
       {TargetKind::kMarker, TargetKind::kArucoGrid, TargetKind::kChessboard, TargetKind::kCharuco,
        TargetKind::kCircleGrid, TargetKind::kAsymmetricCircleGrid, TargetKind::kPoints})
    if (name == TargetKindName(k)) return k;
  return std::nullopt;
}

namespace {
const std::vector<std::pair<std::string, int>>& DictionaryTable() {
  static const std::vector<std::pair<std::string, int>> table = {
      {"DICT_4X4_50", 50},        {"DICT_4X4_100", 100},         {"DICT_4X4_250", 250},
      {"DICT_4X4_1000", 1000},    {"DICT_5X5_50", 50},           {"DICT_5X5_100", 100},
      {"DICT_5X5_250", 250},      {"DICT_5X5_1000", 1000},       {"DICT_6X6_50", 50},
      {"DICT_6X6_100", 100},      {"DICT_6X6_250", 250},         {"DICT_6X6_1000", 1000},
      {"DICT_7X7_50", 50},        {"DICT_7X7_100", 100},         {"DICT_7X7_250", 250},
      {"DICT_7X7_1000", 1000},    {"DICT_ARUCO_ORIGINAL", 1024}, {"DICT_APRILTAG_16h5", 30},
      {"DICT_APRILTAG_25h9", 35}, {"DICT_APRILTAG_36h10", 2320}, {"DICT_APRILTAG_36h11", 587},
  };
  return table;
}
}  // namespace

int DictionaryIndex(const std::string& name) {
  const auto& table = DictionaryTable();
  for (size_t i = 0; i < table.size(); ++i)
    if (table[i].first == name) return static_cast<int>(i);
  return -1;
}

std::optional<int> DictionarySize(const std::string& name) {
  for (const auto& [n, size] : DictionaryTable())
    if (n == name) return size;
  return std::nullopt;
}

const std::vector<std::string>& DictionaryNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& e : DictionaryTable()) v.push_back(e.first);
    return v;
  }();
  return names;
}

namespace {
// Corners in OpenCV's order (top-left, top-right, bottom-right, bottom-left as printed); `down` is the
// direction of the printed marker's bottom in the target frame (-y for a single marker, +y on boards).
void AddMarkerCorners(
    const Eigen::Vector3d& top_left, double side, double down, int first_id, std::vector<TargetPoint>* out) {
  const Eigen::Vector3d offsets[4] = {{0, 0, 0}, {side, 0, 0}, {side, down * side, 0}, {0, down * side, 0}};
  for (int c = 0; c < 4; ++c) out->push_back({first_id + c, top_left + offsets[c]});
}
}  // namespace

std::vector<TargetPoint> TargetGeometry::Points() const {
  std::vector<TargetPoint> out;
  switch (kind) {
    case TargetKind::kMarker:
      AddMarkerCorners(Eigen::Vector3d(-marker_side_m / 2, marker_side_m / 2, 0), marker_side_m, -1.0, 0,
                       &out);
      break;
    case TargetKind::kArucoGrid: {
      const double pitch = marker_side_m + separation_m;
      for (int y = 0; y < rows; ++y)
        for (int x = 0; x < cols; ++x)
          AddMarkerCorners(Eigen::Vector3d(x * pitch, y * pitch, 0), marker_side_m, 1.0, 4 * (y * cols + x),
                           &out);
      break;
    }
    case TargetKind::kChessboard:
    case TargetKind::kCircleGrid:
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
          out.push_back({r * cols + c, Eigen::Vector3d(c * square_m, r * square_m, 0)});
      break;
    case TargetKind::kAsymmetricCircleGrid:
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
          out.push_back({r * cols + c, Eigen::Vector3d((2 * c + r % 2) * square_m, r * square_m, 0)});
      break;
    case TargetKind::kCharuco:
      for (int y = 0; y < rows - 1; ++y)
        for (int x = 0; x < cols - 1; ++x)
          out.push_back({y * (cols - 1) + x, Eigen::Vector3d((x + 1) * square_m, (y + 1) * square_m, 0)});
      break;
    case TargetKind::kPoints: {
      std::map<int, Eigen::Vector3d> sorted;
      for (const auto& p : points) sorted[p.id] = p.position_m;
      for (const auto& [id, pos] : sorted) out.push_back({id, pos});
      break;
    }
  }
  return out;
}

int TargetGeometry::NumPoints() const {
  switch (kind) {
    case TargetKind::kMarker:
      return 4;
    case TargetKind::kArucoGrid:
      return 4 * cols * rows;
    case TargetKind::kChessboard:
    case TargetKind::kCircleGrid:
    case TargetKind::kAsymmetricCircleGrid:
      return cols * rows;
    case TargetKind::kCharuco:
      return (cols - 1) * (rows - 1);
    case TargetKind::kPoints:
      return static_cast<int>(points.size());
  }
  return 0;
}

std::vector<int> TargetGeometry::MarkerIds() const {
  std::vector<int> ids;
  switch (kind) {
    case TargetKind::kMarker:
      ids.push_back(marker_id);
      break;
    case TargetKind::kArucoGrid:
      for (int i = 0; i < cols * rows; ++i) ids.push_back(marker_id + i);
      break;
    case TargetKind::kCharuco:
      // OpenCV puts a marker in every white square: half of them, rounded down.
      for (int i = 0; i < (cols * rows) / 2; ++i) ids.push_back(marker_id + i);
      break;
    default:
      break;
  }
  return ids;
}

std::optional<Eigen::Vector3d> TargetGeometry::FrontNormal() const {
  switch (kind) {
    case TargetKind::kMarker:
      return Eigen::Vector3d::UnitZ();
    case TargetKind::kArucoGrid:
    case TargetKind::kCharuco:
    case TargetKind::kChessboard:
    case TargetKind::kCircleGrid:
    case TargetKind::kAsymmetricCircleGrid:
      return Eigen::Vector3d(-Eigen::Vector3d::UnitZ());
    case TargetKind::kPoints:
      return std::nullopt;
  }
  return std::nullopt;
}

bool TargetGeometry::DetectedWhole() const {
  return kind == TargetKind::kMarker || kind == TargetKind::kChessboard || kind == TargetKind::kCircleGrid ||
         kind == TargetKind::kAsymmetricCircleGrid;
}

}  // namespace cellcal
