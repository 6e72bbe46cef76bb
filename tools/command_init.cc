// `cellcal init --out=DIR --images=FOLDER_OR_VIDEO [--poses=PATTERN]`: a start for a new cell (docs/cli.md;
// io/cell_skeleton.h): the cameras, markers and chessboards the images show and the robot pose files, written
// as a commented cell.yaml with every guess marked CONFIRM, an image manifest and snapshots.csv; with
// --poses, the robot poses imported as import-poses does.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "io/atomic_file.h"
#include "io/cell_skeleton.h"
#include "io/pose_import.h"
#include "problems/errors.h"
#include "tools/commands.h"
#include "tools/flags.h"

DEFINE_string(poses, "", "the robot's pose files, one per snapshot, the snapshot id written {snapshot}");

namespace cellcal {
namespace {
namespace fs = std::filesystem;

void PrintSkeleton(const CellSkeleton& k) {
  std::cout << "init: " << k.cameras.size() << " camera(s)";
  for (const SkeletonCamera& c : k.cameras)
    std::cout << " " << c.name << " (" << c.images.size() << " images, " << c.width << "x" << c.height << ")";
  std::cout << "; ";
  if (k.board_images > 0)
    std::cout << "a chessboard of " << k.board.first << " x " << k.board.second << " inner corners; ";
  if (!k.marker_ids.empty()) {
    std::string ids;
    for (int id : k.marker_ids) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    std::cout << k.marker_ids.size() << " " << k.dictionary << " markers (ids " << ids << "); ";
  }
  std::cout << "-> " << FLAGS_out << "/cell.yaml (check every CONFIRM)\n";
}

int Run() {
  if (fs::exists(FLAGS_out) && !fs::is_directory(FLAGS_out))
    throw InputError("--out=" + FLAGS_out + ": exists and is not a folder");
  if (fs::exists(fs::path(FLAGS_out) / "cell.yaml"))
    throw InputError("--out=" + FLAGS_out +
                     ": holds a cell.yaml already (init writes a new cell; nothing written)");
  const CellSkeleton k = SurveyCell(FLAGS_images, FLAGS_poses);
  WriteDirectoryAtomically(FLAGS_out, CellSkeletonFiles(k, FLAGS_images, FLAGS_out), {}, "a cell skeleton");
  PrintSkeleton(k);
  if (k.poses.empty()) return kExitOk;
  const ImportedPoses r = ImportPoses(FLAGS_out, k.poses, "--poses");
  std::printf("imported %zu robot poses (snapshots %d..%d) into %s\n", r.poses, r.first_snapshot,
              r.last_snapshot, r.snapshots_file.c_str());
  return kExitOk;
}

}  // namespace

Command InitCommand() {
  return {
      "init",
      "a start for a new cell: cell.yaml written from the images (cameras, markers, boards, ids) and robot "
      "pose files, every guess marked CONFIRM",
      {OutFlag("=DIR", "the folder of the new dataset (cell.yaml, images.csv, snapshots.csv)"),
       ImagesFlag("=FOLDER_OR_VIDEO",
                  "a folder with one folder of images or one video per camera (named by it), a folder of "
                  "images (one camera), or a video"),
       Flag("poses", "=POSE_FILES_WITH_{snapshot}")
           .Help("the robot's pose files, one per snapshot, the snapshot id written {snapshot} (as "
                 "import-poses reads them); the images' numbers are the snapshot ids")},
      Run};
}

}  // namespace cellcal
