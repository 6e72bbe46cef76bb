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

// The intrinsics parameter block when intrinsics are refined: [fx, fy, cx, cy] (px) then the 14 distortion
// coefficients of cv::projectPoints; those beyond the camera's model are held at 0 by the manifold.
constexpr int kIntrinsicsBlockSize = 18;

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

// The distortion polynomial (radial, tangential, thin prism; the tilt is TiltPoint) at normalised (x, y),
// k the 14 coefficients (0 beyond the model). The one implementation of it: ProjectPoint takes (xd, yd), and
// ProjectPointWithJacobians differentiates it from the same terms.
template <typename T>
struct DistortionTerms {
  T r2, r4, r6, numerator, denominator, radial, xd, yd;
  DistortionTerms(const T* k, const T& x, const T& y)
      : r2(x * x + y * y),
        r4(r2 * r2),
        r6(r4 * r2),
        numerator(T(1) + k[0] * r2 + k[1] * r4 + k[4] * r6),
        denominator(T(1) + k[5] * r2 + k[6] * r4 + k[7] * r6),
        radial(numerator / denominator) {
    const T two_xy = T(2) * x * y;
    xd = x * radial + k[2] * two_xy + k[3] * (r2 + T(2) * x * x) + k[8] * r2 + k[9] * r4;
    yd = y * radial + k[2] * (r2 + T(2) * y * y) + k[3] * two_xy + k[10] * r2 + k[11] * r4;
  }
};

// Projects a point given in the camera frame (metres; +z forward, +x right, +y down) to pixels.
// focal_center = [fx, fy, cx, cy]; distortion holds num_distortion coefficients. Returns false (uv untouched)
// when the point is not in front of the camera.
template <typename T>
bool ProjectPoint(
    const T* focal_center, const T* distortion, int num_distortion, const T* point_in_camera, T* uv) {
  if (!(point_in_camera[2] > T(0))) return false;
  const T x = point_in_camera[0] / point_in_camera[2];
  const T y = point_in_camera[1] / point_in_camera[2];
  T k[14];
  for (int i = 0; i < 14; ++i) k[i] = i < num_distortion ? distortion[i] : T(0);
  const DistortionTerms<T> d(k, x, y);
  T xd = d.xd, yd = d.yd;
  if (num_distortion == 14) TiltPoint(k[12], k[13], &xd, &yd);
  uv[0] = focal_center[0] * xd + focal_center[2];
  uv[1] = focal_center[1] * yd + focal_center[3];
  return true;
}

// TiltPoint for doubles with d (x, y)_tilted / d (xd, yd, tau_x, tau_y); out = the tilted (x, y).
void TiltPointWithJacobian(
    double xd, double yd, double tau_x, double tau_y, double* out, Eigen::Matrix<double, 2, 4>* d);

// d (xd, yd) / d (x, y) of DistortionTerms (before the tilt).
inline Eigen::Matrix2d DistortionInPoint(const double* k,
                                         double x,
                                         double y,
                                         const DistortionTerms<double>& d) {
  const double r2 = d.r2, r4 = d.r4;
  // d radial / d r2
  const double dradial =
      ((k[0] + 2 * k[1] * r2 + 3 * k[4] * r4) - d.radial * (k[5] + 2 * k[6] * r2 + 3 * k[7] * r4)) /
      d.denominator;
  Eigen::Matrix2d j;
  j(0, 0) = d.radial + 2 * x * x * dradial + 2 * k[2] * y + 6 * k[3] * x + 2 * k[8] * x + 4 * k[9] * r2 * x;
  j(0, 1) = 2 * x * y * dradial + 2 * k[2] * x + 2 * k[3] * y + 2 * k[8] * y + 4 * k[9] * r2 * y;
  j(1, 0) = 2 * x * y * dradial + 2 * k[2] * x + 2 * k[3] * y + 2 * k[10] * x + 4 * k[11] * r2 * x;
  j(1, 1) = d.radial + 2 * y * y * dradial + 6 * k[2] * y + 2 * k[3] * x + 2 * k[10] * y + 4 * k[11] * r2 * y;
  return j;
}

