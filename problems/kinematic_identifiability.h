// Which of an arm's kinematic parameters the data can determine, before any solve: the Jacobian of the
// flange pose over every snapshot's joint angles with respect to the DH parameters, whitened by the robot's
// noise, next to the directions the rest of the cell absorbs anyway: a pose of the whole world (the robot
// base, when every frame on the world is estimated) and a pose on the flange (the hand-eye and the flange
// targets, when one of them is estimated). Parameters are taken greedily in a fixed order of preference
// (theta offsets, then d, a, alpha, joint by joint); one that adds no direction of its own is held at its
// nominal value, with the parameters or mounts it aliases named. The kept set is the minimal identifiable
// set; their correlations above 0.9 are named (docs/kinematics.md).
#pragma once

#include <string>
#include <vector>

#include "problems/cell_problem.h"
#include "problems/kinematics.h"

namespace cellcal {

struct KinematicParameter {
  std::string name;            // JOINT.a, JOINT.alpha, JOINT.d, JOINT.theta_offset
  bool requested = false;      // cell.yaml's estimate asks for it (or gives no estimate list)
  bool has_prior = false;      // a prior sigma is declared: estimated even where the data alone cannot
  bool estimated = false;      // an unknown of the solve
  std::string aliases;         // where held for aliasing: what it aliases, in words ("" otherwise)
  double predicted_sigma = 0;  // from the kinematic part alone, in m or rad (0 where not estimated)
};

struct KinematicCorrelation {
  std::string first, second;  // parameter names, or "world frame" / "flange mounts"
  double value = 0;
};

struct KinematicIdentifiability {
  std::vector<KinematicParameter> parameters;      // in DhParameters() order
  int rank = 0;                                    // of the DH columns beside the absorbed directions
  bool world_absorbs = false;                      // the world's pose is free: the base's six directions
  bool mounts_absorb = false;                      // a flange mount is estimated: the tool's six directions
  std::vector<KinematicCorrelation> correlations;  // |value| > 0.9 among the estimated and the mounts
  // One line per held parameter and per high correlation, for messages and the summary.
  std::vector<std::string> findings;
  int NumEstimated() const;
};

// The analysis for `model` over the joint angles `q` (rad, one list per snapshot), the flange pose noise
// (rad, m; 1-sigma per axis) whitening the rows.
KinematicIdentifiability AnalyseKinematics(const KinematicModel& model,
                                           const std::vector<std::vector<double>>& q,
                                           bool world_absorbs,
                                           bool mounts_absorb,
                                           double sigma_rotation_rad,
                                           double sigma_translation_m);

// How far the declared model's flange poses are from the ones the controller reported, over the snapshots
// that have both: the median position (m) and rotation (rad) difference. A controller reports its own
// model's forward kinematics, so the declared nominal model lands within millimetres (a factory calibration)
// or exactly; metres or tens of degrees mean a wrong convention, joint unit, joint order or table.
struct KinematicAgreement {
  int snapshots = 0;
  double median_translation_m = 0, median_rotation_rad = 0;
  // Refused above these (a wrong model), warned of above kWarn*.
  static constexpr double kRefuseTranslationM = 0.05, kRefuseRotationRad = 0.0873;  // 50 mm, 5 deg
  static constexpr double kWarnTranslationM = 1e-3, kWarnRotationRad = 1.745e-3;    // 1 mm, 0.1 deg
  bool Refused() const {
    return snapshots > 0 &&
           (median_translation_m > kRefuseTranslationM || median_rotation_rad > kRefuseRotationRad);
  }
  bool Warned() const {
    return snapshots > 0 &&
           (median_translation_m > kWarnTranslationM || median_rotation_rad > kWarnRotationRad);
  }
  // "the declared kinematics puts the flange 312.4 mm / 41.2 deg (median over 40 snapshots) from the reported
  // poses"
  std::string Describe() const;
};
KinematicAgreement CompareWithReportedPoses(const CellProblem& problem);
// Throws InputError naming robot.kinematics where the agreement is Refused() (solve and validate).
void CheckKinematicsAgainstReportedPoses(const CellProblem& problem);

// The same for a cell problem: its robot's model, its snapshots' joint angles, whether its world-mounted
// frames are all estimated and whether a flange-mounted frame is. Nullopt without a model or joint angles.
std::optional<KinematicIdentifiability> AnalyseKinematics(const CellProblem& problem);

}  // namespace cellcal
