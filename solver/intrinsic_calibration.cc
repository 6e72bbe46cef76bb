// Implementation of the intrinsic calibration (see intrinsic_calibration.h): the views become a dataset (the
// camera defines world, the board is a free board with one pose per image) solved with the intrinsics
// refined.
#include "solver/intrinsic_calibration.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <stdexcept>

#include "problems/cell_problem.h"
#include "problems/errors.h"
#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"

namespace cellcal {
namespace {
const char* kNames[18] = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2",    "k3",
                          "k4", "k5", "k6", "s1", "s2", "s3", "s4", "tau_x", "tau_y"};

// The views as a dataset: the camera is world, the board a free board with a pose per image.
Dataset ViewsDataset(const std::vector<CalibrationView>& views,
                     const TargetGeometry& target,
                     int width,
                     int height) {
  Dataset d;
  Camera cam;
  cam.name = "camera";
  cam.intrinsics.width_px = width, cam.intrinsics.height_px = height;
  cam.fixed = true;
  cam.mount_from_camera = Pose::Identity();
  d.cell.cameras.push_back(cam);
  Target t;
  t.name = "board";
  t.geometry = target;
  t.mount = Mount{MountKind::kBoard, "board"};
  t.prior = OffsetPrior::kFixed;
  t.mount_from_target = Pose::Identity();
  d.cell.targets.push_back(t);
  d.cell.boards = {"board"};
  d.cell.sessions = {"default"};
  for (size_t v = 0; v < views.size(); ++v) {
    d.snapshots.push_back({static_cast<int>(v), 0, std::nullopt, {}, std::nullopt, {}});
    for (size_t q = 0; q < views[v].ids.size(); ++q)
      d.observations.push_back(
          {static_cast<int>(v), 0, 0, views[v].ids[q], views[v].pixels[q].x(), views[v].pixels[q].y()});
  }
  return d;
}

// calibrateCamera's flags for the same model and constraints.
int OpenCvFlags(const IntrinsicsOptions& opt) {
  int flags = 0;
  if (opt.fix_aspect_ratio) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (opt.fix_principal_point) flags |= cv::CALIB_FIX_PRINCIPAL_POINT;
  if (opt.zero_tangential) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  if (opt.distortion_coefficients == 4) flags |= cv::CALIB_FIX_K3;
  if (opt.distortion_coefficients >= 8) flags |= cv::CALIB_RATIONAL_MODEL;
  if (opt.distortion_coefficients >= 12) flags |= cv::CALIB_THIN_PRISM_MODEL;
  if (opt.distortion_coefficients == 14) flags |= cv::CALIB_TILTED_MODEL;
  return flags;
}

// 1. Zhang's method through OpenCV, with the same model and constraints: the start of the refinement, into
// res->opencv and res->opencv_rms_px.
CameraIntrinsics ZhangStart(const CellProblem& views_problem,
                            int width,
                            int height,
                            const IntrinsicsOptions& opt,
                            IntrinsicsResult* res) {
  std::vector<std::vector<cv::Point3f>> op;
  std::vector<std::vector<cv::Point2f>> ip;
  for (const Image& image : views_problem.images()) {
    std::vector<cv::Point3f> o;
    std::vector<cv::Point2f> i;
    for (int k = image.first; k < image.end; ++k) {
      const Eigen::Vector3d& p = views_problem.PointInTarget(k);
      const Observation& obs = views_problem.observations()[k];
      o.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
      i.emplace_back(static_cast<float>(obs.u_px), static_cast<float>(obs.v_px));
    }
    op.push_back(o), ip.push_back(i);
  }
  cv::Mat k = cv::Mat::eye(3, 3, CV_64F), dist;
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    res->opencv_rms_px =
        cv::calibrateCamera(op, ip, cv::Size(width, height), k, dist, rvecs, tvecs, OpenCvFlags(opt));
  } catch (const cv::Exception& e) {
    throw UnsolvableError({std::string("OpenCV's calibrateCamera failed on these views: ") + e.msg});
  }
  CameraIntrinsics init;
  init.width_px = width, init.height_px = height;
  init.fx_px = k.at<double>(0, 0), init.fy_px = k.at<double>(1, 1), init.cx_px = k.at<double>(0, 2),
  init.cy_px = k.at<double>(1, 2);
  dist = dist.reshape(1, 1);
  for (int i = 0; i < opt.distortion_coefficients; ++i)
    init.distortion.push_back(i < dist.cols ? dist.at<double>(0, i) : 0.0);
  res->opencv = init;
  return init;
}

