// The summary of `cellcal solve --json` (io/solve_summary.h).
#include "io/solve_summary.h"

#include <cmath>
#include <limits>

#include "solver/clock_offsets.h"

namespace cellcal {
namespace {

nlohmann::json Vector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json VerdictJson(const Verdict& verdict) {
  nlohmann::json j = {{"rating", RatingName(verdict.rating)},
                      {"suspect", verdict.suspect},
                      {"reasons", nlohmann::json::array()}};
  for (const VerdictReason& v : verdict.reasons)
    j["reasons"].push_back({{"severity", v.severity == Rating::kGood ? "note" : RatingName(v.severity)},
                            {"finding", v.finding},
                            {"advice", v.advice}});
  return j;
}

nlohmann::json ReprojectionJson(const SolveResult& r) {
  auto stats = [](const ResidualStats& s) {
    return nlohmann::json{{"points", s.points}, {"rms_px", s.rms_px}};
  };
  nlohmann::json j = {{"overall", stats(r.overall)},
                      {"per_camera", nlohmann::json::object()},
                      {"per_target", nlohmann::json::object()}};
  for (const auto& [name, s] : r.per_camera) j["per_camera"][name] = stats(s);
  for (const auto& [name, s] : r.per_target) j["per_target"][name] = stats(s);
  return j;
}

nlohmann::json NoiseJson(const SolveResult& r) {
  nlohmann::json j = {{"mode", r.options.noise == SolveOptions::Noise::kEstimate ? "estimated" : "declared"},
                      {"groups", nlohmann::json::array()}};
  for (const NoiseGroupEstimate& g : r.noise_estimates)
    j["groups"].push_back({{"name", g.name},
                           {"unit", g.unit.empty() ? "x" : g.unit},
                           {"declared", g.declared},
                           {"estimated", g.estimated},
                           {"used", g.used},
                           {"agrees_with_declared", g.agrees_with_declared},
                           {"sigma_of_estimate", g.estimated_sigma},
                           {"redundancy", g.redundancy},
                           {"estimable", g.estimable}});
  if (const auto& on = r.learned_on)
    j["learned_on"] = {{"snapshots", on->snapshots},
                       {"of_snapshots", on->of_snapshots},
                       {"observations", on->observations},
                       {"of_observations", on->of_observations}};
  return j;
}

nlohmann::json DroppedJson(const SolveResult& r, const DropInfluence& drops) {
  nlohmann::json j = {{"points", r.dropped_observations.size()},
                      {"fraction", r.dropped_fraction},
                      {"snapshots", r.dropped_snapshots},
                      {"images", nlohmann::json::array()}};
  for (const auto& [snapshot, camera] : r.dropped_images)
    j["images"].push_back({{"snapshot", snapshot}, {"camera", camera}});
  if (drops.weighed) {
    j["influence"] = {{"all_shift_sigmas", drops.all_shift_sigmas},
                      {"all_moved", drops.all_moved},
                      {"sets", nlohmann::json::array()}};
    for (const DroppedSet& d : drops.sets)
      j["influence"]["sets"].push_back({{"snapshot", d.snapshot_id},
                                        {"camera", d.camera},
                                        {"points", d.points},
                                        {"shift_sigmas", d.shift_sigmas},
                                        {"moved", d.moved},
                                        {"misfit", d.misfit}});
  }
  return j;
}

nlohmann::json LearnedNoiseJson(const CovarianceReport* cov) {
  nlohmann::json j = nlohmann::json::array();
  if (cov)
    for (const LearnedNoiseWidening& w : cov->learned_noise)
      j.push_back({{"group", w.group}, {"dof", w.dof}, {"factor", w.factor}});
  return j;
}

nlohmann::json ResidualStructureJson(const SolveResult& r) {
  nlohmann::json j = nlohmann::json::array();
  for (const CameraResidualStructure& c : r.residual_structure) {
    nlohmann::json e = {{"camera", r.problem->cell().cameras[c.camera].name},
                        {"views", c.views},
                        {"ratio", c.ratio},
                        {"threshold_ratio", c.threshold / c.dof},
                        {"shared_rms_px", c.shared_rms_px},
                        {"rotation_rms_deg", RadToDeg(c.rotation_rms_rad)},
                        {"translation_rms_mm", c.translation_rms_m * 1e3},
                        {"significant", c.significant},
                        {"modelled", c.modelled}};
    e["temporal_correlation"] = std::isfinite(c.temporal_correlation) ? nlohmann::json(c.temporal_correlation)
                                                                      : nlohmann::json(nullptr);
    j.push_back(e);
  }
  return j;
}

nlohmann::json ClockOffsetsJson(const SolveResult& r, const CovarianceReport* cov) {
  nlohmann::json j = nlohmann::json::array();
  for (const ClockOffsetEstimate& e : ClockOffsetEstimates(*r.problem, r.parameters, cov))
    j.push_back({{"camera", r.problem->cell().cameras[e.camera].name},
                 {"reference", r.problem->cell().cameras[e.reference].name},
                 {"offset", e.offset},
                 {"sigma", std::isfinite(e.sigma) ? nlohmann::json(e.sigma) : nlohmann::json(nullptr)},
                 {"line_time", e.line_time},
                 {"line_time_sigma", std::isfinite(e.line_time_sigma) ? nlohmann::json(e.line_time_sigma)
                                                                      : nlohmann::json(nullptr)},
                 {"unit", e.by_index ? "snapshot interval" : "s"}});
  return j;
}

nlohmann::json UncertaintyJson(const CovarianceReport* cov, const ModelCheck& check) {
  nlohmann::json j = nlohmann::json::array();
  if (!cov) return j;
  for (const BlockCovariance& b : cov->blocks) {
    if (b.per_snapshot) continue;
    const Eigen::Vector3d t = b.sigma_translation_mm(), q = b.sigma_rotation_deg();
    const FrameShift m = check.ModelTerm(b.name);
    j.push_back({{"frame", b.name},
                 {"sigma_translation_mm", Vector(t)},
                 {"sigma_rotation_deg", Vector(q)},
                 {"model_translation_mm", Vector(m.translation_mm)},
                 {"model_rotation_deg", Vector(m.rotation_deg)}});
  }
  return j;
}

}  // namespace

FrameReading ReadingOf(const Frame& f) {
  constexpr double kDegPerRad = 180.0 / kPi;
  FrameReading r;
  r.translation_mm = 1e3 * f.parent_from_frame.translation;
  r.rotation_vector_deg = kDegPerRad * RotationVectorFromQuaternion(f.parent_from_frame.rotation);
  const Vector6d sd = f.covariance ? Vector6d(f.covariance->diagonal().cwiseMax(0).cwiseSqrt())
                                   : Vector6d::Constant(std::numeric_limits<double>::quiet_NaN());
  r.sigma_translation_mm = 1e3 * sd.tail<3>();
  r.sigma_rotation_deg = kDegPerRad * sd.head<3>();
  return r;
}

namespace {

// Every calibrated frame's value (translation in m, rotation as a quaternion w, x, y, z and as a rotation
// vector in degrees, parent_from_frame: docs/conventions.md) and its 1-sigma per axis of the parent frame
// (null without a covariance).
nlohmann::json FramesJson(const SolveResult& r) {
  nlohmann::json j = nlohmann::json::array();
  for (const Frame* f : CalibratedFrames(r)) {
    const Pose& p = f->parent_from_frame;
    const Eigen::Quaterniond& q = p.rotation;
    const FrameReading v = ReadingOf(*f);
    nlohmann::json e = {{"frame", f->name},
                        {"kind", FrameKindName(f->kind)},
                        {"parent", f->parent},
                        {"translation_m", Vector(p.translation)},
                        {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                        {"rotation_vector_deg", Vector(v.rotation_vector_deg)},
                        {"sigma_translation_mm", nullptr},
                        {"sigma_rotation_deg", nullptr}};
    if (f->covariance) {
      e["sigma_translation_mm"] = Vector(v.sigma_translation_mm);
      e["sigma_rotation_deg"] = Vector(v.sigma_rotation_deg);
    }
    j.push_back(e);
  }
  return j;
}

// The refined intrinsics with their 1-sigma (null without a covariance), px; the distortion unitless.
nlohmann::json IntrinsicsJson(const SolveResult& r, const CovarianceReport* cov) {
  nlohmann::json j = nlohmann::json::array();
  if (!r.intrinsics_refined) return j;
  for (size_t c = 0; c < r.intrinsics.size(); ++c) {
    // With a covariance, the cameras it has intrinsics for are the refined ones (--refine_intrinsics_of).
    if (cov && !cov->Find(kIntrinsicsKind, static_cast<int>(c))) continue;
    const CameraIntrinsics& in = r.intrinsics[c];
    nlohmann::json e = {{"camera", r.problem->cell().cameras[c].name},
                        {"fx_px", in.fx_px},
                        {"fy_px", in.fy_px},
                        {"cx_px", in.cx_px},
                        {"cy_px", in.cy_px},
                        {"distortion", in.distortion},
                        {"sigma", nullptr}};
    if (cov) {
      const Matrix18d k = cov->Intrinsics(static_cast<int>(c));
      std::vector<double> sd_distortion;
      for (size_t i = 0; i < in.distortion.size(); ++i) sd_distortion.push_back(std::sqrt(k(4 + i, 4 + i)));
      e["sigma"] = {{"fx_px", std::sqrt(k(0, 0))},
                    {"fy_px", std::sqrt(k(1, 1))},
                    {"cx_px", std::sqrt(k(2, 2))},
                    {"cy_px", std::sqrt(k(3, 3))},
                    {"distortion", sd_distortion}};
    }
    j.push_back(e);
  }
  return j;
}

// The first (largest) of a list of frame shifts; null when there is none.
nlohmann::json LargestShiftJson(const std::vector<FrameShift>& frames) {
  if (frames.empty()) return nullptr;
  const FrameShift& f = frames.front();
  return {{"frame", f.frame},
          {"translation_mm", Vector(f.translation_mm)},
          {"rotation_deg", Vector(f.rotation_deg)},
          {"sigmas", f.sigmas},
          {"axis", f.axis}};
}

nlohmann::json ModelCheckJson(const ModelCheck& m) {
  nlohmann::json j = {{"run", m.run},
                      {"note", m.note},
                      {"intrinsics_refined", m.intrinsics_refined},
                      {"intrinsics", nlohmann::json::array()}};
  for (const IntrinsicsCandidate& c : m.intrinsics) {
    nlohmann::json e = {{"camera", c.camera},
                        {"model", c.model},
                        {"dof", c.dof},
                        {"statistic", c.statistic},
                        {"threshold", c.threshold},
                        {"rejected", c.rejected},
                        {"intrinsics_shift", c.intrinsics_shift},
                        {"largest_shift", LargestShiftJson(c.frames)}};
    j["intrinsics"].push_back(e);
  }
  return j;
}

nlohmann::json TargetScaleJson(const TargetScale& t) {
  return {{"run", t.run},
          {"note", t.note},
          {"determined", t.determined},
          {"estimated", t.estimated},
          {"solved_scale", t.solved_scale},
          {"scale", t.scale},
          {"sigma", t.sigma},
          {"z", t.z},
          {"rejected", t.rejected},
          {"linearised", t.linearised},
          {"largest_shift", LargestShiftJson(t.frames)}};
}

}  // namespace

std::vector<const Frame*> CalibratedFrames(const SolveResult& result) {
  std::vector<const Frame*> out;
  for (const Frame& f : result.frames.frames)
    if (f.kind != FrameKind::kFlange && f.kind != FrameKind::kBoard) out.push_back(&f);
  return out;
}

nlohmann::json SolveSummaryJson(const CellSolution& s,
                                const std::string& dataset,
                                const std::string& result_file) {
  const SolveResult& r = s.result;
  nlohmann::json j;
  j["dataset"] = dataset;
  j["result"] = result_file;
  j["verdict"] = VerdictJson(s.verdict);
  j["solver"] = {{"seconds", r.seconds},
                 {"rounds", r.rounds},
                 {"iterations", r.iterations},
                 {"residuals", r.num_residuals},
                 {"parameters", r.num_parameters},
                 {"linear_solver", r.linear_solver},
                 {"sigma0", r.sigma0},
                 {"termination", r.termination}};
  j["reprojection_rms_px"] = ReprojectionJson(r);
  j["noise"] = NoiseJson(r);
  j["dropped"] = DroppedJson(r, s.drops);
  j["residual_structure"] = ResidualStructureJson(r);
  j["clock_offsets"] = ClockOffsetsJson(r, s.covariance ? &*s.covariance : nullptr);
  j["frames"] = FramesJson(r);
  j["intrinsics"] = IntrinsicsJson(r, s.covariance ? &*s.covariance : nullptr);
  j["uncertainty"] = UncertaintyJson(s.covariance ? &*s.covariance : nullptr, s.model_check);
  j["model_check"] = ModelCheckJson(s.model_check);
  j["target_scale"] = TargetScaleJson(s.target_scale);
  j["learned_noise"] = LearnedNoiseJson(s.covariance ? &*s.covariance : nullptr);
  if (const auto& cv = s.cross_validation; cv && cv->applicable())
    j["cross_validation"] = {{"folds", cv->folds},
                             {"points", cv->points},
                             {"rms_px", cv->rms_px},
                             {"rms_mm", cv->rms_mm},
                             {"calibration_factor", cv->calibration_factor},
                             {"log_score", cv->log_score},
                             {"alternatives", nlohmann::json::array()}};
  if (const auto& cv = s.cross_validation; cv && cv->applicable() && s.noise_choice) {
    const HeldOutCandidate& c = *s.noise_choice;
    j["cross_validation"]["alternatives"].push_back(
        {{"model", c.model},
         {"points", c.cross_validation.points},
         {"rms_px", c.cross_validation.rms_px},
         {"calibration_factor", c.cross_validation.calibration_factor},
         {"log_score", c.cross_validation.log_score},
         {"largest_shift_sigmas", c.largest_shift.sigmas},
         {"moved", c.largest_shift.frame.empty() ? "" : c.largest_shift.frame + "." + c.largest_shift.axis},
         {"predicts_better", c.predicts_better},
         {"predicts_as_well", c.predicts_as_well}});
  }
  j["timing_s"] = nlohmann::json::array();
  for (const auto& [phase, seconds] : r.phase_seconds)
    j["timing_s"].push_back({{"phase", phase}, {"seconds", seconds}});
  return j;
}

}  // namespace cellcal
