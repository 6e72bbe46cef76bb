// Implementation of the held-out choice between noise models (see held_out_choice.h).
#include "solver/held_out_choice.h"

#include <cmath>

#include "problems/errors.h"
#include "solver/bundle_adjustment.h"

namespace cellcal {
namespace {

// The largest per-axis shift of a static frame (not a snapshot's flange or board) from `from` to `to`, in
// `from`'s sigmas (parent frame: rotation Log(R_to R_from^T), translation t_to - t_from).
FrameShift LargestShift(const FrameSet& from, const FrameSet& to) {
  FrameShift out;
  out.rotation_deg.setZero();
  out.translation_mm.setZero();
  for (const Frame& a : from.frames) {
    const Frame* b = to.Find(a.name);
    if (!b || !a.covariance || a.kind == FrameKind::kFlange || a.kind == FrameKind::kBoard) continue;
    Vector6d d;
    d.head<3>() =
        RotationVectorFromQuaternion(b->parent_from_frame.rotation * a.parent_from_frame.rotation.inverse());
    d.tail<3>() = b->parent_from_frame.translation - a.parent_from_frame.translation;
    const FrameShift f = ShiftInSigmas(a.name, d, *a.covariance);
    if (f.sigmas > out.sigmas) out = f;
  }
  return out;
}

bool UsesLearnedNoise(const SolveResult& r) {
  for (const NoiseGroupEstimate& g : r.noise_estimates)
    if (g.estimable && !g.agrees_with_declared) return true;
  return false;
}

}  // namespace

std::optional<HeldOutCandidate> CompareNoiseModels(const SolveResult& r,
                                                   const CrossValidationResult& cv,
                                                   const CrossValidationOptions& options) {
  if (!r.problem || !r.usable || r.options.noise != SolveOptions::Noise::kEstimate || !cv.applicable() ||
      !UsesLearnedNoise(r))
    return std::nullopt;
  SolveOptions declared = r.options;
  declared.noise = SolveOptions::Noise::kDeclared;
  declared.progress = false;
  HeldOutCandidate c;
  c.model = "the noise as declared";
  SolveResult alt;
  try {
    alt = SolveBundleAdjustment(r.problem, declared);
    if (!alt.usable) return std::nullopt;
    c.cross_validation = CrossValidate(alt, options);
  } catch (const UnsolvableError&) {
    return std::nullopt;
  } catch (const NotUsableError&) {
    return std::nullopt;
  }
  if (!c.cross_validation.applicable()) return std::nullopt;
  c.largest_shift = LargestShift(r.frames, alt.frames);
  const double gain =
      cv.log_score - c.cross_validation.log_score;  // nats per point in the candidate's favour
  c.predicts_better = gain > kPredictionMargin;
  c.predicts_as_well = std::abs(gain) <= kPredictionMargin;
  return c;
}

}  // namespace cellcal
