// `cellcal compare --truth=FILE --result=FILE [--json]`: translation (mm) and rotation (degrees) error of
// every frame found in both files; a table for people, JSON ({"frames":[{name, kind, translation_error_mm,
// rotation_error_deg, nees}]}) for scripts; nees (e^T Sigma^-1 e, 6 dof) when the result carries covariances.
// Where both files carry an arm's DH parameters (kinematics), each one's error too (mm or deg; JSON
// "kinematics": [{parameter, error, unit}]).
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "io/dataset_io.h"
#include "problems/errors.h"
#include "solver/compare.h"
#include "tools/commands.h"
#include "tools/flags.h"

DEFINE_string(truth, "", "the truth file (truth.yaml of a simulated dataset)");

namespace cellcal {
namespace {

// The error of every DH parameter both files have: (label, result - truth in mm or deg, unit).
struct ParameterError {
  std::string parameter, unit;
  double error = 0;
};
std::vector<ParameterError> KinematicErrors(const Truth& truth, const Truth& result) {
  std::vector<ParameterError> out;
  for (const auto& [label, value] : result.kinematics) {
    const auto t = truth.kinematics.find(label);
    if (t == truth.kinematics.end()) continue;
    const bool length = label.size() > 2 && label.compare(label.size() - 2, 2, "_m") == 0;
    out.push_back({label, length ? "mm" : "deg", (value - t->second) * (length ? 1e3 : RadToDeg(1.0))});
  }
  return out;
}

void PrintJson(const std::vector<FrameError>& rows, const std::vector<ParameterError>& kinematics) {
  nlohmann::json j;
  j["frames"] = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json f = {{"name", r.name},
                        {"kind", FrameKindName(r.kind)},
                        {"translation_error_mm", r.translation_error_mm},
                        {"rotation_error_deg", r.rotation_error_deg}};
    if (r.nees) f["nees"] = *r.nees;
    j["frames"].push_back(f);
  }
  if (!kinematics.empty()) {
    j["kinematics"] = nlohmann::json::array();
    for (const ParameterError& e : kinematics)
      j["kinematics"].push_back({{"parameter", e.parameter}, {"error", e.error}, {"unit", e.unit}});
  }
  std::cout << JsonText(j) << "\n";
}

void PrintTable(const std::vector<FrameError>& rows, const std::vector<ParameterError>& kinematics) {
  std::printf("%-32s %-9s %14s %14s %10s\n", "frame", "kind", "transl. (mm)", "rot. (deg)", "NEES (6)");
  struct Worst {
    double t = 0, r = 0;
    int n = 0;
  };
  std::map<std::string, Worst> by_kind;
  for (const auto& r : rows) {
    if (r.kind != FrameKind::kFlange && r.kind != FrameKind::kBoard)
      std::printf("%-32s %-9s %14.4f %14.5f %10s\n", r.name.c_str(), FrameKindName(r.kind),
                  r.translation_error_mm, r.rotation_error_deg,
                  r.nees ? std::to_string(*r.nees).substr(0, 8).c_str() : "-");
    Worst& w = by_kind[FrameKindName(r.kind)];
    w.t = std::max(w.t, r.translation_error_mm), w.r = std::max(w.r, r.rotation_error_deg), ++w.n;
  }
  std::printf("\nworst per kind:\n");
  for (const auto& [k, w] : by_kind)
    std::printf("  %-9s %5d frames  %10.4f mm  %10.5f deg\n", k.c_str(), w.n, w.t, w.r);
  if (kinematics.empty()) return;
  std::printf("\nkinematic parameters (result - truth):\n");
  for (const ParameterError& e : kinematics)
    std::printf("  %-32s %10.4f %s\n", e.parameter.c_str(), e.error, e.unit.c_str());
}

int Run() {
  const Truth truth = ReadTruth(FLAGS_truth), result = ReadTruth(FLAGS_result);
  const auto rows = CompareFrames(truth.frames, result.frames);
  if (rows.empty()) throw InputError(FLAGS_truth + " and " + FLAGS_result + " have no frame name in common");
  const std::vector<ParameterError> kinematics = KinematicErrors(truth, result);
  if (FLAGS_json)
    PrintJson(rows, kinematics);
  else
    PrintTable(rows, kinematics);
  return kExitOk;
}

}  // namespace

Command CompareCommand() {
  return {"compare",
          "translation and rotation error of every frame of a result against truth",
          {Flag("truth", "=FILE").Required(), ResultFlag(), JsonFlag()},
          Run};
}

}  // namespace cellcal
