// The built-in residual families of the joint problem (residual_family.h), one file each, and the list of a
// solve's families.
#pragma once

#include <memory>
#include <string>

#include "solver/residual_family.h"

namespace cellcal {

// The refined intrinsics (when SolveOptions::refine_intrinsics) and their prior from each camera's
// intrinsics_sigma or intrinsics file covariance.
std::shared_ptr<const ResidualFamily> IntrinsicsFamily();
// Whether the solve refines camera c's intrinsics (SolveOptions::refine_intrinsics, refined_cameras).
bool RefinesIntrinsics(const CellProblem& problem, const SolveOptions& options, int camera);
// Every detected target point in every image (MODEL.md: one residual type for every camera and target).
std::shared_ptr<const ResidualFamily> ReprojectionFamily();
// The controller's reported flange pose of every snapshot, a measurement with the robot's noise.
std::shared_ptr<const ResidualFamily> RobotPosePriorFamily();
// The CAD offset of every target placed with a tolerance.
std::shared_ptr<const ResidualFamily> MarkerPlacementPriorFamily();

// The per-view effect of the cameras in SolveOptions::view_effects (none without them), its two noise groups
// per camera named by the functions below.
std::shared_ptr<const ResidualFamily> ViewEffectFamily();
std::string ViewRotationGroupName(const Cell& cell, int camera);
std::string ViewTranslationGroupName(const Cell& cell, int camera);

// The cameras' clock offsets (clock_offsets.h): their unknowns; the reprojection family uses them.
std::shared_ptr<const ResidualFamily> ClockOffsetFamily();

// The arm's forward kinematics of every snapshot's joint angles with DH corrections
// (SolveOptions::kinematics), in place of the robot pose prior; UsesKinematics says whether a solve has it
// (throws InputError for kinematics kOn where the cell lacks the model or a snapshot its joint angles).
std::shared_ptr<const ResidualFamily> KinematicsFamily();
bool UsesKinematics(const CellProblem& problem, const SolveOptions& options);
// Why a cell's declared kinematic model cannot be used ("" when it can): no model, an exact robot, a snapshot
// without joint angles.
std::string KinematicsNotUsedReason(const CellProblem& problem);
// The declared model with the solve's DH corrections applied; nullopt where the solve had no kinematics.
std::optional<KinematicModel> CalibratedKinematics(const CellProblem& problem, const ParameterTable& values);

// The built-in families, in the order their blocks enter the problem (intrinsics prior, reprojection, robot
// pose prior, marker placement prior), then `options.families`.
std::vector<std::shared_ptr<const ResidualFamily>> Families(const SolveOptions& options);

// The noise groups every family registers, in the order of the families.
NoiseGroups RegisterNoiseGroups(const CellProblem& problem, const SolveOptions& options);

}  // namespace cellcal
