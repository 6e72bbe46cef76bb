// `cellcal detect --dataset=DIR`: finds every configured target in every image of the dataset's image
// manifest (in parallel, with a progress line on a terminal; io/dataset_detection.h) and writes the
// observations file; images that fail are named, marker ids no target carries are counted, and so are
// ids seen twice in one image.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "io/atomic_file.h"
#include "io/dataset_detection.h"
#include "io/dataset_io.h"
#include "problems/errors.h"
#include "tools/commands.h"
#include "tools/flags.h"

DEFINE_string(annotate, "", "also write a copy of every image with its detections drawn into this directory");

namespace cellcal {
namespace {

// "DICT ids 1, 2, ...; DICT ids ..." (at most 20 ids per dictionary).
std::string UnconfiguredIds(const std::map<std::string, std::map<int, int>>& ids) {
  std::string list;
  for (const auto& [dict, by_id] : ids) {
    std::string s;
    int shown = 0;
    for (const auto& [id, n] : by_id)
      if (shown++ < 20) s += (s.empty() ? "" : ", ") + std::to_string(id);
    if (by_id.size() > 20) s += ", ...";
    list += (list.empty() ? "" : "; ") + dict + " ids " + s;
  }
  return list;
}

void Annotate(const DatasetDetection& r) {
  std::error_code ec;
  std::filesystem::create_directories(FLAGS_annotate, ec);
  if (ec) throw InputError("--annotate=" + FLAGS_annotate + ": cannot create the folder: " + ec.message());
  for (const std::string& image : WriteAnnotatedImages(r, FLAGS_annotate))
    std::cerr << "warning: cannot write the annotated copy of " << image << "\n";
}

int Run() {
  if (!FLAGS_annotate.empty() && std::filesystem::exists(FLAGS_annotate) &&
      !std::filesystem::is_directory(FLAGS_annotate))
    throw InputError("--annotate=" + FLAGS_annotate +
                     ": exists and is not a directory (expected a folder for the annotated copies)");
  DatasetDetectionOptions opt;
  opt.threads = ThreadsFromFlag();
  opt.progress = ProgressFromFlags("detect", "images");
  const DatasetDetection r = DetectDataset(FLAGS_dataset, opt);
  for (const auto& m : r.missing) std::cerr << "warning: " << m << "\n";
  if (r.renumbered_chessboard_views > 0)
    std::printf("  %d chessboard view(s) renumbered from the other end to agree with the rest\n",
                r.renumbered_chessboard_views);
  if (!FLAGS_annotate.empty()) Annotate(r);
  const std::string out = ObservationsPath(FLAGS_dataset);
  WriteFileAtomically(out, ObservationsCsvText(r.dataset));
  std::printf("detected %zu points in %zu images -> %s\n", r.dataset.observations.size(), r.images.size(),
              out.c_str());
  for (size_t t = 0; t < r.dataset.cell.targets.size(); ++t)
    std::printf("  %-24s %6d points\n", r.dataset.cell.targets[t].name.c_str(), r.points_per_target[t]);
  if (r.unconfigured_markers > 0)
    std::printf("  %d detected markers carry ids no target in cell.yaml has (ignored): %s\n",
                r.unconfigured_markers, UnconfiguredIds(r.unconfigured_ids).c_str());
  if (r.duplicated_markers > 0)
    std::printf(
        "  %d detected markers share their id with another marker in the same image (every copy left out: "
        "which one is the target's cannot be told; cover or remove the duplicate print): %s\n",
        r.duplicated_markers, UnconfiguredIds(r.duplicated_ids).c_str());
  return kExitOk;
}

}  // namespace

Command DetectCommand() {
  return {"detect",
          "find every configured target in the dataset's images and write its observations file",
          {DatasetFlag(), Flag("annotate", "=DIR"),
           ThreadsFlag("images searched in parallel (0 = all cores)"), QuietFlag()},
          Run};
}

}  // namespace cellcal
