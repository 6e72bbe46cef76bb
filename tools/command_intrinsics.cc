// `cellcal intrinsics --images=DIR_OR_GLOB --target=SPEC --out=FILE`: detects the target in every image,
// calibrates (Zhang's start, bundle adjustment refinement with covariance), names the images that failed or
// stand out, and writes an OpenCV FileStorage YAML and a ROS camera_info YAML (io/intrinsics_calibration.h).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "io/atomic_file.h"
#include "io/intrinsics_calibration.h"
#include "io/intrinsics_io.h"
#include "io/target_spec.h"
#include "problems/errors.h"
#include "solver/view_choice.h"
#include "tools/commands.h"
#include "tools/flags.h"

DEFINE_string(
    target,
    "",
    "target spec: chessboard:COLSxROWS:SQUARE_M, charuco:SQUARES_XxSQUARES_Y:SQUARE_M:MARKER_M:DICTIONARY, "
    "circle_grid:COLSxROWS:SPACING_M or asymmetric_circle_grid:COLSxROWS:SPACING_M");
DEFINE_string(ros_out, "", "ROS camera_info YAML to write as well (default: OUT with _camera_info.yaml)");
DEFINE_int32(distortion, 5, "number of distortion coefficients: 4, 5, 8, 12 or 14 (cv::projectPoints order)");
DEFINE_bool(fix_aspect_ratio, false, "hold fx / fy (OpenCV CALIB_FIX_ASPECT_RATIO)");
DEFINE_bool(fix_principal_point, false, "hold cx, cy at the image centre");
DEFINE_bool(zero_tangent, false, "hold the tangential distortion p1, p2 at 0");
DEFINE_bool(drop_outliers,
            true,
            "leave out the images that stand out (RMS beyond 3x the median) and calibrate again; "
            "--nodrop_outliers keeps them");
DEFINE_int32(frame_step, 1, "of a video among the images, use every N-th frame");
DEFINE_int32(
    max_views,
    60,
    "with more views of the target than this (a video's frames), keep this many chosen for coverage of "
    "the image and diversity of the target's pose; 0 keeps every view");

