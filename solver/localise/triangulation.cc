// Implementation of the triangulation (see triangulation.h).
#include "solver/localise/triangulation.h"

#include <ceres/jet.h>
#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "problems/parallel.h"

namespace cellcal {
namespace {

using Jet = ceres::Jet<double, 9>;  // the point (3), then the camera pose's perturbation (6)

// One view linearised at a point: the predicted pixel, its Jacobians in the point and in the camera pose's
// perturbation, and the covariance of its error (pixels, plus the camera's part).
struct Linearised {
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> d_point;
  Eigen::Matrix<double, 2, 6> d_pose;
  Eigen::Matrix2d pixel_covariance, camera_covariance;
};

// uv of world point X in the camera (R' = Exp(theta) R, t' = t + dt): p_c = R^T Exp(-theta) (X - t - dt).
std::optional<Linearised> Linearise(const TriangulationView& v, const Eigen::Vector3d& x) {
  const Eigen::Matrix3d rt = v.world_from_camera.rotation.toRotationMatrix().transpose();
  const Eigen::Vector3d& t = v.world_from_camera.translation;
  Jet d[3], minus_theta[3], q[3];
  for (int i = 0; i < 3; ++i) {
    d[i] = Jet(x[i] - t[i], i) - Jet(0.0, 6 + i);
    minus_theta[i] = -Jet(0.0, 3 + i);
  }
  ceres::AngleAxisRotatePoint(minus_theta, d, q);
  Jet pc[3];
  for (int r = 0; r < 3; ++r) pc[r] = rt(r, 0) * q[0] + rt(r, 1) * q[1] + rt(r, 2) * q[2];
  const CameraIntrinsics& in = *v.intrinsics;
  const Eigen::Vector4d fc = in.FocalAndCenter();
  Jet fcj[4], dist[14], uv[2];
  for (int i = 0; i < 4; ++i) fcj[i] = Jet(fc[i]);
  const int n = static_cast<int>(in.distortion.size());
  for (int i = 0; i < n; ++i) dist[i] = Jet(in.distortion[i]);
  if (!ProjectPoint<Jet>(fcj, dist, n, pc, uv)) return std::nullopt;
  Linearised l;
  for (int r = 0; r < 2; ++r) {
    l.uv[r] = uv[r].a;
    l.d_point.row(r) = uv[r].v.head<3>().transpose();
    l.d_pose.row(r) = uv[r].v.tail<6>().transpose();
  }
  l.pixel_covariance = Eigen::Matrix2d::Identity() * v.pixel_sigma_px * v.pixel_sigma_px;
  l.camera_covariance = l.d_pose * v.pose_covariance * l.d_pose.transpose();
  return l;
}

// DLT over the views' undistorted normalised coordinates, each view's rows scaled to its pixel sigma.
std::optional<Eigen::Vector3d> LinearEstimate(const std::vector<TriangulationView>& views,
                                              const std::vector<int>& use) {
  Eigen::MatrixXd a(2 * use.size(), 4);
  int row = 0;
  for (int i : use) {
    const TriangulationView& v = views[i];
    const auto xy = UnprojectPixel(*v.intrinsics, v.uv_px);
    if (!xy) return std::nullopt;
    const Pose camera_from_world = v.world_from_camera.Inverse();
    Eigen::Matrix<double, 3, 4> p;
    p.leftCols<3>() = camera_from_world.rotation.toRotationMatrix();
    p.col(3) = camera_from_world.translation;
    const double w = v.intrinsics->fx_px / std::max(v.pixel_sigma_px, 1e-12);
    a.row(row++) = w * ((*xy)[0] * p.row(2) - p.row(0));
    a.row(row++) = w * ((*xy)[1] * p.row(2) - p.row(1));
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (!(std::abs(h[3]) > 1e-12 * h.head<3>().norm())) return std::nullopt;  // a point at infinity
  return Eigen::Vector3d(h.head<3>() / h[3]);
}

struct Fit {
  Eigen::Vector3d x;
  Eigen::Matrix3d information;    // sum of J^T W J
  std::vector<Linearised> views;  // per used view, at x
  std::vector<Eigen::Matrix2d> weights;
  int iterations = 0;
  bool ok = false;
};

// Weighted Gauss-Newton from `x`, step halving where the cost grows.
Fit Refine(const std::vector<TriangulationView>& views,
           const std::vector<int>& use,
           Eigen::Vector3d x,
           const TriangulationOptions& opt) {
  Fit fit;
  auto evaluate = [&](const Eigen::Vector3d& at, Fit* f, double* cost) {
    f->views.clear();
    f->weights.clear();
    f->information.setZero();
    *cost = 0;
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int i : use) {
      const auto l = Linearise(views[i], at);
      if (!l) return std::optional<Eigen::Vector3d>();
      Eigen::Matrix2d c = l->pixel_covariance;
      if (opt.weight_by_calibration) c += l->camera_covariance;
      const Eigen::Matrix2d w = c.inverse();
      const Eigen::Vector2d r = l->uv - views[i].uv_px;
      *cost += r.dot(w * r);
      f->information += l->d_point.transpose() * w * l->d_point;
      g += l->d_point.transpose() * w * r;
      f->views.push_back(*l);
      f->weights.push_back(w);
    }
    return std::optional<Eigen::Vector3d>(g);
  };
  double cost = 0;
  auto g = evaluate(x, &fit, &cost);
  if (!g) return fit;
  for (fit.iterations = 0; fit.iterations < opt.max_iterations; ++fit.iterations) {
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(fit.information);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return fit;
    Eigen::Vector3d step = -ldlt.solve(*g);
    bool moved = false;
    for (int half = 0; half < 30; ++half, step *= 0.5) {
      Fit trial;
      double trial_cost = 0;
      const auto tg = evaluate(x + step, &trial, &trial_cost);
      if (tg && trial_cost <= cost * (1 + 1e-12)) {
        x += step;
        cost = trial_cost;
        g = tg;
        trial.iterations = fit.iterations;
        fit = std::move(trial);
        moved = true;
        break;
      }
    }
    if (!moved || step.norm() < 1e-12 * (1.0 + x.norm())) break;
  }
  fit.x = x;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(fit.information);
  // Parallel rays: a direction the views do not determine.
  fit.ok = eig.eigenvalues()[0] > 1e-12 * eig.eigenvalues()[2] && eig.eigenvalues()[0] > 0;
  return fit;
}

// One view: the ray from the camera centre through its pixel.
void SetRay(const TriangulationView& v, int i, TriangulatedPoint* out) {
  out->status = TriangulatedPoint::Status::kRay;
  out->used = {i};
  out->position_m = v.world_from_camera.translation;
  const auto xy = UnprojectPixel(*v.intrinsics, v.uv_px);
  if (!xy) {
    out->status = TriangulatedPoint::Status::kFailed;
    out->message = "the pixel of camera " + v.camera + " is outside what its distortion model reaches";
    return;
  }
  out->direction = (v.world_from_camera.rotation * Eigen::Vector3d((*xy)[0], (*xy)[1], 1.0)).normalized();
}

// Leaves out each view of `use` in turn and returns the one whose absence fits best (-1: no subset fits).
int LeastFittingView(const std::vector<TriangulationView>& views,
                     const std::vector<int>& use,
                     const TriangulationOptions& opt) {
  double best = std::numeric_limits<double>::infinity();
  int worst = -1;
  for (size_t k = 0; k < use.size(); ++k) {
    std::vector<int> sub = use;
    sub.erase(sub.begin() + k);
    const auto s = LinearEstimate(views, sub);
    if (!s) continue;
    const Fit f = Refine(views, sub, *s, opt);
    if (!f.ok) continue;
    double chi2 = 0;
    for (size_t j = 0; j < sub.size(); ++j) {
      const Eigen::Vector2d r = f.views[j].uv - views[sub[j]].uv_px;
      chi2 += r.dot(f.weights[j] * r);
    }
    if (chi2 < best) best = chi2, worst = use[k];
  }
  return worst;
}

// The used views' errors against a fit.
struct FitErrors {
  double worst_error = -1, chi2 = 0, sum_sq_px = 0;  // sigmas^2, sigmas^2, px^2
  int worst = -1;                                    // the view of worst_error
};

// Every view's error against `fit`, in sigmas, into out->view_error_sigmas: the used ones in their weights,
// the gated ones in pixels plus cameras (infinity where they do not project).
FitErrors ViewErrors(const std::vector<TriangulationView>& views,
                     const std::vector<int>& use,
                     const Fit& fit,
                     TriangulatedPoint* out) {
  std::fill(out->view_error_sigmas.begin(), out->view_error_sigmas.end(),
            std::numeric_limits<double>::quiet_NaN());
  FitErrors e;
  for (size_t j = 0; j < use.size(); ++j) {
    const Eigen::Vector2d r = fit.views[j].uv - views[use[j]].uv_px;
    const double e2 = r.dot(fit.weights[j] * r);
    out->view_error_sigmas[use[j]] = std::sqrt(e2);
    e.chi2 += e2;
    e.sum_sq_px += r.squaredNorm();
    if (e2 > e.worst_error) e.worst_error = e2, e.worst = use[j];
  }
  for (int i : out->gated) {
    if (const auto l = Linearise(views[i], fit.x)) {
      Eigen::Matrix2d c = l->pixel_covariance + l->camera_covariance;
      const Eigen::Vector2d r = l->uv - views[i].uv_px;
      out->view_error_sigmas[i] = std::sqrt(r.dot(c.inverse() * r));
    } else {
      out->view_error_sigmas[i] = std::numeric_limits<double>::infinity();
    }
  }
  return e;
}

// The point of an accepted fit with its covariance; inconsistent when its two views disagree beyond the gate.
void SetPoint(const std::vector<TriangulationView>& views,
              const std::vector<int>& use,
              const Fit& fit,
              const FitErrors& e,
              double gate2,
              TriangulatedPoint* out) {
  out->used = use;
  out->position_m = fit.x;
  out->iterations = fit.iterations;
  out->rms_px = std::sqrt(e.sum_sq_px / (2.0 * use.size()));
  // Cov = H^-1 = sum_v A_v C_v A_v^T with A_v = H^-1 J_v^T W_v, C_v = pixels + cameras (+ their weights'
  // mismatch when the cameras are not in the weights).
  const Eigen::Matrix3d h_inv = fit.information.inverse();
  out->covariance_pixels_m2.setZero();
  out->covariance_cameras_m2.setZero();
  for (size_t j = 0; j < use.size(); ++j) {
    const Eigen::Matrix<double, 3, 2> a = h_inv * fit.views[j].d_point.transpose() * fit.weights[j];
    out->covariance_pixels_m2 += a * fit.views[j].pixel_covariance * a.transpose();
    out->covariance_cameras_m2 += a * fit.views[j].camera_covariance * a.transpose();
  }
  out->covariance_m2 = out->covariance_pixels_m2 + out->covariance_cameras_m2;
  // Two views that disagree: nothing tells which one is wrong.
  if (use.size() == 2 && e.chi2 > gate2) {
    out->status = TriangulatedPoint::Status::kInconsistent;
    out->message = "cameras " + views[use[0]].camera + " and " + views[use[1]].camera + " disagree by " +
                   std::to_string(std::sqrt(e.chi2)) + " sigmas and no third view tells which is wrong";
  } else {
    out->status = TriangulatedPoint::Status::kPoint;
  }
}

}  // namespace

const char* StatusName(TriangulatedPoint::Status status) {
  switch (status) {
    case TriangulatedPoint::Status::kPoint:
      return "point";
    case TriangulatedPoint::Status::kRay:
      return "ray";
    case TriangulatedPoint::Status::kInconsistent:
      return "inconsistent";
    case TriangulatedPoint::Status::kFailed:
      return "failed";
  }
  return "failed";
}

TriangulatedPoint TriangulatePoint(const std::vector<TriangulationView>& views,
                                   const TriangulationOptions& opt) {
  TriangulatedPoint out;
  out.view_error_sigmas.assign(views.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<int> use(views.size());
  for (size_t i = 0; i < views.size(); ++i) use[i] = static_cast<int>(i);
  if (views.size() == 1) {
    SetRay(views[0], 0, &out);
    return out;
  }
  while (true) {
    const auto start = LinearEstimate(views, use);
    Fit fit;
    if (start) fit = Refine(views, use, *start, opt);
    if (!fit.ok) {
      // A linear estimate behind a camera gives no projection there; the view-by-view fit tells which.
      const int worst = use.size() >= 3 ? LeastFittingView(views, use, opt) : -1;
      if (worst >= 0) {
        out.gated.push_back(worst);
        use.erase(std::find(use.begin(), use.end(), worst));
        continue;
      }
      out.status = TriangulatedPoint::Status::kFailed;
      out.used = use;
      out.message =
          "no point in front of every camera fits these views (parallel rays or a point behind a camera)";
      return out;
    }
    const FitErrors e = ViewErrors(views, use, fit, &out);
    const double gate2 = opt.gate_sigmas * opt.gate_sigmas;
    if (use.size() >= 3 && e.worst_error > gate2) {
      out.gated.push_back(e.worst);
      use.erase(std::find(use.begin(), use.end(), e.worst));
      continue;
    }
    SetPoint(views, use, fit, e, gate2, &out);
    return out;
  }
}

Matrix6d FlangeCameraCovariance(const Pose& world_from_flange,
                                const Pose& flange_from_camera,
                                const Matrix6d& hand_eye_covariance,
                                const Matrix6d& robot_covariance) {
  const Eigen::Matrix3d r = world_from_flange.rotation.toRotationMatrix();
  // Hand-eye, perturbed in the flange frame: theta_w = R theta_f, dt_w = R dt_f.
  Matrix6d a = Matrix6d::Zero();
  a.topLeftCorner<3, 3>() = r;
  a.bottomRightCorner<3, 3>() = r;
  // Flange pose perturbed on the right by [w; tau]: theta_w = R w, dt_w = R tau - R [t_fc]x w.
  const Eigen::Vector3d t = flange_from_camera.translation;
  Eigen::Matrix3d skew;
  skew << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  Matrix6d b = a;
  b.bottomLeftCorner<3, 3>() = -r * skew;
  return a * hand_eye_covariance * a.transpose() + b * robot_covariance * b.transpose();
}

Eigen::Matrix3d TriangulationBound(const std::vector<TriangulationView>& views,
                                   const Eigen::Vector3d& point_m,
                                   bool with_cameras) {
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  for (const TriangulationView& v : views) {
    const auto l = Linearise(v, point_m);
    if (!l) continue;
    Eigen::Matrix2d c = l->pixel_covariance;
    if (with_cameras) c += l->camera_covariance;
    information += l->d_point.transpose() * c.inverse() * l->d_point;
  }
  return information.inverse();
}

}  // namespace cellcal

namespace cellcal {

int Calibration::Find(const std::string& camera) const {
  for (size_t i = 0; i < cameras.size(); ++i)
    if (cameras[i].name == camera) return static_cast<int>(i);
  return -1;
}

std::vector<TriangulationView> ViewsOf(const Calibration& calibration,
                                       const std::vector<const Detection*>& group,
                                       const LocalisationOptions& options) {
  std::vector<TriangulationView> views;
  for (const Detection* d : group) {
    const CalibratedCamera& c = calibration.cameras[d->camera];
    TriangulationView v;
    v.camera = c.name;
    v.intrinsics = &c.intrinsics;
    v.uv_px = d->uv_px;
    v.pixel_sigma_px = options.pixel_noise_px ? *options.pixel_noise_px : c.pixel_noise_px;
    if (c.on_flange) {
      v.world_from_camera = *d->world_from_flange * c.mount_from_camera;
      v.pose_covariance = FlangeCameraCovariance(*d->world_from_flange, c.mount_from_camera, c.covariance,
                                                 calibration.robot_covariance);
    } else {
      v.world_from_camera = c.mount_from_camera;
      v.pose_covariance = c.covariance;
    }
    if (!options.camera_uncertainty) v.pose_covariance.setZero();
    views.push_back(v);
  }
  return views;
}

std::vector<LocalisedPoint> Localise(const Calibration& calibration,
                                     const std::vector<Detection>& detections,
                                     const LocalisationOptions& options) {
  std::map<std::pair<long, std::string>, std::vector<const Detection*>> groups;
  for (const Detection& d : detections) groups[{d.frame, d.id}].push_back(&d);
  std::vector<std::pair<const std::pair<long, std::string>*, const std::vector<const Detection*>*>> order;
  for (const auto& [key, group] : groups) order.emplace_back(&key, &group);
  std::vector<LocalisedPoint> out(order.size());
  ParallelFor(order.size(), options.threads, [&](size_t i) {
    const auto& group = *order[i].second;
    LocalisedPoint& p = out[i];
    p.id = order[i].first->second;
    p.frame = order[i].first->first;
    p.time_s = group.front()->time_s;
    const std::vector<TriangulationView> views = ViewsOf(calibration, group, options);
    for (const TriangulationView& v : views) p.cameras.push_back(v.camera);
    TriangulationOptions t = options.triangulation;
    t.weight_by_calibration = options.camera_uncertainty;
    p.point = TriangulatePoint(views, t);
  });
  return out;
}

}  // namespace cellcal
