// `cellcal track --calibration=RESULT --images=CAM=PATH,... --out=FILE`: a coloured ball found in every
// camera's image sequence or video (HSV threshold, morphology, the largest round blob, its centroid;
// io/ball_images.h), the frames of the cameras paired by time, each instant triangulated, and optionally the
// trajectory smoothed (solver/localise/track.h, docs/localisation.md).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "detect/ball.h"
#include "io/atomic_file.h"
#include "io/ball_images.h"
#include "io/localisation_io.h"
#include "io/text_format.h"
#include "problems/errors.h"
#include "solver/localise/track.h"
#include "tools/commands.h"
#include "tools/flags.h"

DEFINE_string(hsv_low, "18,100,60", "lower HSV bound of the ball's colour (OpenCV: H 0-180, S and V 0-255)");
DEFINE_string(hsv_high,
              "38,255,255",
              "upper HSV bound (a hue below the lower one wraps around 180, for red)");
DEFINE_double(min_circularity, 0.6, "the least 4 pi area / perimeter^2 of the ball's blob (1: a disc)");
DEFINE_double(fps, 30, "frames per second of every camera's images or video");
DEFINE_bool(estimate_time_offset,
            false,
            "estimate every camera's time offset against the first camera (within +-1 s of --time_offset) "
            "from the ball's views");
DEFINE_bool(smooth, false, "also write the trajectory smoothed (constant velocity, RTS) to OUT_smoothed.csv");
DEFINE_double(smooth_accel, 10, "the smoother's white acceleration noise, m/s^2, 1-sigma per axis");

namespace cellcal {
namespace {

BallDetectorOptions DetectorFromFlags() {
  BallDetectorOptions det;
  const auto low = ParseHsv(FLAGS_hsv_low), high = ParseHsv(FLAGS_hsv_high);
  if (!low)
    throw InputError("--hsv_low=" + FLAGS_hsv_low +
                     ": expected H,S,V with H in [0, 180], S and V in [0, 255]");
  if (!high)
    throw InputError("--hsv_high=" + FLAGS_hsv_high +
                     ": expected H,S,V with H in [0, 180], S and V in [0, 255]");
  det.hsv_low = *low, det.hsv_high = *high;
  if (!(FLAGS_min_circularity >= 0 && FLAGS_min_circularity <= 1))
    throw InputError("--min_circularity: expected a number in [0, 1]");
  det.min_circularity = FLAGS_min_circularity;
  return det;
}

// CAM:SECONDS,... : added to that camera's frame times.
std::map<int, double> TimeOffsetsFromFlag(const Calibration& cal) {
  std::map<int, double> out;
  std::stringstream ss(FLAGS_time_offset);
  for (std::string item; !FLAGS_time_offset.empty() && std::getline(ss, item, ',');) {
    const size_t colon = item.find(':');
    const auto v = colon == std::string::npos ? std::nullopt : ParseDouble(item.substr(colon + 1));
    if (!v) throw InputError("--time_offset: '" + item + "': expected CAMERA:SECONDS");
    const int c = cal.Find(item.substr(0, colon));
    if (c < 0)
      throw InputError("--time_offset: '" + item.substr(0, colon) + "' is not a camera of the calibration");
    out[c] = *v;
  }
  return out;
}

TrackOptions OptionsFromFlags(const Calibration& cal, const LocalisationOptions& localisation) {
  TrackOptions opt;
  if (!(FLAGS_fps > 0) || !std::isfinite(FLAGS_fps)) throw InputError("--fps: expected a frame rate > 0");
  opt.fps = FLAGS_fps;
  opt.time_offsets_s = TimeOffsetsFromFlag(cal);
  opt.estimate_time_offsets = FLAGS_estimate_time_offset;
  opt.localisation = localisation;
  if (FLAGS_smooth) {
    if (!(FLAGS_smooth_accel > 0)) throw InputError("--smooth_accel: expected an acceleration > 0 m/s^2");
    opt.smoothing = SmootherOptions();
    opt.smoothing->acceleration_sigma_m_s2 = FLAGS_smooth_accel;
  }
  return opt;
}

std::string WithSuffix(const std::string& path, const std::string& suffix) {
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + suffix)).string();
}

