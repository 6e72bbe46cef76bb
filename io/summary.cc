// Implementation of Summarize (see summary.h).
#include "io/summary.h"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "problems/kinematic_identifiability.h"

namespace cellcal {

namespace {

// What validate warns of: snapshots no camera sees, cameras and targets without observations, repeated static
// scenes, a kinematic model some snapshots have no joint angles for.
std::vector<std::string> Warnings(const CellProblem& problem,
                                  const std::vector<long>& per_camera,
                                  const std::vector<long>& per_target) {
  const Dataset& d = problem.dataset();
  const Cell& c = d.cell;
  std::vector<std::string> warnings;
  {
    std::vector<char> seen(d.snapshots.size(), 0);
    for (const Observation& o : d.observations) seen[o.snapshot] = 1;
    const long unseen = std::count(seen.begin(), seen.end(), 0);
    if (unseen > 0 && !d.observations.empty())
      warnings.push_back(std::to_string(unseen) +
                         " snapshot(s) that no camera observes (solve leaves them out)");
  }
  for (size_t i = 0; i < c.cameras.size(); ++i)
    if (per_camera[i] == 0) warnings.push_back("camera '" + c.cameras[i].name + "' has no observations");
  for (size_t i = 0; i < c.targets.size(); ++i)
    if (per_target[i] == 0) warnings.push_back("target '" + c.targets[i].name + "' is never observed");
  for (const StaticScene& scene : problem.static_scenes())
    if (scene.views.size() > 1)
      warnings.push_back("fixed camera '" + c.cameras[scene.camera].name + "' sees static target '" +
                         c.targets[scene.target].name + "' in " + std::to_string(scene.views.size()) +
                         " snapshots of session '" + c.sessions[scene.session] +
                         "': the same scene, whose corner errors repeat; solve counts them once (the mean "
                         "of each corner, docs/solver.md), so they add little beyond the first");
  const long with_angles = std::count_if(d.snapshots.begin(), d.snapshots.end(),
                                         [](const Snapshot& s) { return !s.joint_angles_rad.empty(); });
  const KinematicAgreement agreement = CompareWithReportedPoses(problem);
  if (agreement.Warned() && !agreement.Refused())
    warnings.push_back("robot.kinematics: " + agreement.Describe() +
                       ": the controller reports another model (a factory calibration?); the solve corrects "
                       "the declared one");
  if (c.robot.kinematics && with_angles < static_cast<long>(d.snapshots.size()))
    warnings.push_back("robot.kinematics: " + std::to_string(d.snapshots.size() - with_angles) + " of " +
                       std::to_string(d.snapshots.size()) +
                       " snapshots carry no joint angles (snapshots.csv's q_ columns): the solve uses the "
                       "reported flange poses, not the model (docs/kinematics.md)");
  return warnings;
}

// validate --json's kinematics.identifiability: estimated, held (with what each aliases), correlations.
nlohmann::json IdentifiabilityJson(const KinematicIdentifiability& id) {
  nlohmann::json j;
  j["estimated"] = nlohmann::json::array();
  j["held"] = nlohmann::json::array();
  for (const KinematicParameter& p : id.parameters) {
    if (p.estimated) j["estimated"].push_back(p.name);
    if (!p.estimated) j["held"].push_back({{"parameter", p.name}, {"aliases", p.aliases}});
  }
  j["correlations"] = nlohmann::json::array();
  for (const KinematicCorrelation& c : id.correlations)
    j["correlations"].push_back({{"first", c.first}, {"second", c.second}, {"value", c.value}});
  j["findings"] = id.findings;
  return j;
}

}  // namespace

DatasetSummary Summarize(const CellProblem& problem) {
  const Dataset& d = problem.dataset();
  const Cell& c = d.cell;
  std::vector<long> per_camera(c.cameras.size(), 0), per_target(c.targets.size(), 0),
      per_session(c.sessions.size(), 0);
  std::vector<long> images_per_camera(c.cameras.size(), 0);
  for (const Image& image : problem.images()) ++images_per_camera[image.camera];
  for (const Observation& o : d.observations) {
    ++per_camera[o.camera];
    ++per_target[o.target];
    ++per_session[d.snapshots[o.snapshot].session];
  }
  const std::vector<std::string> warnings = Warnings(problem, per_camera, per_target);
  // What the solve would estimate of the arm's model, and what it would hold (before any solve).
  const std::optional<KinematicIdentifiability> identifiability = AnalyseKinematics(problem);
  DatasetSummary s;
  nlohmann::json& j = s.json;
  j["valid"] = true;
  j["format"] = c.format_version;
  j["cameras"] = c.cameras.size();
  j["targets"] = c.targets.size();
  j["objects"] = c.objects.size();
  j["boards"] = c.boards.size();
  j["sessions"] = c.sessions.size();
  j["snapshots"] = d.snapshots.size();
  j["observations"] = d.observations.size();
  j["robot"] = c.robot.present;
  if (const auto& k = c.robot.kinematics) {
    nlohmann::json& kj = j["kinematics"];
    kj["convention"] = k->convention == DhConvention::kStandard ? "dh" : "modified_dh";
    kj["joints"] = nlohmann::json::array();
    for (const DhJoint& joint : k->joints) kj["joints"].push_back(joint.name);
    kj["snapshots_with_joint_angles"] =
        std::count_if(d.snapshots.begin(), d.snapshots.end(),
                      [](const Snapshot& s) { return !s.joint_angles_rad.empty(); });
    if (identifiability) kj["identifiability"] = IdentifiabilityJson(*identifiability);
  }
  for (size_t i = 0; i < c.cameras.size(); ++i)
    j["observations_per_camera"][c.cameras[i].name] = {{"mount", c.cameras[i].mount.ToString()},
                                                       {"points", per_camera[i]},
                                                       {"images", images_per_camera[i]}};
  for (size_t i = 0; i < c.targets.size(); ++i)
    j["observations_per_target"][c.targets[i].name] = {{"kind", TargetKindName(c.targets[i].geometry.kind)},
                                                       {"mount", c.targets[i].mount.ToString()},
                                                       {"points", per_target[i]}};
  for (size_t i = 0; i < c.sessions.size(); ++i)
    j["observations_per_session"][c.sessions[i]] = per_session[i];
  j["warnings"] = warnings;

  std::ostringstream t;
  t << "dataset: format " << c.format_version << ", " << c.cameras.size() << " cameras, " << c.targets.size()
    << " targets, " << c.objects.size() << " objects, " << c.boards.size() << " boards, " << c.sessions.size()
    << " sessions, " << d.snapshots.size() << " snapshots"
    << (c.robot.present ? " with robot poses" : " (no robot)") << ", " << d.observations.size()
    << " point observations\n";
  t << "cameras:\n";
  for (size_t i = 0; i < c.cameras.size(); ++i)
    t << "  " << c.cameras[i].name << " (on " << c.cameras[i].mount.ToString() << ", "
      << c.cameras[i].intrinsics.width_px << "x" << c.cameras[i].intrinsics.height_px << " px, noise "
      << c.cameras[i].pixel_noise_px << " px): " << per_camera[i] << " points in " << images_per_camera[i]
      << " images\n";
  t << "targets:\n";
  for (size_t i = 0; i < c.targets.size(); ++i)
    t << "  " << c.targets[i].name << " (" << TargetKindName(c.targets[i].geometry.kind) << " on "
      << c.targets[i].mount.ToString() << "): " << per_target[i] << " points\n";
  t << "sessions:\n";
  for (size_t i = 0; i < c.sessions.size(); ++i)
    t << "  " << c.sessions[i] << ": " << per_session[i] << " points\n";
  if (identifiability) {
    t << "kinematics: " << identifiability->NumEstimated() << " of " << identifiability->parameters.size()
      << " DH parameters identifiable from these joint angles (the solve estimates them):\n";
    for (const std::string& f : identifiability->findings) t << "  " << f << "\n";
  }
  for (const auto& w : warnings) t << "warning: " << w << "\n";
  s.text = t.str();
  return s;
}

}  // namespace cellcal
