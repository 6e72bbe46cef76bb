// The flags several commands share (flags.h): their definitions, their places in a command's flag list and
// the one function per group that reads them into the library's options, checked, with errors naming the
// flag.
#include "tools/flags.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "io/localisation_io.h"
#include "problems/errors.h"

DEFINE_string(dataset, "", "the dataset directory (holding cell.yaml)");
DEFINE_string(out, "", "the file or directory to write");
DEFINE_bool(json, false, "print JSON for scripts instead of text");
DEFINE_string(scenario,
              "paper_cell",
              "scenario: paper_cell, eye_in_hand, eye_in_hand_planar, eye_to_hand, multi_camera, "
              "multi_camera_unsync, multi_camera_rolling, multi_object, large_cell, ball_tracking");
DEFINE_uint64(seed, 1, "random seed; the same seed gives the same bytes");
DEFINE_int32(threads, 0, "threads (0 = all cores)");
DEFINE_bool(quiet, false, "no progress line on stderr");
DEFINE_string(images,
              "",
              "the images: a directory of images or videos, a video, or a glob pattern (quote it)");
DEFINE_string(result, "", "the result file written by cellcal solve");
DEFINE_string(calibration, "", "the calibration, a result file of cellcal solve");
DEFINE_string(
    kinematics_stages,
    "joint",
    "with the arm's kinematic model: joint estimates the DH corrections with the rest of the cell in "
    "one problem; staged solves the cell from the reported flange poses first, then the corrections "
    "with the cameras and targets held (docs/kinematics.md)");
DEFINE_string(time_offset, "", "CAMERA:SECONDS,... a clock offset per camera");
DEFINE_string(
    noise,
    "estimate",
    "estimate: every noise group (each camera's pixels, robot rotation and translation, marker placement) "
    "estimated from the data, the declared values the start; declared: the declared values as they are");
DEFINE_bool(refine_intrinsics,
            false,
            "refine every camera's intrinsics jointly, under the prior of its intrinsics_sigma in cell.yaml");
DEFINE_string(method,
              "per_marker",
              "the baseline's method: per_marker (one PnP per marker) or per_image (one PnP over all markers "
              "of an object in an image)");
// The overrides' defaults are placeholders: a scenario's own values apply unless a flag is given.
DEFINE_double(pixel_noise,
              0,
              "every camera's pixel noise, px, 1-sigma per axis; 0 = noise-free pixels (if not given: each "
              "camera's own, 1.0 global / 0.3 arm / 0.5 others)");
DEFINE_double(robot_noise_mm, 0, "robot translation noise, mm, 1-sigma per axis (if not given: 0.1)");
DEFINE_double(robot_noise_deg, 0, "robot rotation noise, degrees, 1-sigma per axis (if not given: 0.01)");
DEFINE_double(marker_noise_mm,
              0,
              "marker placement error around CAD, mm, 1-sigma per axis (if not given: 0.5)");
DEFINE_double(marker_noise_deg,
              0,
              "marker placement error around CAD, degrees, 1-sigma per axis (if not given: 0.3)");
DEFINE_double(outliers,
              0,
              "fraction of point observations made outliers (wrong pixels, swapped marker ids), 0..0.5");
DEFINE_int32(snapshots,
             0,
             "number of robot snapshots or board frames; per session for multi_object (if not given: the "
             "scenario's own)");
DEFINE_double(intrinsics_sigma_px,
              0,
              "declared intrinsics off the truth by this 1-sigma on fx, fy, cx, cy, px (and 1e-3 on each "
              "distortion coefficient), and declared with it as intrinsics_sigma (if not given: exact)");
DEFINE_int32(cameras, 0, "number of cameras, 2 to 4 (if not given: 3)");
DEFINE_int32(frames, 0, "number of frames over the throw, at 30 fps (if not given: 27)");
DEFINE_double(gate_sigma,
              5.0,
              "leave out a view whose reprojection error exceeds this many sigmas while two or more views "
              "agree");
DEFINE_bool(camera_uncertainty,
            true,
            "weight the views by, and propagate, the calibration's covariance of the cameras "
            "(--nocamera_uncertainty: the cameras taken as exact)");

