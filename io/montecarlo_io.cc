// The JSON summaries of `cellcal montecarlo` (io/montecarlo_io.h).
#include "io/montecarlo_io.h"

namespace cellcal {
namespace {

nlohmann::json KindJson(const KindStatistics& s) {
  return {{"samples", s.samples},
          {"anees_per_dof", s.anees_per_dof},
          {"anees_interval", {s.anees_low, s.anees_high}},
          {"rmse_translation_mm", s.rmse_translation_mm},
          {"predicted_translation_mm", s.predicted_translation_mm},
          {"crlb_translation_mm", s.crlb_translation_mm},
          {"rmse_rotation_deg", s.rmse_rotation_deg},
          {"predicted_rotation_deg", s.predicted_rotation_deg},
          {"crlb_rotation_deg", s.crlb_rotation_deg},
          {"rmse_over_predicted_translation", s.rmse_translation_mm / s.predicted_translation_mm},
          {"rmse_over_predicted_rotation", s.rmse_rotation_deg / s.predicted_rotation_deg},
          {"rmse_over_crlb_translation", s.rmse_translation_mm / s.crlb_translation_mm},
          {"rmse_over_crlb_rotation", s.rmse_rotation_deg / s.crlb_rotation_deg},
          {"median_translation_mm", s.median_translation_mm},
          {"median_rotation_deg", s.median_rotation_deg}};
}

// The baseline's columns of a kind it estimated.
void AddBaseline(const KindStatistics& s, nlohmann::json* e) {
  (*e)["baseline_samples"] = s.baseline_samples;
  (*e)["baseline_rmse_translation_mm"] = s.baseline_rmse_translation_mm;
  (*e)["baseline_rmse_rotation_deg"] = s.baseline_rmse_rotation_deg;
  (*e)["baseline_median_translation_mm"] = s.baseline_median_translation_mm;
  (*e)["baseline_median_rotation_deg"] = s.baseline_median_rotation_deg;
  if (s.samples > 0) {
    (*e)["ratio_translation"] =
        s.rmse_translation_mm / s.baseline_rmse_translation_mm;  // joint BA / baseline
    (*e)["ratio_rotation"] = s.rmse_rotation_deg / s.baseline_rmse_rotation_deg;
  }
}

nlohmann::json LocalisationJson(const LocalisationStatistics& s) {
  return {{"points", s.points},
          {"rays", s.rays},
          {"failed", s.failed},
          {"rmse_mm", s.rmse_mm},
          {"crlb_mm", s.crb_mm},
          {"predicted_mm", s.predicted_mm},
          {"rmse_over_crlb", s.rmse_mm / s.crb_mm},
          {"anees_per_dof", s.anees_per_dof},
          {"anees_interval", {s.anees_low, s.anees_high}},
          {"anees_dof", s.anees_dof},
          {"baseline_rmse_mm", s.baseline_rmse_mm},
          {"baseline_over_rmse", s.baseline_rmse_mm / s.rmse_mm}};
}

}  // namespace

nlohmann::json MonteCarloJson(const MonteCarloResult& r, bool baseline) {
  nlohmann::json j;
  j["scenario"] = r.scenario;
  j["trials"] = r.trials;
  j["failed"] = r.failed;
  j["seconds"] = r.seconds;
  j["observations"] = r.observations;
  j["dropped"] = r.dropped;
  j["noise"] = nlohmann::json::object();
  for (const auto& [name, n] : r.noise)
    j["noise"][name] = {{"unit", n.unit},
                        {"declared", n.declared},
                        {"trials", n.trials},
                        {"estimable", n.estimable},
                        {"mean_estimated", n.mean_estimated},
                        {"rms_spread", n.rms_spread},
                        {"mean_redundancy", n.mean_redundancy}};
  j["kinds"] = nlohmann::json::object();
  for (const auto& [k, s] : r.kinds) j["kinds"][k] = KindJson(s);
  if (r.tool_point && j["kinds"].contains("kinematics")) {
    nlohmann::json& k = j["kinds"]["kinematics"];
    k["tool_point_mm_before"] = r.tool_point->before_mm;
    k["tool_point_mm_after"] = r.tool_point->after_mm;
    k["tool_rotation_deg_before"] = r.tool_point->before_deg;
    k["tool_rotation_deg_after"] = r.tool_point->after_deg;
    k["tool_point_samples"] = r.tool_point->samples;
  }
  if (!r.parameters.empty()) {
    j["kinematic_parameters"] = nlohmann::json::array();
    for (const auto& [name, p] : r.parameters)
      j["kinematic_parameters"].push_back({{"parameter", name},
                                           {"unit", p.unit},
                                           {"samples", p.samples},
                                           {"rmse", p.rmse},
                                           {"predicted", p.predicted},
                                           {"crlb", p.crlb},
                                           {"rmse_over_crlb", p.rmse / p.crlb}});
  }
  if (!r.verdicts.empty()) {
    j["verdicts"] = r.verdicts;
    j["kinds_trusted"] = nlohmann::json::object();
    for (const auto& [k, s] : r.kinds_trusted) j["kinds_trusted"][k] = KindJson(s);
  }
  if (baseline) {
    j["baseline_failed"] = r.baseline_failed;
    for (const auto& [k, s] : r.kinds)
      if (s.baseline_samples > 0) AddBaseline(s, &j["kinds"][k]);
  }
  return j;
}

nlohmann::json BallTrackingMonteCarloJson(const BallTrackingMonteCarlo& mc, const BallTrackingOptions& opt) {
  return {{"scenario", "ball_tracking"},
          {"trials", mc.trials},
          {"cameras", opt.cameras},
          {"frames", opt.frames},
          {"pixel_noise_px", opt.pixel_noise_px},
          {"known_cameras", LocalisationJson(mc.known_cameras)},
          {"uncertain_cameras", LocalisationJson(mc.uncertain_cameras)}};
}

}  // namespace cellcal
