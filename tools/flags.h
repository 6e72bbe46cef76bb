// The flags several commands share, in groups: each group's flags are listed for a command's flag list by one
// function and read into the library's options by one function, so a shared flag is defined, described and
// checked in one place (flags.cc). A flag only one command reads is defined in that command's file.
#pragma once

#include <gflags/gflags.h>

#include <optional>
#include <string>
#include <vector>

#include "problems/parallel.h"
#include "problems/simulation/simulator.h"
#include "solver/baseline.h"
#include "solver/bundle_adjustment.h"
#include "solver/localise/ball_tracking.h"
#include "solver/localise/triangulation.h"
#include "tools/commands.h"

DECLARE_string(dataset);
DECLARE_string(out);
DECLARE_bool(json);
DECLARE_string(scenario);
DECLARE_uint64(seed);
DECLARE_int32(threads);
DECLARE_bool(quiet);
DECLARE_string(images);
DECLARE_string(result);
DECLARE_string(calibration);
DECLARE_string(kinematics_stages);
DECLARE_string(time_offset);
DECLARE_string(noise);
DECLARE_bool(refine_intrinsics);
DECLARE_string(method);
DECLARE_double(pixel_noise);

namespace cellcal {

// True when the user gave the flag on the command line.
inline bool FlagGiven(const char* name) { return !gflags::GetCommandLineFlagInfoOrDie(name).is_default; }

// --dataset=DIR, required.
FlagUse DatasetFlag();
// --out, required unless `optional`; `value` as the usage writes it ("=DIR"), `help` what it is here.
FlagUse OutFlag(const std::string& value, const std::string& help, bool optional = false);
// --json; `help` what it prints here (empty: the flag's own words).
FlagUse JsonFlag(const std::string& help = "");
// --result=FILE, required: a result file of cellcal solve.
FlagUse ResultFlag(const std::string& help = "");
// --images, required; `value` and `help` as this command reads them.
FlagUse ImagesFlag(const std::string& value, const std::string& help);
// --scenario=NAME and --seed=N.
FlagUse ScenarioFlag();
FlagUse SeedFlag(const std::string& help = "");

// --threads=N and --quiet: work in parallel and its progress line. `help` says what runs in parallel.
FlagUse ThreadsFlag(const std::string& help);
FlagUse QuietFlag();
// --threads, checked: 0 (every core) .. 1024. Throws InputError naming the flag.
int ThreadsFromFlag();
// A progress line on stderr ("\rWHAT: N/M UNIT"), ended when the work is done; none with --quiet or when
// stderr is not a terminal.
ProgressCallback ProgressFromFlags(const std::string& what, const std::string& unit);

// The overrides of the simulated scenarios: --pixel_noise (on both usage lines), --robot_noise_mm,
// --robot_noise_deg, with `placement` --marker_noise_mm, --marker_noise_deg and --outliers, then --snapshots
// and --intrinsics_sigma_px. `pixel_noise_help` says what the pixel noise is here (empty: the flag's words).
std::vector<FlagUse> SimulationFlags(bool placement, const std::string& pixel_noise_help = "");
// The overrides given (a flag not given leaves the scenario's own value).
SimulationOverrides SimulationOverridesFromFlags();

// The ball_tracking scenario: --cameras, --frames and --pixel_noise (on the second usage line).
std::vector<FlagUse> BallTrackingFlags();
BallTrackingOptions BallTrackingOptionsFromFlags();
// Throws InputError for a flag of the cell scenarios given with --scenario=ball_tracking, or one of the
// ball_tracking scenario given without it.
void RefuseFlagsOfOtherScenario(const std::vector<const char*>& cell_flags);

// The localisation from calibrated cameras (triangulate, track): --calibration, --pixel_noise, --gate_sigma,
// --camera_uncertainty; `pixel_noise_help` says whose noise --pixel_noise is here.
FlagUse CalibrationFlag();
std::vector<FlagUse> LocalisationFlags(const std::string& pixel_noise_help);
LocalisationOptions LocalisationOptionsFromFlags();
// The calibration of --calibration; every camera needs a pixel noise unless --pixel_noise gives one, and with
// `fixed_cameras_only` none may be on the flange. Throws InputError naming the file and the fix.
Calibration CalibrationFromFlags(const LocalisationOptions& options, bool fixed_cameras_only);

// --time_offset as the command reads it.
FlagUse TimeOffsetFlag(const std::string& value, const std::string& help);

// --noise=estimate|declared and --refine_intrinsics (solve, montecarlo).
FlagUse NoiseFlag();
FlagUse RefineIntrinsicsFlag(const std::string& help = "");
SolveOptions::Noise NoiseFromFlag();
// --kinematics_stages=joint|staged (solve, montecarlo).
SolveOptions::KinematicsStages KinematicsStagesFromFlag();

// --method=per_marker|per_image (baseline, montecarlo).
FlagUse MethodFlag();
BaselineOptions::Method MethodFromFlag();

}  // namespace cellcal
