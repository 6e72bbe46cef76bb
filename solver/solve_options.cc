// The checks of the solve options (see solve_options.h): each names the option and what it must be.
#include "solver/solve_options.h"

#include <cmath>

namespace cellcal {
namespace {

bool Positive(double x) { return std::isfinite(x) && x > 0; }

}  // namespace

std::string VarianceOptions::Check() const {
  if (max_steps < 1) return "variance.max_steps must be >= 1";
  if (!Positive(settle_relative) || !Positive(settle_sigmas))
    return "variance.settle_relative and settle_sigmas must be positive";
  if (!Positive(min_redundancy) || !(min_redundancy_to_loosen >= 0) ||
      min_redundancy_to_loosen > min_redundancy)
    return "variance.min_redundancy must be positive and at least min_redundancy_to_loosen (>= 0)";
  if (!(max_loosening >= 1) || !std::isfinite(max_loosening)) return "variance.max_loosening must be >= 1";
  if (!Positive(max_step_down) || max_step_down > 1) return "variance.max_step_down must be in (0, 1]";
  if (max_helmert_parameters < 0) return "variance.max_helmert_parameters must be >= 0";
  if (iterations_between_steps < 0) return "variance.iterations_between_steps must be >= 0";
  if (!(robot_start_factor >= 1) || !std::isfinite(robot_start_factor))
    return "variance.robot_start_factor must be >= 1";
  return "";
}

std::string SubsampleOptions::Check() const {
  if (min_corners_per_camera < 0 || min_snapshots < 1 || min_views_per_frame < 1)
    return "subsample.min_corners_per_camera must be >= 0, min_snapshots and min_views_per_frame >= 1";
  if (!Positive(max_fraction) || max_fraction > 1) return "subsample.max_fraction must be in (0, 1]";
  return "";
}

std::string RobustStartOptions::Check() const {
  if (!Positive(cauchy_scale_sigmas)) return "robust_start.cauchy_scale_sigmas must be positive";
  if (!Positive(tolerance) || tolerance >= 1) return "robust_start.tolerance must be in (0, 1)";
  if (!(loose_prior_factor >= 1) || !std::isfinite(loose_prior_factor))
    return "robust_start.loose_prior_factor must be >= 1";
  if (!Positive(misplaced_px) || !Positive(misplaced_ratio))
    return "robust_start.misplaced_px and misplaced_ratio must be positive";
  if (!(rescale_ratio > 1) || !std::isfinite(rescale_ratio)) return "robust_start.rescale_ratio must be > 1";
  if (!Positive(second_opinion_deg) || !Positive(second_opinion_m))
    return "robust_start.second_opinion_deg and second_opinion_m must be positive";
  return "";
}

std::string SolveOptions::Check() const {
  if (!(loss_scale > 0) || !std::isfinite(loss_scale))
    return "the robust loss scale must be a positive number";
  if (!(outlier_sigma >= 0) || !std::isfinite(outlier_sigma))
    return "outlier_sigma must be a number >= 0 (0 keeps every observation)";
  if (outlier_sigma > 0 && outlier_sigma < 2) return "outlier_sigma below 2 would drop good observations";
  if (max_rejection_rounds < 0) return "max_rejection_rounds must be >= 0";
  if (!(max_dropped_fraction > 0) || max_dropped_fraction > 1)
    return "max_dropped_fraction must be in (0, 1]";
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (threads < 0) return "threads must be >= 0 (0 = all cores)";
  for (int c : refined_cameras)
    if (c < 0) return "refined_cameras entries must be camera indices (>= 0)";
  for (int h : held_intrinsics)
    if (h < 0 || h >= 18) return "held_intrinsics entries must be in 0..17";
  if (!Positive(eigen_threshold) || eigen_threshold >= 1) return "eigen_threshold must be in (0, 1)";
  for (const auto& family : families)
    if (!family) return "families must not hold an empty entry";
  for (const ViewEffectCamera& v : view_effects)
    if (v.camera < 0 || !Positive(v.rotation_rad) || !Positive(v.translation_m))
      return "view_effects entries need a camera index >= 0 and positive start sigmas";
  if (!view_effects.empty() && formulation == Formulation::kReference)
    return "view_effects are not part of the reference formulation";
  if (std::string e = variance.Check(); !e.empty()) return e;
  if (std::string e = subsample.Check(); !e.empty()) return e;
  return robust_start.Check();
}

}  // namespace cellcal
