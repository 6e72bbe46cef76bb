// The JSON summaries of `cellcal montecarlo` (docs/uncertainty.md, docs/localisation.md): per frame kind the
// NEES and the errors against the prediction and the Cramer-Rao bound, per noise group its estimates over the
// trials, and with the baseline its errors on the same replicas; for the ball_tracking scenario, the
// localisation's statistics with known and with uncertain cameras.
#pragma once

#include <nlohmann/json.hpp>

#include "solver/localise/ball_tracking.h"
#include "solver/montecarlo.h"

namespace cellcal {

// `baseline`: the baseline ran on every replica (its columns are added).
nlohmann::json MonteCarloJson(const MonteCarloResult& result, bool baseline);

nlohmann::json BallTrackingMonteCarloJson(const BallTrackingMonteCarlo& result,
                                          const BallTrackingOptions& options);

}  // namespace cellcal
