// Rendering of simulated images: every target of a dataset drawn at its true pose (truth.yaml) into every
// camera, through the camera's lens distortion, with blur and noise, so that render, detect and solve can be
// checked against ground truth end to end.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "problems/cell_problem.h"

namespace cellcal {

struct RenderOptions {
  double blur_px = 0.7;     // Gaussian blur sigma, px
  double noise_gray = 2.0;  // image noise sigma, grey levels (0..255)
  int supersample = 2;      // samples per pixel axis
  uint64_t seed = 1;
};

// Renders the images of a problem with every frame (CellProblem::Frames::kAll) under its true poses: 8-bit
// grey, background 128. Markers, marker grids, ChArUco boards and chessboards are drawn (with a white
// margin); other kinds are not. The rays of every camera (through the one projection function, inverted to
// 1e-9 px) and the printed patterns are made once; Render() may be called from several threads.
class Renderer {
 public:
  Renderer(const CellProblem& problem, std::vector<Pose> true_poses, const RenderOptions& options);
  ~Renderer();
  // What camera `camera` sees at snapshot index `snapshot`.
  std::vector<unsigned char> Render(int snapshot, int camera) const;

 private:
  struct Data;
  const CellProblem& problem_;
  std::vector<Pose> truth_;
  RenderOptions options_;
  std::unique_ptr<Data> data_;
};

// One image, for callers that render a few.
std::vector<unsigned char> RenderImage(const CellProblem& problem,
                                       const std::vector<Pose>& true_poses,
                                       int snapshot,
                                       int camera,
                                       const RenderOptions& options);

}  // namespace cellcal
