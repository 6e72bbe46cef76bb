// The projection's derivatives and its inverse (see camera_model.h): ProjectPointWithJacobians
// differentiates DistortionTerms by hand for the analytic cost, UnprojectPixel inverts ProjectPoint by
// Newton.
#include "problems/camera_model.h"

#include <ceres/jet.h>

#include <Eigen/LU>

namespace cellcal {

// By a 4-dimensional jet: the tilt is short and seldom used.
void TiltPointWithJacobian(
    double xd, double yd, double tau_x, double tau_y, double* out, Eigen::Matrix<double, 2, 4>* d) {
  using J = ceres::Jet<double, 4>;
  J x(xd, 0), y(yd, 1);
  TiltPoint(J(tau_x, 2), J(tau_y, 3), &x, &y);
  out[0] = x.a, out[1] = y.a;
  d->row(0) = x.v.transpose();
  d->row(1) = y.v.transpose();
}

std::optional<Eigen::Vector2d> UnprojectPixel(const CameraIntrinsics& in,
                                              const Eigen::Vector2d& uv,
                                              const std::optional<Eigen::Vector2d>& start) {
  using Jet = ceres::Jet<double, 2>;
  Eigen::Vector2d x =
      start ? *start : Eigen::Vector2d((uv.x() - in.cx_px) / in.fx_px, (uv.y() - in.cy_px) / in.fy_px);
  const Eigen::Vector4d fc = in.FocalAndCenter();
  const Jet f[4] = {Jet(fc[0]), Jet(fc[1]), Jet(fc[2]), Jet(fc[3])};
  std::vector<Jet> dist;
  for (double d : in.distortion) dist.emplace_back(d);
  auto residual = [&](const Eigen::Vector2d& p, Eigen::Matrix2d* j) -> std::optional<Eigen::Vector2d> {
    const Jet point[3] = {Jet(p.x(), 0), Jet(p.y(), 1), Jet(1.0)};
    Jet q[2];
    if (!ProjectPoint(f, dist.data(), static_cast<int>(dist.size()), point, q)) return std::nullopt;
    if (j) *j << q[0].v[0], q[0].v[1], q[1].v[0], q[1].v[1];
    return Eigen::Vector2d(q[0].a - uv.x(), q[1].a - uv.y());
  };
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix2d j;
    const auto r = residual(x, &j);
    if (!r) return std::nullopt;
    if (r->norm() < 1e-10) return x;
    if (std::abs(j.determinant()) < 1e-12) return std::nullopt;
    // A Newton step, halved until it reduces the error (strong distortion is far from linear).
    Eigen::Vector2d step = -j.inverse() * *r;
    bool reduced = false;
    for (int h = 0; h < 20 && !reduced; ++h, step *= 0.5) {
      const auto next = residual(x + step, nullptr);
      if (next && next->norm() < r->norm()) x += step, reduced = true;
    }
    if (!reduced) return r->norm() < 1e-6 ? std::optional<Eigen::Vector2d>(x) : std::nullopt;
  }
  return residual(x, nullptr) && residual(x, nullptr)->norm() < 1e-6 ? std::optional<Eigen::Vector2d>(x)
                                                                     : std::nullopt;
}

}  // namespace cellcal
