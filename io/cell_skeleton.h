// A start for a new cell (`cellcal init`, docs/cli.md): one camera per image folder or video with its image
// size, the markers (every predefined dictionary tried) and chessboards (the common layouts tried) seen in a
// sample of its images with their ids, the robot pose files and the convention guessed from their numbers,
// written as a commented cell.yaml with every value the user must confirm marked CONFIRM, an image manifest
// and snapshots.csv; with a robot, the mounts of cameras and markers told from how the markers move in the
// images. It reads images and finds targets in them: it lives in io/, which depends on detect/
// (docs/architecture.md). Messages name init's flags (--images, --poses).
#pragma once

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace cellcal {

struct SkeletonCamera {
  std::string name;
  std::vector<std::string> images;  // image files or FILE#N video frames
  int width = 0, height = 0;
};

struct CellSkeleton {
  std::vector<SkeletonCamera> cameras;
  std::vector<int> snapshot_ids;  // the i-th image of every camera is snapshot snapshot_ids[i]
  std::string dictionary;         // of the markers seen (empty: none)
  std::set<int> marker_ids;
  std::pair<int, int> board{0, 0};  // chessboard inner corners, cols x rows
  int board_images = 0;             // images it was seen in (0: no chessboard)
  std::string poses;                // the robot's pose files, absolute, with {snapshot}; empty: no robot
  // With a robot, what the markers' motion in the images says (see GuessMounts in the .cc): per camera
  // whether it moves with the robot, the markers that do, and why, for the comments.
  std::vector<bool> camera_on_flange;
  std::vector<std::string> camera_reason;
  std::set<int> flange_markers;
  std::map<int, std::string> marker_reason;
};

// What `images` (a folder of camera folders or videos, a folder of images, or a video) shows; `poses` (may be
// empty) the robot's pose file pattern. Throws InputError when the cameras have different numbers of images,
// or when no marker and no chessboard is seen.
CellSkeleton SurveyCell(const std::string& images, const std::string& poses);

// cell.yaml, images.csv and snapshots.csv of the new dataset `out_dir`; `images` as given, for the comments.
std::map<std::string, std::string> CellSkeletonFiles(const CellSkeleton& skeleton,
                                                     const std::string& images,
                                                     const std::string& out_dir);

}  // namespace cellcal
