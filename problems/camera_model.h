// The one camera projection of the project: pinhole with OpenCV's distortion model, templated so that
// residuals (Ceres jets), the simulator and every tool call the same code. Distortion coefficients have the
// order and meaning of cv::projectPoints: k1, k2, p1, p2[, k3[, k4, k5, k6[, s1, s2, s3, s4[, tau_x,
// tau_y]]]].
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace cellcal {

// Number of distortion coefficients OpenCV accepts (0 = no distortion).
inline bool IsValidDistortionCount(int n) {
  return n == 0 || n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
}

struct CameraIntrinsics {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  std::vector<double> distortion;  // cv::projectPoints order, 0/4/5/8/12/14 values

  // [fx, fy, cx, cy]
  Eigen::Vector4d FocalAndCenter() const { return Eigen::Vector4d(fx_px, fy_px, cx_px, cy_px); }
  bool operator==(const CameraIntrinsics& o) const {
    return width_px == o.width_px && height_px == o.height_px && fx_px == o.fx_px && fy_px == o.fy_px &&
           cx_px == o.cx_px && cy_px == o.cy_px && distortion == o.distortion;
  }
};

// Projects a point given in the camera frame (metres; +z forward, +x right, +y down) to pixels.
// focal_center = [fx, fy, cx, cy]; distortion holds num_distortion coefficients. Returns false (uv untouched)
// when the point is not in front of the camera.
// The tilted-sensor (Scheimpflug) stage of the 14-coefficient model, as OpenCV's computeTiltProjectionMatrix:
// distorted normalised coordinates (x, y) through the tilt (tau_x, tau_y), in place.
template <typename T>
void TiltPoint(const T& tau_x, const T& tau_y, T* x, T* y) {
  using std::cos;
  using std::sin;
  const T ctx = cos(tau_x), stx = sin(tau_x), cty = cos(tau_y), sty = sin(tau_y);
  Eigen::Matrix<T, 3, 3> rot_x, rot_y;
  rot_x << T(1), T(0), T(0), T(0), ctx, stx, T(0), -stx, ctx;
  rot_y << cty, T(0), -sty, T(0), T(1), T(0), sty, T(0), cty;
  const Eigen::Matrix<T, 3, 3> rot_xy = rot_y * rot_x;
  Eigen::Matrix<T, 3, 3> proj_z;
  proj_z << rot_xy(2, 2), T(0), -rot_xy(0, 2), T(0), rot_xy(2, 2), -rot_xy(1, 2), T(0), T(0), T(1);
  const Eigen::Matrix<T, 3, 1> v = (proj_z * rot_xy) * Eigen::Matrix<T, 3, 1>(*x, *y, T(1));
  *x = v[0] / v[2];
  *y = v[1] / v[2];
}

template <typename T>
bool ProjectPoint(
    const T* focal_center, const T* distortion, int num_distortion, const T* point_in_camera, T* uv) {
  if (!(point_in_camera[2] > T(0))) return false;
  const T x = point_in_camera[0] / point_in_camera[2];
  const T y = point_in_camera[1] / point_in_camera[2];
  T k[14];
  for (int i = 0; i < 14; ++i) k[i] = i < num_distortion ? distortion[i] : T(0);
  const T r2 = x * x + y * y;
  const T r4 = r2 * r2;
  const T r6 = r4 * r2;
  const T radial = (T(1) + k[0] * r2 + k[1] * r4 + k[4] * r6) / (T(1) + k[5] * r2 + k[6] * r4 + k[7] * r6);
  const T two_xy = T(2) * x * y;
  T xd = x * radial + k[2] * two_xy + k[3] * (r2 + T(2) * x * x) + k[8] * r2 + k[9] * r4;
  T yd = y * radial + k[2] * (r2 + T(2) * y * y) + k[3] * two_xy + k[10] * r2 + k[11] * r4;
  if (num_distortion == 14) TiltPoint(k[12], k[13], &xd, &yd);
  uv[0] = focal_center[0] * xd + focal_center[2];
  uv[1] = focal_center[1] * yd + focal_center[3];
  return true;
}

// The inverse of the projection: normalised coordinates (x/z, y/z) of the ray through pixel `uv` (px), by
// Newton on ProjectPoint to 1e-10 px from `start` (or from the undistorted guess). nullopt where it does not
// converge (a pixel the distortion model does not reach).
std::optional<Eigen::Vector2d> UnprojectPixel(const CameraIntrinsics& intrinsics,
                                              const Eigen::Vector2d& uv,
                                              const std::optional<Eigen::Vector2d>& start = std::nullopt);

// Convenience for double-valued callers.
inline bool Project(const CameraIntrinsics& intr,
                    const Eigen::Vector3d& point_in_camera,
                    Eigen::Vector2d* uv) {
  const Eigen::Vector4d fc = intr.FocalAndCenter();
  return ProjectPoint<double>(fc.data(), intr.distortion.data(), static_cast<int>(intr.distortion.size()),
                              point_in_camera.data(), uv->data());
}

}  // namespace cellcal
