// Finding targets in images, one path for every command (detect, intrinsics): ArUco / AprilTag markers of
// every dictionary the targets use, found once per dictionary with white-on-black prints too, corners refined
// with a window scaled to each marker; marker grids take their markers' corners, ChArUco boards interpolate
// theirs from their own markers; chessboards (corners refined with a window scaled to the square, numbered
// from the end whose outer square is black when the board's colours allow) and circle grids are found whole.
// OpenCV 4.6 contrib API.
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "problems/camera_model.h"
#include "problems/targets.h"

namespace cv {
class Mat;
}

namespace cellcal {

// The points of one target found in an image, ids ascending.
struct TargetDetection {
  int target = 0;  // index into the targets searched for
  std::vector<int> ids;
  std::vector<Eigen::Vector2d> pixels_px;
};

// How well the markers found on a board with marker ids (ChArUco, marker grid) fit its declared layout and
// the layout with its two axes swapped: RMS (px) of a homography from the board plane to the marker corners.
struct LayoutEvidence {
  int target = 0;
  int markers = 0;  // markers found (summed over the images for SwappedBoardLayouts)
  int images = 1;
  double declared_px = 0, swapped_px = 0;
};

// While one lives, OpenCV's own threads are off: callers that search many images on threads of their own
// use it. OpenCV's pool, nested in them, split some sums over as many stripes as it had free threads (the
// last digits of the corners moved from run to run), and ThreadSanitizer cannot see its (uninstrumented
// TBB) synchronisation.
class OpenCvThreadsOff {
 public:
  OpenCvThreadsOff();
  ~OpenCvThreadsOff();
  OpenCvThreadsOff(const OpenCvThreadsOff&) = delete;
  OpenCvThreadsOff& operator=(const OpenCvThreadsOff&) = delete;

 private:
  int threads_;
};

struct ImageDetections {
  std::vector<TargetDetection> targets;  // targets ascending; those not found are absent
  std::vector<LayoutEvidence> layouts;   // boards of cols != rows with at least 4 markers found
  int unconfigured_markers = 0;          // markers whose id no target carries
  std::vector<std::pair<std::string, int>> unconfigured_ids;  // their (dictionary, id)
  // Markers whose id is seen more than once in the image: which is the target's cannot be told, so every
  // copy is left out. Their (dictionary, id), once per image.
  int duplicated_markers = 0;
  std::vector<std::pair<std::string, int>> duplicated_ids;
  int width_px = 0, height_px = 0;
};

// Every target of `targets` found in an 8-bit grey image; the camera's intrinsics, when known, let marker
// corners be refined where the marker's sides are straight.
ImageDetections DetectTargets(const cv::Mat& grey,
                              const std::vector<TargetGeometry>& targets,
                              const CameraIntrinsics* intrinsics = nullptr);

// The same, false (with `error`) for an image the detectors cannot read (too small for their windows).
bool DetectInImage(const cv::Mat& grey,
                   const std::vector<TargetGeometry>& targets,
                   ImageDetections* out,
                   std::string* error,
                   const CameraIntrinsics* intrinsics = nullptr);

// The same for an image file; false (with `error`) for an unreadable image or one the detectors cannot read.
bool DetectInImageFile(const std::string& path,
                       const std::vector<TargetGeometry>& targets,
                       ImageDetections* out,
                       std::string* error,
                       const CameraIntrinsics* intrinsics = nullptr);

// The boards whose markers, over all the images, fit their swapped layout far better than the declared one
// (medians over the images; the same test as the solver's convention check): empty when every layout fits.
std::vector<LayoutEvidence> SwappedBoardLayouts(const std::vector<ImageDetections>& images);

// What an image shows when a configured target is found in none (for the message that says why), and what
// `init` starts a cell from: the markers of every predefined dictionary, by dictionary (dictionaries with
// none left out), each id with the centre of its first copy in the image (px).
std::map<std::string, std::map<int, Eigen::Vector2d>> MarkersOfEveryDictionary(const cv::Mat& grey);
// The largest chessboard layout (inner corners, cols x rows) within 2 of the declared one, its swap included,
// that OpenCV finds in the image; empty when none.
std::vector<std::pair<int, int>> ChessboardLayoutsFound(const cv::Mat& grey, const TargetGeometry& declared);
// The first of `layouts` (inner corners, cols x rows) whose chessboard OpenCV finds in the image (its fast
// check); none when none is. Largest first finds the board itself, not a smaller one inside it.
std::optional<std::pair<int, int>> FirstChessboardFound(const cv::Mat& grey,
                                                        const std::vector<std::pair<int, int>>& layouts);

// Writes a copy of the image with the detections drawn (a cross and "name:id" per point, one colour per
// target).
bool WriteAnnotatedImage(cv::Mat image,  // BGR
                         const std::vector<std::string>& target_names,
                         const ImageDetections& detections,
                         const std::string& out_path);

}  // namespace cellcal
