// Implementation of the Zhang start of a joint refine (see intrinsics_start.h).
#include "solver/intrinsics_start.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>

namespace cellcal {

namespace {

// One camera's views of planar targets (object points, pixels), at most kMaxViews of them spread over the
// run: a start needs no more than a few dozen, and OpenCV's calibration solves a dense system of 6 unknowns
// per view (600 views took minutes).
constexpr size_t kMaxViews = 40;
void PlanarViews(const CellProblem& cp,
                 int camera,
                 std::vector<std::vector<cv::Point3f>>* op,
                 std::vector<std::vector<cv::Point2f>>* ip) {
  std::vector<int> views;
  for (int v = 0; v < static_cast<int>(cp.views().size()); ++v) {
    const TargetView& view = cp.views()[v];
    if (cp.images()[view.image].camera == camera && view.size() >= 6 &&
        cp.cell().targets[view.target].geometry.kind != TargetKind::kPoints)
      views.push_back(v);
  }
  const size_t n = std::min(views.size(), kMaxViews);
  for (size_t k = 0; k < n; ++k) {
    const TargetView& view = cp.views()[views[k * views.size() / n]];
    std::vector<cv::Point3f> o;
    std::vector<cv::Point2f> i;
    for (int j = view.first; j < view.end; ++j) {
      const Eigen::Vector3d& p = cp.PointInTarget(j);
      o.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
      i.emplace_back(static_cast<float>(cp.observations()[j].u_px),
                     static_cast<float>(cp.observations()[j].v_px));
    }
    op->push_back(std::move(o)), ip->push_back(std::move(i));
  }
}

}  // namespace

std::vector<CameraIntrinsics> IntrinsicsStart(const CellProblem& cp, std::vector<std::string>* log) {
  std::vector<CameraIntrinsics> out = DeclaredIntrinsics(cp.cell());
  for (int c = 0; c < cp.num_cameras(); ++c) {
    std::vector<std::vector<cv::Point3f>> op;
    std::vector<std::vector<cv::Point2f>> ip;
    PlanarViews(cp, c, &op, &ip);
    if (op.size() < 3) continue;
    const CameraIntrinsics& declared = out[c];
    const int nd = static_cast<int>(declared.distortion.size());
    int model = 0;
    if (nd == 0)
      model |= cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
    if (nd == 4) model |= cv::CALIB_FIX_K3;
    if (nd >= 8) model |= cv::CALIB_RATIONAL_MODEL;
    if (nd >= 12) model |= cv::CALIB_THIN_PRISM_MODEL;
    if (nd == 14) model |= cv::CALIB_TILTED_MODEL;
    const cv::Size size(declared.width_px, declared.height_px);
    auto run = [&](int flags, cv::Mat* k, cv::Mat* d) {
      *k = (cv::Mat_<double>(3, 3) << declared.fx_px, 0, declared.cx_px, 0, declared.fy_px, declared.cy_px, 0,
            0, 1);
      *d = cv::Mat::zeros(1, std::max(nd, 5), CV_64F);
      for (int i = 0; i < nd; ++i) d->at<double>(0, i) = declared.distortion[i];
      std::vector<cv::Mat> rvecs, tvecs;
      return cv::calibrateCamera(op, ip, size, *k, *d, rvecs, tvecs, flags | cv::CALIB_USE_INTRINSIC_GUESS);
    };
    try {
      cv::Mat k, d;
      const int fixed = cv::CALIB_FIX_FOCAL_LENGTH | cv::CALIB_FIX_PRINCIPAL_POINT | cv::CALIB_FIX_K1 |
                        cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_FIX_K4 | cv::CALIB_FIX_K5 |
                        cv::CALIB_FIX_K6 | cv::CALIB_FIX_TANGENT_DIST | cv::CALIB_FIX_S1_S2_S3_S4 |
                        cv::CALIB_FIX_TAUX_TAUY;
      const double declared_rms = run(model | fixed, &k, &d);
      const double zhang_rms = run(model, &k, &d);
      if (!(zhang_rms < 0.5 * declared_rms) || !std::isfinite(zhang_rms)) continue;
      CameraIntrinsics start = declared;
      start.fx_px = k.at<double>(0, 0), start.fy_px = k.at<double>(1, 1);
      start.cx_px = k.at<double>(0, 2), start.cy_px = k.at<double>(1, 2);
      for (int i = 0; i < nd; ++i) start.distortion[i] = d.at<double>(0, i);
      if (!(start.fx_px > 0 && start.fy_px > 0)) continue;
      out[c] = start;
      char line[256];
      std::snprintf(
          line, sizeof(line),
          "camera/%s: intrinsics started from Zhang's method on %zu views (RMS %.3f px, %.3f px with the "
          "declared ones)",
          cp.cell().cameras[c].name.c_str(), op.size(), zhang_rms, declared_rms);
      if (log) log->push_back(line);
    } catch (const cv::Exception&) {
      // A degenerate set of views: the declared intrinsics stay the start.
    }
  }
  return out;
}

}  // namespace cellcal
