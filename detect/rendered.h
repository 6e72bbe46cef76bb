// Observations of a simulated cell made the way real ones are: every image rendered at the true poses
// (through the lens distortion, with blur and noise) and the targets detected in it. For `cellcal montecarlo
// --from_images`, which measures the image path's consistency as the observation path's is measured.
#pragma once

#include "problems/simulation/render.h"
#include "problems/simulation/simulator.h"

namespace cellcal {

// The simulation's dataset with its observations replaced by those detected in the rendered images.
Dataset DetectRendered(const Simulation& simulation, const RenderOptions& options);

// The same with the default rendering and its noise seeded by `seed`: a replica's observations for
// MonteCarloOptions::observe.
Dataset DetectRenderedWithSeed(const Simulation& simulation, uint64_t seed);

}  // namespace cellcal
