// Implementation of the time offset estimate (see time_offset.h).
#include "solver/localise/time_offset.h"

#include <cmath>
#include <limits>
#include <vector>

namespace cellcal {

TimeOffsetEstimate EstimateTimeOffset(const std::function<double(double, long*)>& cost,
                                      double start_s,
                                      double frame_period_s,
                                      double search_s) {
  constexpr long kMinPoints = 5;
  TimeOffsetEstimate e;
  // The mean capped chi-square per instant (infinite with too few instants in common).
  auto mean = [&](double offset, long* points) {
    long n = 0;
    const double total = cost(offset, &n);
    if (points) *points = n;
    return n >= kMinPoints ? total / n : std::numeric_limits<double>::infinity();
  };
  const double step = 0.1 * frame_period_s;
  const int steps = static_cast<int>(std::ceil(search_s / step));
  std::vector<double> grid(2 * steps + 1);
  int best = -1;
  for (int i = 0; i <= 2 * steps; ++i) {
    grid[i] = mean(start_s + (i - steps) * step, nullptr);
    if (std::isfinite(grid[i]) && (best < 0 || grid[i] < grid[best])) best = i;
  }
  if (best < 0) {
    e.message = "fewer than 5 instants where both cameras see the point, at every offset within +- " +
                std::to_string(search_s) + " s";
    return e;
  }
  if (best == 0 || best == 2 * steps) {
    e.message = "the best offset lies at the edge of the +- " + std::to_string(search_s) + " s searched";
    return e;
  }
  // Golden section within the best grid cell's neighbours.
  double a = start_s + (best - 1 - steps) * step, b = start_s + (best + 1 - steps) * step;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = mean(x1, nullptr), f2 = mean(x2, nullptr);
  for (int it = 0; it < 40; ++it) {
    if (f1 < f2)
      b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = mean(x1, nullptr);
    else
      a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = mean(x2, nullptr);
  }
  e.offset_s = 0.5 * (a + b);
  const double m0 = mean(e.offset_s, &e.points);
  // The total chi-square is -2 log L: var = 2 / its second derivative.
  const double h = 0.05 * frame_period_s;
  const double curvature =
      e.points * (mean(e.offset_s + h, nullptr) - 2 * m0 + mean(e.offset_s - h, nullptr)) / (h * h);
  if (!(curvature > 0) || !std::isfinite(curvature)) {
    e.message =
        "the views do not determine it (the point moves along the cameras' epipolar lines, or does not move)";
    return e;
  }
  e.sigma_s = std::sqrt(2.0 / curvature);
  e.found = true;
  // Another local minimum more than two frames away that fits nearly as well.
  for (int i = 1; i < 2 * steps; ++i) {
    const double at = start_s + (i - steps) * step;
    if (std::abs(at - e.offset_s) > 2 * frame_period_s && std::isfinite(grid[i]) && grid[i] <= grid[i - 1] &&
        grid[i] <= grid[i + 1] && grid[i] < 1.1 * m0 + 1e-12) {
      e.message = "an offset of " + std::to_string(at) + " s fits nearly as well: check the estimate";
      break;
    }
  }
  return e;
}

}  // namespace cellcal
