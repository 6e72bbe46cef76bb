// Finding targets in images: chessboards (cv::findChessboardCorners, then cornerSubPix with a window scaled
// to the board's corner spacing) and ChArUco boards (cv::aruco marker detection and corner interpolation,
// OpenCV 4.6 contrib API); and the target specification strings of the command line.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "problems/cell.h"
#include "problems/targets.h"

namespace cellcal {

// "chessboard:COLSxROWS:SQUARE_M" (inner corners, square side in metres), e.g. chessboard:9x6:0.025;
// "charuco:SQUARES_XxSQUARES_Y:SQUARE_M:MARKER_M:DICTIONARY", e.g. charuco:5x7:0.04:0.02:DICT_6X6_250.
// Throws InputError naming `flag` on a malformed spec.
TargetGeometry ParseTargetSpec(const std::string& spec, const std::string& flag);

struct Detection {
  std::vector<int> ids;                 // point ids of the target (TargetGeometry::Points order)
  std::vector<Eigen::Vector2d> pixels;  // px
};

// Detects the target in an 8-bit image; nullopt when it is not found (a chessboard must be found whole, a
// ChArUco board with at least 6 corners).
std::optional<Detection> DetectTarget(
    const std::string& image_path, const TargetGeometry& target, int* width, int* height, std::string* error);

// Every configured target of `cell` found in one image, as observations of camera `camera` at snapshot index
// `snapshot`, ordered by target and point. ArUco / AprilTag markers of every dictionary the targets use are
// found once per dictionary (corners refined with a window scaled to the marker's size); marker grids take
// their markers' corners, ChArUco boards interpolate their corners; chessboards and circle grids are found
// whole. Marker ids no target carries are counted in `unconfigured`. Returns false (with `error`) for an
// unreadable image.
struct ImageDetections {
  std::vector<Observation> observations;
  int unconfigured_markers = 0;
  int width = 0, height = 0;
};
bool DetectInImage(const std::string& path,
                   const Cell& cell,
                   int snapshot,
                   int camera,
                   ImageDetections* out,
                   std::string* error);

// Writes a copy of the image with the detections drawn (a cross and the point id per point, one colour per
// target).
bool WriteAnnotatedImage(const std::string& image_path,
                         const Cell& cell,
                         const std::vector<Observation>& observations,
                         const std::string& out_path);

// Image files named by a directory (every .png/.jpg/.jpeg/.bmp/.tif/.tiff in it, sorted) or a glob pattern.
// Throws InputError naming `flag` when nothing matches.
std::vector<std::string> ListImages(const std::string& dir_or_glob, const std::string& flag);

}  // namespace cellcal