void PrintTrack(const Calibration& cal, const std::vector<BallSequence>& sequences, const BallTrack& t) {
  std::cout << "tracked the ball:";
  for (const BallSequence& s : sequences) {
    long seen = 0;
    for (const auto& uv : s.centres_px) seen += uv.has_value();
    std::cout << " " << cal.cameras[s.camera].name << " " << seen << "/" << s.centres_px.size();
  }
  std::cout << " frames with a detection; " << t.paired << " of " << t.instants << " instants paired, "
            << t.triangulated << " triangulated -> " << FLAGS_out << " (detections "
            << WithSuffix(FLAGS_out, "_detections.csv")
            << (FLAGS_smooth ? ", smoothed " + WithSuffix(FLAGS_out, "_smoothed.csv") : "") << ")\n";
}

int Run() {
  CheckOutputFile(FLAGS_out, "--out");
  const BallDetectorOptions detector = DetectorFromFlags();
  const int threads = ThreadsFromFlag();
  LocalisationOptions localisation = LocalisationOptionsFromFlags();
  localisation.threads = threads;
  const Calibration cal = CalibrationFromFlags(localisation, /*fixed_cameras_only=*/true);
  const TrackOptions opt = OptionsFromFlags(cal, localisation);
  const std::vector<BallSequence> sequences =
      FindBall(CameraSources(FLAGS_images, cal, "--images"), detector, threads, "--images");
  const BallTrack t = TrackBall(cal, sequences, opt);
  for (const TimeOffsetFound& o : t.offsets) {
    const std::string name = cal.cameras[o.camera].name;
    std::cout << "time offset of " << name << " against " << cal.cameras[sequences[0].camera].name << ": "
              << FormatFixed(o.estimate.offset_s, 5) << " s +- " << FormatFixed(o.estimate.sigma_s, 5)
              << " s (1-sigma, from " << o.estimate.points << " instants)\n";
    if (!o.estimate.message.empty())
      std::cerr << "warning: camera " << name << ": " << o.estimate.message << "\n";
  }
  WriteFileAtomically(WithSuffix(FLAGS_out, "_detections.csv"), DetectionsCsvText(cal, t.detections));
  if (FLAGS_smooth) WriteFileAtomically(WithSuffix(FLAGS_out, "_smoothed.csv"), SmoothedCsvText(t.smoothed));
  WriteFileAtomically(FLAGS_out, PointsCsvText(t.points));
  PrintTrack(cal, sequences, t);
  ReportNoiseFactor(NoiseFactor(t.points), opt.localisation.pixel_noise_px.has_value());
  return kExitOk;
}

}  // namespace

Command TrackCommand() {
  return {
      "track",
      "a coloured ball found in every camera's images or video, paired by time and triangulated into a "
      "trajectory",
      Flags(
          {{CalibrationFlag(),
            ImagesFlag("=CAM=PATH,...|DIR",
                       "CAM=PATH,... (a folder of images, a glob or a video per camera) or a folder holding "
                       "one folder or video per camera, named by it"),
            OutFlag("=FILE",
                    "the trajectory to write (CSV, docs/format.md §11.3); also OUT_detections.csv and, with "
                    "--smooth, OUT_smoothed.csv")},
           LocalisationFlags("the ball detector's 1-sigma per image axis, px (if not given: each camera's "
                             "pixel noise in the calibration)"),
           {Flag("hsv_low", "=H,S,V"), Flag("hsv_high", "=H,S,V"), Flag("min_circularity", "=C"),
            Flag("fps", "=F"),
            TimeOffsetFlag("=CAM:S,...",
                           "CAMERA:SECONDS,... added to that camera's frame times before pairing (the start "
                           "of --estimate_time_offset)"),
            Flag("estimate_time_offset"), Flag("smooth"), Flag("smooth_accel", "=A"),
            ThreadsFlag("frames searched for the ball in parallel (0 = all cores)")}}),
      Run};
}

}  // namespace cellcal