// d (xd, yd) / d k[0..11] of DistortionTerms (the tilt's two are TiltPoint's).
inline Eigen::Matrix<double, 2, 12> DistortionInCoefficients(double x,
                                                             double y,
                                                             const DistortionTerms<double>& d) {
  const double r2 = d.r2, r4 = d.r4, r6 = d.r6, iden = 1.0 / d.denominator;
  const double q = d.radial * iden;  // -d radial / d denominator
  Eigen::Matrix<double, 2, 12> j;
  j << x * r2 * iden, x * r4 * iden, 2 * x * y, r2 + 2 * x * x, x * r6 * iden, -x * q * r2, -x * q * r4,
      -x * q * r6, r2, r4, 0, 0,  //
      y * r2 * iden, y * r4 * iden, r2 + 2 * y * y, 2 * x * y, y * r6 * iden, -y * q * r2, -y * q * r4,
      -y * q * r6, 0, 0, r2, r4;
  return j;
}

// ProjectPoint for doubles with its derivatives, by hand; inline, as the analytic cost's inner loop:
// d_point = d uv / d point_in_camera, d_intrinsics = d uv / d [fx, fy, cx, cy, 14 coefficients] (the
// intrinsics block; the columns of coefficients beyond num_distortion are 0). Either may be null. Returns
// false (nothing written) when the point is not in front of the camera.
inline bool ProjectPointWithJacobians(const double* fc,
                                      const double* distortion,
                                      int num_distortion,
                                      const Eigen::Vector3d& pc,
                                      Eigen::Vector2d* uv,
                                      Eigen::Matrix<double, 2, 3>* d_point,
                                      Eigen::Matrix<double, 2, kIntrinsicsBlockSize>* d_intrinsics) {
  if (!(pc.z() > 0)) return false;
  const double iz = 1.0 / pc.z();
  const double x = pc.x() * iz, y = pc.y() * iz;
  double k[14];
  for (int i = 0; i < 14; ++i) k[i] = i < num_distortion ? distortion[i] : 0.0;
  const DistortionTerms<double> d(k, x, y);
  const bool tilted = num_distortion == 14;
  double xy[2] = {d.xd, d.yd};
  Eigen::Matrix<double, 2, 4> d_tilt;
  if (tilted) TiltPointWithJacobian(d.xd, d.yd, k[12], k[13], xy, &d_tilt);
  *uv = Eigen::Vector2d(fc[0] * xy[0] + fc[2], fc[1] * xy[1] + fc[3]);
  const Eigen::Vector2d focal(fc[0], fc[1]);
  if (d_point) {
    Eigen::Matrix2d d_distort = DistortionInPoint(k, x, y, d);
    if (tilted) d_distort = d_tilt.leftCols<2>() * d_distort;
    Eigen::Matrix<double, 2, 3> d_normalised;
    d_normalised << iz, 0, -x * iz, 0, iz, -y * iz;
    *d_point = focal.asDiagonal() * (d_distort * d_normalised);
  }
  if (d_intrinsics) {
    Eigen::Matrix<double, 2, 14> d_k;
    d_k.leftCols<12>() = DistortionInCoefficients(x, y, d);
    if (tilted) {
      d_k.leftCols<12>() = (d_tilt.leftCols<2>() * d_k.leftCols<12>()).eval();
      d_k.rightCols<2>() = d_tilt.rightCols<2>();
    }
    d_intrinsics->setZero();
    d_intrinsics->leftCols<4>() << xy[0], 0, 1, 0, 0, xy[1], 0, 1;
    // The focal lengths scale the coefficients' effect.
    d_intrinsics->middleCols(4, num_distortion) = focal.asDiagonal() * d_k.leftCols(num_distortion);
  }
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
