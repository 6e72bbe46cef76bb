// Implementation of the trajectory smoother (see trajectory_smoother.h).
#include "solver/localise/trajectory_smoother.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <map>

#include "problems/errors.h"

namespace cellcal {

std::vector<SmoothedPoint> SmoothTrajectory(const std::vector<LocalisedPoint>& points,
                                            const SmootherOptions& opt) {
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  std::map<std::string, std::vector<const LocalisedPoint*>> tracks;
  for (const LocalisedPoint& p : points)
    if (p.point.status == TriangulatedPoint::Status::kPoint) tracks[p.id].push_back(&p);
  std::vector<SmoothedPoint> out;
  const double q = opt.acceleration_sigma_m_s2 * opt.acceleration_sigma_m_s2;
  for (auto& [id, track] : tracks) {
    std::sort(track.begin(), track.end(), [](auto* a, auto* b) { return a->time_s < b->time_s; });
    const size_t n = track.size();
    std::vector<Vector6> x_pred(n), x_filt(n);
    std::vector<Matrix6> p_pred(n), p_filt(n), f(n);
    Eigen::Matrix<double, 3, 6> h = Eigen::Matrix<double, 3, 6>::Zero();
    h.leftCols<3>().setIdentity();
    for (size_t k = 0; k < n; ++k) {
      const TriangulatedPoint& m = track[k]->point;
      if (k == 0) {
        x_pred[0] << m.position_m, Eigen::Vector3d::Zero();
        p_pred[0] = Matrix6::Zero();
        p_pred[0].topLeftCorner<3, 3>() = m.covariance_pixels_m2 * 1e6;  // the first measurement decides
        p_pred[0].bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * 100.0;  // (10 m/s)^2
        f[0].setIdentity();
      } else {
        const double dt = track[k]->time_s - track[k - 1]->time_s;
        if (!(dt > 0))
          throw InputError("smoothing " + id + ": frames " + std::to_string(track[k - 1]->frame) + " and " +
                           std::to_string(track[k]->frame) + " have the same time; times must increase");
        f[k].setIdentity();
        f[k].topRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * dt;
        Matrix6 qk = Matrix6::Zero();
        qk.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * q * dt * dt * dt * dt / 4;
        qk.topRightCorner<3, 3>() = qk.bottomLeftCorner<3, 3>() =
            Eigen::Matrix3d::Identity() * q * dt * dt * dt / 2;
        qk.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * q * dt * dt;
        x_pred[k] = f[k] * x_filt[k - 1];
        p_pred[k] = f[k] * p_filt[k - 1] * f[k].transpose() + qk;
      }
      const Eigen::Matrix3d s = h * p_pred[k] * h.transpose() + m.covariance_pixels_m2;
      const Eigen::Matrix<double, 6, 3> gain = p_pred[k] * h.transpose() * s.inverse();
      x_filt[k] = x_pred[k] + gain * (m.position_m - h * x_pred[k]);
      p_filt[k] = (Matrix6::Identity() - gain * h) * p_pred[k];
      p_filt[k] = 0.5 * (p_filt[k] + p_filt[k].transpose());
    }
    std::vector<Vector6> x_s(n);
    std::vector<Matrix6> p_s(n);
    x_s[n - 1] = x_filt[n - 1], p_s[n - 1] = p_filt[n - 1];
    for (size_t k = n - 1; k-- > 0;) {
      const Matrix6 c = p_filt[k] * f[k + 1].transpose() * p_pred[k + 1].inverse();
      x_s[k] = x_filt[k] + c * (x_s[k + 1] - x_pred[k + 1]);
      p_s[k] = p_filt[k] + c * (p_s[k + 1] - p_pred[k + 1]) * c.transpose();
    }
    for (size_t k = 0; k < n; ++k) {
      SmoothedPoint sp;
      sp.id = id;
      sp.frame = track[k]->frame;
      sp.time_s = track[k]->time_s;
      sp.position_m = x_s[k].head<3>();
      sp.velocity_m_s = x_s[k].tail<3>();
      sp.covariance_m2 = p_s[k].topLeftCorner<3, 3>() + track[k]->point.covariance_cameras_m2;
      out.push_back(sp);
    }
  }
  return out;
}

}  // namespace cellcal