// The refinement's options: every corner kept, the intrinsics refined with the options' constraints.
SolveOptions RefineOptions(const IntrinsicsOptions& opt) {
  SolveOptions so;
  so.refine_intrinsics = true;
  so.outlier_sigma = 0;  // a calibration keeps every corner; images that stand out are named instead
  // Uniform weights, the estimator of calibrateCamera (whose answer it reproduces); s0^2 scales the
  // covariance.
  so.noise = SolveOptions::Noise::kDeclared;
  // One thread: a threaded Schur complement sums in the order the threads finish, which moved the last
  // digits of the written file from run to run; the solve of a calibration takes milliseconds.
  so.threads = 1;
  so.fix_aspect_ratio = opt.fix_aspect_ratio;
  if (opt.fix_principal_point) so.held_intrinsics.insert(so.held_intrinsics.end(), {2, 3});
  if (opt.zero_tangential) so.held_intrinsics.insert(so.held_intrinsics.end(), {6, 7});
  return so;
}

// Each image's RMS, and the images above outlier_image_factor times their median.
void PerImageRms(const SolveResult& r,
                 const std::vector<CalibrationView>& views,
                 const IntrinsicsOptions& opt,
                 IntrinsicsResult* res) {
  for (const auto& [id, s] : r.per_snapshot) res->per_image_rms_px.emplace_back(views[id].name, s.rms_px);
  std::vector<double> rms;
  for (const auto& e : res->per_image_rms_px) rms.push_back(e.second);
  std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
  const double median = rms[rms.size() / 2];
  for (const auto& e : res->per_image_rms_px)
    if (e.second > opt.outlier_image_factor * median) res->outlier_images.push_back(e.first);
}

// 3. Covariance of the free intrinsics (the tangent of the intrinsics block: its free entries in order),
// their sigmas, and the sigmas in OpenCV's convention.
void FreeIntrinsicsCovariance(const SolveResult& r,
                              const SolveOptions& so,
                              const IntrinsicsOptions& opt,
                              size_t num_observations,
                              IntrinsicsResult* res) {
  CovarianceOptions copt;
  copt.per_snapshot = false;
  const CovarianceReport cov = ComputeCovariance(r, copt);
  if (!cov.observable)
    throw UnsolvableError({"the intrinsics are not determined by these views: " + cov.unobservable[0]});
  std::vector<int> free;
  for (int i = 0; i < 4 + opt.distortion_coefficients; ++i)
    if (std::find(so.held_intrinsics.begin(), so.held_intrinsics.end(), i) == so.held_intrinsics.end())
      free.push_back(i);
  const Matrix18d all = cov.Intrinsics(0);
  res->full_covariance = all.topLeftCorner(4 + opt.distortion_coefficients, 4 + opt.distortion_coefficients);
  res->covariance.resize(free.size(), free.size());
  for (size_t i = 0; i < free.size(); ++i)
    for (size_t j = 0; j < free.size(); ++j) res->covariance(i, j) = all(free[i], free[j]);
  const double n_points = static_cast<double>(num_observations),
               params = static_cast<double>(r.num_parameters);
  const double opencv_factor = std::sqrt((2 * n_points - params) / std::max(1.0, n_points - params));
  for (size_t i = 0; i < free.size(); ++i) {
    res->names.push_back(kNames[free[i]]);
    res->sigma.push_back(std::sqrt(res->covariance(i, i)));
    res->sigma_opencv_convention.push_back(res->sigma.back() * opencv_factor);
  }
}

}  // namespace

std::string IntrinsicsOptions::Check() const {
  if (!IsValidDistortionCount(distortion_coefficients) || distortion_coefficients == 0)
    return "the distortion model needs 4, 5, 8, 12 or 14 coefficients";
  if (!(outlier_image_factor > 1)) return "outlier_image_factor must exceed 1";
  return "";
}

double IntrinsicsResult::Sigma(const std::string& p) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == p) return sigma[i];
  return 0;
}

IntrinsicsResult CalibrateIntrinsics(const std::vector<CalibrationView>& views,
                                     const TargetGeometry& target,
                                     int width,
                                     int height,
                                     const IntrinsicsOptions& opt) {
  if (const std::string e = opt.Check(); !e.empty()) throw InputError("intrinsics options: " + e);
  if (views.size() < 3)
    throw UnsolvableError(
        {"intrinsic calibration needs at least 3 views of the target, got " + std::to_string(views.size())});
  Dataset d = ViewsDataset(views, target, width, height);
  const CellProblem views_problem(d);
  IntrinsicsResult res;
  const CameraIntrinsics init = ZhangStart(views_problem, width, height, opt, &res);
  // 2. The bundle adjustment of the same views from Zhang's start.
  d.cell.cameras[0].intrinsics = init;
  d.cell.cameras[0].pixel_noise_px = std::max(res.opencv_rms_px, 0.05);
  const SolveOptions so = RefineOptions(opt);
  const SolveResult r = SolveBundleAdjustment(d, so);
  if (!r.usable) throw NotUsableError("the refinement found no usable solution: " + r.termination);
  res.intrinsics = r.intrinsics[0];
  res.rms_px = r.overall.rms_px;
  res.sigma0 = r.sigma0;
  PerImageRms(r, views, opt, &res);
  FreeIntrinsicsCovariance(r, so, opt, d.observations.size(), &res);
  return res;
}

}  // namespace cellcal
