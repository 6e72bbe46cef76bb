// `cellcal render --dataset=DIR`: draws every image of a simulated dataset (each camera at each snapshot,
// every marker and board at its true pose from truth.yaml, through the lens distortion, with blur and noise)
// into DIR/images/, writes DIR/images.csv and points cell.yaml's `images` at it, for `cellcal detect`; on a
// ball_tracking dataset, the frames of every camera (io/render_dataset.h).
#include <cstdio>

#include "io/render_dataset.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {
namespace {

int Run() {
  const int threads = ThreadsFromFlag();
  if (IsBallTrackingDataset(FLAGS_dataset)) {
    const RenderedImages r = RenderBallTrackingDataset(FLAGS_dataset, FLAGS_seed, threads);
    std::printf("rendered %zu frames into %s (one folder per camera)\n", r.images, r.directory.c_str());
    return kExitOk;
  }
  const RenderedImages r = RenderDataset(FLAGS_dataset, FLAGS_seed, threads);
  std::printf("rendered %zu images into %s (manifest images.csv; cell.yaml images points at it)\n", r.images,
              r.directory.c_str());
  return kExitOk;
}

}  // namespace

Command RenderCommand() {
  return {
      "render",
      "draw every image of a simulated dataset (targets at their true poses, lens distortion, blur, noise)",
      {DatasetFlag(), SeedFlag("seed of the rendering's sensor noise"),
       ThreadsFlag("images drawn in parallel (0 = all cores)")},
      Run};
}

}  // namespace cellcal
