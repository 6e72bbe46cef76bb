// The time offset between two cameras' clocks from their views of a moving point (docs/localisation.md): the
// offset that makes the two views of every instant agree best, by a grid over the searched interval and a
// golden-section refinement of the mean capped chi-square, with its 1-sigma from the curvature of the total.
#pragma once

#include <functional>
#include <string>

namespace cellcal {

struct TimeOffsetEstimate {
  bool found = false;
  double offset_s = 0, sigma_s = 0;
  long points = 0;      // instants the estimate rests on
  std::string message;  // why not found, or a warning (another offset fits nearly as well)
};

// cost(offset, &points): the sum of the capped chi-squares of `points` instants seen by both cameras with
// that offset. Searches start +- search_s in steps of a tenth of the frame period.
TimeOffsetEstimate EstimateTimeOffset(const std::function<double(double, long*)>& cost,
                                      double start_s,
                                      double frame_period_s,
                                      double search_s = 1.0);

}  // namespace cellcal
