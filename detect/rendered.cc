// Implementation of the rendered observations (see rendered.h).
#include "detect/rendered.h"

#include <opencv2/core.hpp>

#include "detect/detection.h"

namespace cellcal {

Dataset DetectRendered(const Simulation& sim, const RenderOptions& options) {
  const CellProblem problem(sim.dataset, CellProblem::Frames::kAll);
  const Renderer renderer(problem, problem.PosesFrom(sim.truth.frames), options);
  std::vector<TargetGeometry> targets;
  for (const Target& t : sim.dataset.cell.targets) targets.push_back(t.geometry);
  Dataset out = sim.dataset;
  out.observations.clear();
  for (int k = 0; k < problem.num_snapshots(); ++k)
    for (int c = 0; c < problem.num_cameras(); ++c) {
      const CameraIntrinsics& in = sim.dataset.cell.cameras[c].intrinsics;
      std::vector<unsigned char> pixels = renderer.Render(k, c);
      const cv::Mat image(in.height_px, in.width_px, CV_8U, pixels.data());
      for (const TargetDetection& d : DetectTargets(image, targets, &in).targets)
        for (size_t i = 0; i < d.ids.size(); ++i)
          out.observations.push_back({k, c, d.target, d.ids[i], d.pixels_px[i].x(), d.pixels_px[i].y()});
    }
  return out;
}

Dataset DetectRenderedWithSeed(const Simulation& sim, uint64_t seed) {
  RenderOptions options;
  options.seed = seed;
  return DetectRendered(sim, options);
}

}  // namespace cellcal
