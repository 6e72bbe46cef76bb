// Target geometry: a target is a rigid set of 3-D points with ids in its own frame. This file says, for every
// target kind, where its points are and which side of it can be seen, using OpenCV's conventions for each
// kind (so that a pose estimated here and one estimated by OpenCV on the same target agree).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace cellcal {

enum class TargetKind {
  kMarker,                // one ArUco / AprilTag marker
  kArucoGrid,             // OpenCV aruco GridBoard: markers_x by markers_y markers
  kChessboard,            // inner corners cols x rows
  kCharuco,               // squares_x by squares_y squares, ArUco markers in the white squares
  kCircleGrid,            // symmetric circle grid, cols x rows centres
  kAsymmetricCircleGrid,  // OpenCV asymmetric grid, cols x rows centres
  kPoints,                // a generic list of id'd 3-D points (LEDs, spheres, surveyed points)
};

const char* TargetKindName(TargetKind kind);
std::optional<TargetKind> TargetKindFromName(const std::string& name);

struct TargetPoint {
  int id = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // in the target frame
};

// Size (number of codes) of an OpenCV predefined dictionary, e.g. "DICT_ARUCO_ORIGINAL" -> 1024; nullopt if
// unknown.
std::optional<int> DictionarySize(const std::string& name);
const std::vector<std::string>& DictionaryNames();
// Position of a known dictionary in OpenCV's PredefinedDictionaryType enum (DICT_4X4_50 = 0 ...), which the
// order of DictionaryNames() follows; -1 if unknown.
int DictionaryIndex(const std::string& name);

struct TargetGeometry {
  TargetKind kind = TargetKind::kMarker;
  std::string dictionary;    // marker, aruco grid, charuco
  int marker_id = 0;         // marker: its id; aruco grid and charuco: id of the first marker
  double marker_side_m = 0;  // marker, aruco grid, charuco (the marker inside a square)
  int cols = 0, rows = 0;    // chessboard and circle grids: points; aruco grid: markers; charuco: squares
  double square_m = 0;       // chessboard, charuco: square side; circle grids: centre spacing
  double separation_m = 0;   // aruco grid: gap between markers
  // Symmetric circle grid: the dot of point 0 is printed larger (1.5x the diameter), which tells the grid's
  // numbering apart from its half turn (a plain symmetric grid reads the same both ways).
  bool origin_dot = false;
  std::vector<TargetPoint> points;  // kPoints only

  // All points of the target, ids ascending.
  std::vector<TargetPoint> Points() const;
  // Marker ids the target carries (empty for chessboard, circle grids and points).
  std::vector<int> MarkerIds() const;
  // Normal of the visible face in the target frame; nullopt when visible from everywhere (kPoints).
  std::optional<Eigen::Vector3d> FrontNormal() const;
  // A marker, chessboard or circle grid is detected whole or not at all; ChArUco corners and points one by
  // one.
  bool DetectedWhole() const;
  int NumPoints() const;
};

}  // namespace cellcal
