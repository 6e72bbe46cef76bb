// The images of a simulated dataset, drawn from its truth and written beside it, so that `cellcal detect` and
// `cellcal track` can be run on a dataset whose answer is known: a cell dataset's images (every camera at
// every snapshot, the renderer of problems/simulation/render.h) and a ball_tracking dataset's frames (the
// ball of detect/ball.h). Images are drawn in parallel; each one's noise depends on the seed and the image
// only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace cellcal {

struct RenderedImages {
  size_t images = 0;
  std::string directory;  // where they were written
};

// DIR/images/CAMERA/snapshot_NNNN.png for every camera and snapshot id (targets at their true poses of
// truth.yaml; a folder per camera, as `init` reads them), the manifest DIR/images.csv, and cell.yaml's
// `images` pointed at it when it names none. Throws InputError without truth.yaml or when an image cannot be
// written.
RenderedImages RenderDataset(const std::string& dir, uint64_t seed, int threads);

// DIR/images/CAMERA/frame_NNNN.png: the ball where camera_frames_truth.csv has it in that camera's frame,
// seen by the true camera (truth.yaml) with the intrinsics of calibration.yaml.
RenderedImages RenderBallTrackingDataset(const std::string& dir, uint64_t seed, int threads);

// A ball_tracking dataset is one holding trajectory_truth.csv.
bool IsBallTrackingDataset(const std::string& dir);

}  // namespace cellcal