namespace cellcal {
namespace {

IntrinsicsOptions OptionsFromFlags() {
  IntrinsicsOptions opt;
  opt.distortion_coefficients = FLAGS_distortion;
  opt.fix_aspect_ratio = FLAGS_fix_aspect_ratio;
  opt.fix_principal_point = FLAGS_fix_principal_point;
  opt.zero_tangential = FLAGS_zero_tangent;
  if (const std::string e = opt.Check(); !e.empty())
    throw InputError("--distortion=" + std::to_string(FLAGS_distortion) + ": " + e);
  return opt;
}

void PrintResult(const IntrinsicsCalibration& c, const CalibrationImages& images, const std::string& ros) {
  const IntrinsicsResult& r = c.result;
  std::printf(
      "calibrated from %zu of %zu images (%zu skipped): RMS %.4f px per axis (OpenCV calibrateCamera %.4f "
      "px), sigma0 %.3f\n",
      c.views.size(), images.tried, images.failed.size(), r.rms_px, r.opencv_rms_px, r.sigma0);
  std::printf(
      "  fx %.4f +- %.4f px   fy %.4f +- %.4f px\n  cx %.4f +- %.4f px   cy %.4f +- %.4f px\n  distortion",
      r.intrinsics.fx_px, r.Sigma("fx"), r.intrinsics.fy_px, r.Sigma("fy"), r.intrinsics.cx_px, r.Sigma("cx"),
      r.intrinsics.cy_px, r.Sigma("cy"));
  for (double d : r.intrinsics.distortion) std::printf(" %.6f", d);
  std::printf("\n");
  for (const auto& [name, rms] : r.per_image_rms_px) std::printf("  %-60s %.4f px\n", name.c_str(), rms);
  for (const auto& o : c.dropped)
    std::printf("  left out as an outlier (RMS beyond 3x the median; --nodrop_outliers keeps it): %s\n",
                o.c_str());
  for (const auto& o : r.outlier_images)
    std::printf("  outlier image (RMS beyond 3x the median), still used: %s\n", o.c_str());
  if (!c.kept_note.empty()) std::printf("  note: %s\n", c.kept_note.c_str());
  std::printf(
      "  coverage: corners in %d of %d image cells, radius %.2f to %.2f of the image corners' distance\n",
      c.coverage.cells_seen, c.coverage.cells, c.coverage.min_radius, c.coverage.max_radius);
  if (c.coverage.Poor())
    std::printf("  warning: %s; add views that put the target into the image's corners and edges\n",
                c.coverage.Describe().c_str());
  std::printf("written: %s (OpenCV FileStorage), %s (ROS camera_info)\n", FLAGS_out.c_str(), ros.c_str());
}

int Run() {
  const TargetGeometry target = ParseTargetSpec(FLAGS_target, "--target");
  if (FLAGS_max_views < 0)
    throw InputError("--max_views=" + std::to_string(FLAGS_max_views) + ": expected 0 (every view) or more");
  CheckOutputFile(FLAGS_out, "--out");
  if (!FLAGS_ros_out.empty()) CheckOutputFile(FLAGS_ros_out, "--ros_out");
  const std::vector<std::string> paths = ListImages(FLAGS_images, "--images", FLAGS_frame_step);
  const IntrinsicsOptions opt = OptionsFromFlags();
  // One thread unless asked: the same bytes every run (docs/intrinsics.md).
  const int threads = FlagGiven("threads") ? ThreadsFromFlag() : 1;
  CalibrationImages images = FindCalibrationViews(paths, target, "--target", FLAGS_target, threads);
  for (const auto& f : images.failed) std::cerr << "skipped " << f << "\n";
  if (FLAGS_max_views > 0 && static_cast<int>(images.views.size()) > FLAGS_max_views) {
    std::vector<int> chosen =
        ChooseViews(images.views, target, images.width_px, images.height_px, FLAGS_max_views);
    std::sort(chosen.begin(), chosen.end());
    std::vector<CalibrationView> kept;
    for (int i : chosen) kept.push_back(images.views[i]);
    std::fprintf(
        stderr,
        "note: kept %zu of %zu views, chosen for coverage of the image and diversity of the target's "
        "pose (--max_views=0 keeps every view)\n",
        kept.size(), images.views.size());
    images.views = std::move(kept);
  }
  const IntrinsicsCalibration c = CalibrateFromViews(images, target, opt, FLAGS_drop_outliers, FLAGS_images);
  WriteIntrinsicsFile(FLAGS_out, c, images.width_px, images.height_px);
  const std::string ros =
      !FLAGS_ros_out.empty()
          ? FLAGS_ros_out
          : (std::filesystem::path(FLAGS_out).replace_extension("").string() + "_camera_info.yaml");
  if (const auto text = RosCameraInfoText(c.result.intrinsics, "camera"))
    WriteFileAtomically(ros, *text);
  else
    std::fprintf(stderr,
                 "note: no ROS camera_info written: ROS's distortion models hold at most 8 coefficients\n");
  if (FLAGS_json)
    std::cout << JsonText(IntrinsicsJson(c, images)) << "\n";
  else
    PrintResult(c, images, ros);
  return kExitOk;
}

}  // namespace

Command IntrinsicsCommand() {
  return {
      "intrinsics",
      "intrinsic calibration from images or videos of a chessboard, ChArUco board or circle grid (Zhang, "
      "then bundle adjustment)",
      {ImagesFlag("=DIR_OR_GLOB",
                  "the images of the calibration target: a folder of images or videos, a video, or a glob "
                  "pattern (quote it)"),
       Flag("target", "=SPEC").Required(),
       OutFlag("=FILE", "the intrinsics file to write (OpenCV FileStorage YAML)"), Flag("ros_out", "=FILE"),
       Flag("distortion", "=N"), Flag("fix_aspect_ratio"), Flag("fix_principal_point"), Flag("zero_tangent"),
       Flag("drop_outliers"), Flag("frame_step", "=N"), Flag("max_views", "=N"),
       JsonFlag("print the result as JSON instead of text"),
       ThreadsFlag("images read and searched in parallel (if not given: 1, which writes the same bytes every "
                   "run; 0 = all cores, whose corners can differ in the 12th digit from run to run)")
           .Placeholder()},
      Run};
}

}  // namespace cellcal
