// Where the time of a calibration goes (`cellcal bench`, docs/performance.md), per simulated case: reading
// the dataset as `solve` does, indexing, initialisation, one evaluation of every residual, one plain solve
// and the whole solve with its covariance, and the peak memory; the solver's formulation and the plain
// reference one (automatic differentiation, one block per corner, Ceres' defaults) side by side in the same
// run, so that every figure is also a ratio. Its home is io/ because reading is one of the steps timed.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace cellcal {

struct BenchOptions {
  int repetitions = 5;    // of each timed step on small cases (the median is reported)
  bool reference = true;  // also time the reference formulation
  int threads = 0;        // of the solver
  // The seconds of a whole `cellcal solve` process on a dataset directory (median of `repetitions`); none:
  // not timed.
  std::function<double(const std::string& dataset_dir, int repetitions)> process_seconds;
};

// The figures of one case (docs/performance.md); the dataset is written to a temporary folder and removed.
nlohmann::json BenchCase(const std::string& scenario,
                         std::optional<int> snapshots,
                         uint64_t seed,
                         const BenchOptions& options);

}  // namespace cellcal