namespace cellcal {

FlagUse DatasetFlag() { return Flag("dataset", "=DIR").Required(); }

FlagUse OutFlag(const std::string& value, const std::string& help, bool optional) {
  const FlagUse f = Flag("out", value).Help(help);
  return optional ? f : f.Required();
}

FlagUse JsonFlag(const std::string& help) { return Flag("json").Help(help); }

FlagUse ResultFlag(const std::string& help) { return Flag("result", "=FILE").Required().Help(help); }

FlagUse ImagesFlag(const std::string& value, const std::string& help) {
  return Flag("images", value).Required().Help(help);
}

FlagUse ScenarioFlag() { return Flag("scenario", "=NAME"); }

FlagUse SeedFlag(const std::string& help) { return Flag("seed", "=N").Help(help); }

FlagUse ThreadsFlag(const std::string& help) { return Flag("threads", "=N").Help(help); }

FlagUse QuietFlag() { return Flag("quiet"); }

int ThreadsFromFlag() {
  if (FLAGS_threads < 0 || FLAGS_threads > 1024)
    throw InputError("--threads=" + std::to_string(FLAGS_threads) +
                     ": expected an integer in [0, 1024] (0 = all cores)");
  return FLAGS_threads;
}

ProgressCallback ProgressFromFlags(const std::string& what, const std::string& unit) {
  if (FLAGS_quiet || !::isatty(2)) return {};
  return [what, unit](size_t done, size_t total) {
    std::fprintf(stderr, "\r%s: %zu/%zu %s%s", what.c_str(), done, total, unit.c_str(),
                 done == total ? "\n" : "");
  };
}

std::vector<FlagUse> SimulationFlags(bool placement, const std::string& pixel_noise_help) {
  std::vector<FlagUse> out = {Flag("pixel_noise", "=PX").Help(pixel_noise_help).On(UsageLine::kBoth),
                              Flag("robot_noise_mm", "=MM"), Flag("robot_noise_deg", "=DEG")};
  if (placement)
    for (const FlagUse& f :
         {Flag("marker_noise_mm", "=MM"), Flag("marker_noise_deg", "=DEG"), Flag("outliers", "=FRACTION")})
      out.push_back(f);
  out.push_back(Flag("snapshots", "=N"));
  out.push_back(Flag("intrinsics_sigma_px", "=PX"));
  for (FlagUse& f : out)
    if (f.name != "outliers") f = f.Placeholder();
  return out;
}

SimulationOverrides SimulationOverridesFromFlags() {
  SimulationOverrides ov;
  if (FlagGiven("pixel_noise")) ov.pixel_noise_px = FLAGS_pixel_noise;
  if (FlagGiven("robot_noise_mm")) ov.robot_noise_mm = FLAGS_robot_noise_mm;
  if (FlagGiven("robot_noise_deg")) ov.robot_noise_deg = FLAGS_robot_noise_deg;
  if (FlagGiven("marker_noise_mm")) ov.marker_noise_mm = FLAGS_marker_noise_mm;
  if (FlagGiven("marker_noise_deg")) ov.marker_noise_deg = FLAGS_marker_noise_deg;
  if (FlagGiven("outliers")) ov.outliers = FLAGS_outliers;
  if (FlagGiven("intrinsics_sigma_px")) ov.intrinsics_sigma_px = FLAGS_intrinsics_sigma_px;
  if (FlagGiven("snapshots")) ov.snapshots = FLAGS_snapshots;
  return ov;
}

std::vector<FlagUse> BallTrackingFlags() {
  return {Flag("cameras", "=N").On(UsageLine::kSecond).Placeholder(),
          Flag("frames", "=N").On(UsageLine::kSecond).Placeholder()};
}

BallTrackingOptions BallTrackingOptionsFromFlags() {
  BallTrackingOptions opt;
  if (FlagGiven("cameras")) opt.cameras = FLAGS_cameras;
  if (FlagGiven("frames")) opt.frames = FLAGS_frames;
  if (FlagGiven("pixel_noise")) opt.pixel_noise_px = FLAGS_pixel_noise;
  if (const std::string e = opt.Check(); !e.empty()) throw InputError("--scenario=ball_tracking: " + e);
  return opt;
}

void RefuseFlagsOfOtherScenario(const std::vector<const char*>& cell_flags) {
  if (FLAGS_scenario == "ball_tracking") {
    // The flags of the cell scenarios that mean nothing here are refused rather than ignored.
    for (const char* f : cell_flags)
      if (FlagGiven(f))
        throw InputError(std::string("--") + f + ": not a parameter of --scenario=ball_tracking");
    return;
  }
  for (const char* f : {"cameras", "frames"})
    if (FlagGiven(f))
      throw InputError(std::string("--") + f + ": a parameter of --scenario=ball_tracking only");
}

FlagUse CalibrationFlag() { return Flag("calibration", "=RESULT").Required(); }

std::vector<FlagUse> LocalisationFlags(const std::string& pixel_noise_help) {
  return {Flag("pixel_noise", "=PX").Help(pixel_noise_help).Placeholder(), Flag("gate_sigma", "=K"),
          Flag("camera_uncertainty")};
}

LocalisationOptions LocalisationOptionsFromFlags() {
  LocalisationOptions opt;
  if (FlagGiven("pixel_noise")) {
    if (!(FLAGS_pixel_noise > 0) || !std::isfinite(FLAGS_pixel_noise))
      throw InputError("--pixel_noise=" + std::to_string(FLAGS_pixel_noise) + ": expected a 1-sigma > 0 px");
    opt.pixel_noise_px = FLAGS_pixel_noise;
  }
  if (!(FLAGS_gate_sigma > 0) || !std::isfinite(FLAGS_gate_sigma))
    throw InputError("--gate_sigma=" + std::to_string(FLAGS_gate_sigma) +
                     ": expected a number of sigmas > 0");
  opt.triangulation.gate_sigmas = FLAGS_gate_sigma;
  opt.camera_uncertainty = FLAGS_camera_uncertainty;
  return opt;
}

Calibration CalibrationFromFlags(const LocalisationOptions& opt, bool fixed_cameras_only) {
  const Calibration cal = ReadCalibration(FLAGS_calibration);
  for (const CalibratedCamera& c : cal.cameras)
    if (fixed_cameras_only && c.on_flange)
      throw InputError(FLAGS_calibration + ": camera " + c.name +
                       " is on the flange: track follows fixed cameras (give triangulate the detections with "
                       "the flange poses instead)");
  if (!opt.pixel_noise_px)
    for (const CalibratedCamera& c : cal.cameras)
      if (!(c.pixel_noise_px > 0))
        throw InputError(FLAGS_calibration + ": noise.groups: no pixel noise for camera " + c.name +
                         " (expected a group \"camera/" + c.name +
                         " pixels\" with `used`); give --pixel_noise");
  return cal;
}

FlagUse TimeOffsetFlag(const std::string& value, const std::string& help) {
  return Flag("time_offset", value).Help(help);
}

FlagUse NoiseFlag() { return Flag("noise", "=estimate|declared"); }

FlagUse RefineIntrinsicsFlag(const std::string& help) { return Flag("refine_intrinsics").Help(help); }

SolveOptions::Noise NoiseFromFlag() {
  if (FLAGS_noise == "estimate") return SolveOptions::Noise::kEstimate;
  if (FLAGS_noise == "declared") return SolveOptions::Noise::kDeclared;
  throw InputError("--noise=" + FLAGS_noise + ": expected estimate or declared");
}

SolveOptions::KinematicsStages KinematicsStagesFromFlag() {
  if (FLAGS_kinematics_stages == "joint") return SolveOptions::KinematicsStages::kJoint;
  if (FLAGS_kinematics_stages == "staged") return SolveOptions::KinematicsStages::kStaged;
  throw InputError("--kinematics_stages=" + FLAGS_kinematics_stages + ": expected joint or staged");
}

FlagUse MethodFlag() { return Flag("method", "=per_marker|per_image"); }

BaselineOptions::Method MethodFromFlag() {
  if (FLAGS_method == "per_marker") return BaselineOptions::Method::kPerMarker;
  if (FLAGS_method == "per_image") return BaselineOptions::Method::kPerImage;
  throw InputError("--method=" + FLAGS_method + ": expected per_marker or per_image");
}

}  // namespace cellcal
