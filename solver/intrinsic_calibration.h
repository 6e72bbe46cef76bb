// Intrinsic calibration (Zhang's method, as in both source papers): OpenCV's calibrateCamera gives the first
// values, then the joint bundle adjustment engine refines them (intrinsics free, one board pose per image)
// and reports their covariance, the RMS of every image, and the images that stand out. It calls the engine;
// the engine's own Zhang start of a joint refine is in intrinsics_start.h, below it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "problems/camera_model.h"
#include "problems/cell_problem.h"
#include "problems/targets.h"

namespace cellcal {

struct CalibrationView {
  std::string name;                     // image file, for messages
  std::vector<int> ids;                 // target point ids
  std::vector<Eigen::Vector2d> pixels;  // px
};

struct IntrinsicsOptions {
  int distortion_coefficients = 5;   // 0, 4, 5, 8, 12 or 14 (cv::projectPoints order)
  bool fix_aspect_ratio = false;     // fx / fy held (at 1 from Zhang's start, as OpenCV)
  bool fix_principal_point = false;  // cx, cy held at the image centre
  bool zero_tangential = false;      // p1 = p2 = 0
  double outlier_image_factor = 3;   // an image whose RMS exceeds this times the median is named an outlier
  std::string Check() const;         // empty when consistent
};

struct IntrinsicsResult {
  CameraIntrinsics intrinsics;
  CameraIntrinsics opencv;   // Zhang / calibrateCamera, the starting point
  double opencv_rms_px = 0;  // calibrateCamera's RMS
  double rms_px = 0;         // per image axis, after refinement
  double sigma0 = 0;
  std::vector<std::string> names;  // free parameters: fx, fy, cx, cy, k1, k2, p1, p2, k3, ...
  std::vector<double> sigma;       // their 1-sigma (px, or unitless for distortion)
  // The same in OpenCV's convention (calibrateCamera's stdDeviationsIntrinsics), which divides the squared
  // errors of both image axes by the number of points instead of residuals: sigma * sqrt((2N - n) / (N - n)).
  std::vector<double> sigma_opencv_convention;
  Eigen::MatrixXd covariance;  // of the free parameters, scaled by s0^2
  // Over every entry [fx, fy, cx, cy, the distortion coefficients] (held ones 0, a tied fx moving with fy):
  // what an intrinsics file carries as intrinsics_covariance, for solve to use.
  Eigen::MatrixXd full_covariance;
  std::vector<std::pair<std::string, double>> per_image_rms_px;
  std::vector<std::string> outlier_images;           // RMS beyond outlier_image_factor x median
  double Sigma(const std::string& parameter) const;  // 0 when held
};

// Throws UnsolvableError with the reason when the views cannot calibrate (fewer than 3 views, an unobservable
// parameter), NotUsableError when the refinement fails, InputError for inconsistent options.
IntrinsicsResult CalibrateIntrinsics(const std::vector<CalibrationView>& views,
                                     const TargetGeometry& target,
                                     int width_px,
                                     int height_px,
                                     const IntrinsicsOptions& options);

}  // namespace cellcal
