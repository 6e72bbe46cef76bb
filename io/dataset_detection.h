// Detection over a whole dataset (`cellcal detect`): every configured target found in every image of the
// dataset's image manifest (in parallel), the images that cannot be used named, a board layout the markers
// contradict named with the fix, a target found nowhere explained by what the images show, chessboard
// views numbered alike, and the observations ordered as the observations file holds them. It reads images
// (io/) and finds targets in them (detect/): it lives in io/, which depends on detect/
// (docs/architecture.md).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "detect/detection.h"
#include "io/image_manifest.h"
#include "problems/cell.h"
#include "problems/parallel.h"

namespace cellcal {

struct DatasetDetectionOptions {
  int threads = 0;            // images detected in parallel (0 = every core)
  ProgressCallback progress;  // after each image
};

struct DatasetDetection {
  Dataset dataset;  // with the observations found, by snapshot and camera
  std::vector<ImageEntry> images;
  std::vector<ImageDetections> found;  // per image
  std::vector<int> points_per_target;
  // Targets found in no image while others were found, each with what the images show instead (warnings).
  std::vector<std::string> missing;
  int renumbered_chessboard_views = 0;  // numbered from the other end to agree with the rest
  int unconfigured_markers = 0;         // markers whose id no target carries
  std::map<std::string, std::map<int, int>> unconfigured_ids;  // dictionary -> id -> images
  int duplicated_markers = 0;  // markers whose id was seen more than once in their image (all left out)
  std::map<std::string, std::map<int, int>> duplicated_ids;  // dictionary -> id -> images
};

// Throws InputError(s), nothing found or written: no image in the manifest, an image that cannot be read or
// is not its camera's size, a board whose markers fit its swapped layout, or no target found at all (then
// with what the images show).
DatasetDetection DetectDataset(const std::string& dir, const DatasetDetectionOptions& options);

// A copy of every image with its detections drawn, into `out_dir` (an existing folder); the images whose copy
// could not be written.
std::vector<std::string> WriteAnnotatedImages(const DatasetDetection& detection, const std::string& out_dir);

}  // namespace cellcal
