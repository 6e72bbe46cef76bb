// Implementation of the closed-form building blocks (see closed_form.h).
#include "solver/closed_form.h"

#include <ceres/jet.h>
#include <ceres/rotation.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <set>

namespace cellcal {
namespace {

Pose FromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat r, t;
  rvec.convertTo(r, CV_64F);
  tvec.convertTo(t, CV_64F);
  return Pose(QuaternionFromRotationVector({r.at<double>(0), r.at<double>(1), r.at<double>(2)}),
              Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
}

// Levenberg-Marquardt on the reprojection error of one pose, from `start`, through the project's camera model
// (the same minimum as OpenCV's solvePnPRefineLM, without its matrix allocations per iteration). The pose
// moves as exp(dr) R, t + dt; derivatives by a 6-dimensional jet. A step that puts a point behind the camera
// is refused.
Pose RefinePose(const CameraIntrinsics& in,
                const std::vector<Eigen::Vector3d>& obj,
                const std::vector<Eigen::Vector2d>& img,
                Pose pose) {
  using J = ceres::Jet<double, 6>;
  const Eigen::Vector4d fc = in.FocalAndCenter();
  const int nd = static_cast<int>(in.distortion.size());
  const J fcj[4] = {J(fc[0]), J(fc[1]), J(fc[2]), J(fc[3])};
  J dist[14];
  for (int i = 0; i < nd; ++i) dist[i] = J(in.distortion[i]);
  const size_t n = obj.size();
  auto cost_of = [&](const Pose& p) {
    double sum = 0;
    for (size_t i = 0; i < n; ++i) {
      Eigen::Vector2d uv;
      if (!Project(in, p * obj[i], &uv)) return std::numeric_limits<double>::infinity();
      sum += (uv - img[i]).squaredNorm();
    }
    return sum;
  };
  double cost = cost_of(pose);
  double lambda = 1e-3;
  Eigen::MatrixXd jac(2 * n, 6);
  Eigen::VectorXd res(2 * n);
  for (int iteration = 0; iteration < 30 && std::isfinite(cost); ++iteration) {
    const J dr[3] = {J(0.0, 0), J(0.0, 1), J(0.0, 2)};
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d rotated = pose.rotation * obj[i];
      const J q[3] = {J(rotated.x()), J(rotated.y()), J(rotated.z())};
      J pc[3];
      ceres::AngleAxisRotatePoint(dr, q, pc);
      for (int k = 0; k < 3; ++k) pc[k] += J(pose.translation[k], 3 + k);
      J uv[2];
      if (!ProjectPoint(fcj, dist, nd, pc, uv)) return pose;
      for (int k = 0; k < 2; ++k) {
        res[2 * i + k] = uv[k].a - img[i][k];
        jac.row(2 * i + k) = uv[k].v.transpose();
      }
    }
    const Eigen::Matrix<double, 6, 6> jtj = jac.transpose() * jac;
    const Eigen::Matrix<double, 6, 1> g = jac.transpose() * res;
    bool improved = false;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      Eigen::Matrix<double, 6, 6> a = jtj;
      a.diagonal() *= 1.0 + lambda;
      const Eigen::Matrix<double, 6, 1> step = -a.ldlt().solve(g);
      Pose next(QuaternionFromRotationVector(step.head<3>()) * pose.rotation,
                pose.translation + step.tail<3>());
      const double next_cost = cost_of(next);
      if (next_cost < cost) {
        const double change = cost - next_cost;
        pose = next;
        cost = next_cost;
        lambda = std::max(lambda * 0.1, 1e-12);
        improved = true;
        if (change < 1e-12 * std::max(cost, 1e-12) || step.norm() < 1e-12) return pose;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return pose;
}

}  // namespace

double ReprojectionRms(const CameraIntrinsics& in,
                       const Pose& camera_from_group,
                       const std::vector<Eigen::Vector3d>& obj,
                       const std::vector<Eigen::Vector2d>& img) {
  double sum = 0;
  for (size_t i = 0; i < obj.size(); ++i) {
    Eigen::Vector2d uv;
    if (!Project(in, camera_from_group * obj[i], &uv)) return 1e9;
    sum += (uv - img[i]).squaredNorm();
  }
  return std::sqrt(sum / obj.size());
}

std::vector<std::pair<Pose, double>> SolvePnp(const CameraIntrinsics& in,
                                              const std::vector<Eigen::Vector3d>& obj,
                                              const std::vector<Eigen::Vector2d>& img,
                                              const InitOptions& opt) {
  std::vector<std::pair<Pose, double>> out;
  if (obj.size() < 4) return out;
  std::vector<cv::Point3d> op;
  std::vector<cv::Point2d> ip;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : obj) c += p;
  c /= obj.size();
  Eigen::MatrixXd centred(3, obj.size());
  for (size_t i = 0; i < obj.size(); ++i) {
    op.emplace_back(obj[i].x(), obj[i].y(), obj[i].z());
    ip.emplace_back(img[i].x(), img[i].y());
    centred.col(i) = obj[i] - c;
  }
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixXd>(centred).singularValues();
  const bool planar = sv[2] < 1e-4 * sv[0];
  const cv::Matx33d k(in.fx_px, 0, in.cx_px, 0, in.fy_px, in.cy_px, 0, 0, 1);
  const cv::Mat dist(in.distortion, true);
  // One method alone fails on some inputs (SQPnP on a few non-coplanar points under strong distortion, for
  // one): take the candidates of several and keep the best after refinement. On a planar target the
  // iterative method (OpenCV's old Levenberg-Marquardt from a homography, six times IPPE's cost) only finds
  // one of IPPE's again: it runs where their refined best does not explain the pixels.
  const std::vector<int> methods =
      planar ? std::vector<int>{cv::SOLVEPNP_IPPE, cv::SOLVEPNP_ITERATIVE}
             : std::vector<int>{cv::SOLVEPNP_SQPNP, cv::SOLVEPNP_EPNP, cv::SOLVEPNP_ITERATIVE};
  for (int method : methods) {
    if (planar && method == cv::SOLVEPNP_ITERATIVE &&
        std::any_of(out.begin(), out.end(), [&](const auto& s) { return s.second <= opt.planar_fit_rms_px; }))
      break;
    std::vector<cv::Mat> rvecs, tvecs;
    try {
      cv::solvePnPGeneric(op, ip, k, dist, rvecs, tvecs, false, static_cast<cv::SolvePnPMethod>(method));
    } catch (const cv::Exception&) {
      continue;
    }
    for (size_t i = 0; i < rvecs.size(); ++i) {
      const Pose start = FromRvecTvec(rvecs[i], tvecs[i]);
      if (!start.translation.allFinite() || !start.rotation.coeffs().allFinite()) continue;
      const Pose pose = RefinePose(in, obj, img, start);
      bool in_front = true;
      for (const auto& p : obj) in_front = in_front && (pose * p).z() > 0;
      if (in_front) out.emplace_back(pose, ReprojectionRms(in, pose, obj, img));
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  // The same minimum found by several methods counts once.
  std::vector<std::pair<Pose, double>> distinct;
  for (const auto& c : out) {
    bool dup = false;
    for (const auto& e : distinct)
      dup = dup || (RotationAngle(e.first.rotation.conjugate() * c.first.rotation) <
                        DegToRad(opt.same_solution_deg) &&
                    (e.first.translation - c.first.translation).norm() <
                        opt.same_solution_relative * std::max(1.0, e.first.translation.norm()));
    if (!dup) distinct.push_back(c);
  }
  out.swap(distinct);
  // Keep the planar flip only while it explains the pixels nearly as well.
  if (out.size() > 1 && out[1].second > opt.flip_rms_factor * out[0].second + opt.flip_rms_offset_px)
    out.resize(1);
  return out;
}

std::vector<std::pair<Pose, double>> SolveGroupPnp(const CameraIntrinsics& in,
                                                   double max_rms_px,
                                                   const std::vector<std::vector<Eigen::Vector3d>>& obj,
                                                   const std::vector<std::vector<Eigen::Vector2d>>& img,
                                                   const InitOptions& opt) {
  std::vector<Eigen::Vector3d> all_obj;
  std::vector<Eigen::Vector2d> all_img;
  for (size_t t = 0; t < obj.size(); ++t) {
    all_obj.insert(all_obj.end(), obj[t].begin(), obj[t].end());
    all_img.insert(all_img.end(), img[t].begin(), img[t].end());
  }
  auto good = [&](std::vector<std::pair<Pose, double>> s) {
    while (!s.empty() && s.back().second > max_rms_px) s.pop_back();
    return s;
  };
  auto sols = good(SolvePnp(in, all_obj, all_img, opt));
  if (!sols.empty() || obj.size() < 2) return sols;
  size_t best_count = 0;
  std::vector<size_t> best_set;
  for (size_t t = 0; t < obj.size(); ++t)
    for (const auto& cand : SolvePnp(in, obj[t], img[t], opt)) {
      std::vector<size_t> set;
      size_t count = 0;
      for (size_t u = 0; u < obj.size(); ++u)
        if (ReprojectionRms(in, cand.first, obj[u], img[u]) < max_rms_px)
          set.push_back(u), count += obj[u].size();
      if (count > best_count) best_count = count, best_set = set;
    }
  if (best_count < 4) return {};
  std::vector<Eigen::Vector3d> in_obj;
  std::vector<Eigen::Vector2d> in_img;
  for (size_t u : best_set) {
    in_obj.insert(in_obj.end(), obj[u].begin(), obj[u].end());
    in_img.insert(in_img.end(), img[u].begin(), img[u].end());
  }
  return good(SolvePnp(in, in_obj, in_img, opt));
}

bool ClosedFormHandEye(const std::vector<Pose>& base_from_gripper,
                       const std::vector<Pose>& camera_from_target,
                       Pose* x,
                       const InitOptions& opt) {
  std::vector<cv::Mat> rg, tg, rc, tc;
  const size_t stride = std::max<size_t>(1, base_from_gripper.size() / opt.hand_eye_max_poses);
  for (size_t i = 0; i < base_from_gripper.size(); i += stride) {
    cv::Mat r(3, 3, CV_64F), t(3, 1, CV_64F), r2(3, 3, CV_64F), t2(3, 1, CV_64F);
    const Eigen::Matrix3d a = base_from_gripper[i].rotation.toRotationMatrix(),
                          b = camera_from_target[i].rotation.toRotationMatrix();
    for (int u = 0; u < 3; ++u) {
      for (int v = 0; v < 3; ++v) r.at<double>(u, v) = a(u, v), r2.at<double>(u, v) = b(u, v);
      t.at<double>(u) = base_from_gripper[i].translation[u];
      t2.at<double>(u) = camera_from_target[i].translation[u];
    }
    rg.push_back(r), tg.push_back(t), rc.push_back(r2), tc.push_back(t2);
  }
  double best_spread = 1e300;
  bool found = false;
  for (auto method : {cv::CALIB_HAND_EYE_PARK, cv::CALIB_HAND_EYE_DANIILIDIS, cv::CALIB_HAND_EYE_HORAUD,
                      cv::CALIB_HAND_EYE_TSAI}) {
    cv::Mat r, t;
    try {
      cv::calibrateHandEye(rg, tg, rc, tc, r, t, method);
    } catch (const cv::Exception&) {
      continue;
    }
    if (r.empty() || !cv::checkRange(r) || !cv::checkRange(t)) continue;
    Eigen::Matrix3d rm;
    for (int u = 0; u < 3; ++u)
      for (int v = 0; v < 3; ++v) rm(u, v) = r.at<double>(u, v);
    const Pose cand(rm, Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
    std::vector<Pose> implied;
    for (size_t i = 0; i < base_from_gripper.size(); i += stride)
      implied.push_back(base_from_gripper[i] * cand * camera_from_target[i]);
    const Pose mean = RobustAveragePose(implied, opt);
    // A rotation of 0.1 rad weighs as 1 cm.
    double spread = 0;
    for (const Pose& p : implied)
      spread += (p.translation - mean.translation).squaredNorm() +
                0.01 * std::pow(RotationAngle(p.rotation.conjugate() * mean.rotation), 2);
    if (spread < best_spread) best_spread = spread, *x = cand, found = true;
  }
  return found;
}

std::string DegenerateMotion(const std::vector<Pose>& poses) {
  if (poses.size() < 2)
    return "it is seen in a single snapshot: take snapshots with the robot rotated about two different axes";
  double max_angle = 0;
  std::vector<Eigen::Vector3d> axes;
  for (size_t i = 1; i < poses.size(); ++i) {
    const Eigen::Vector3d rv =
        RotationVectorFromQuaternion(poses[0].rotation.conjugate() * poses[i].rotation);
    max_angle = std::max(max_angle, rv.norm());
    if (rv.norm() > DegToRad(1.0)) axes.push_back(rv.normalized());
  }
  if (max_angle < DegToRad(1.0))
    return "the robot only translated between snapshots (no rotation): rotate the flange about two different "
           "axes";
  for (const auto& a : axes)
    if (a.cross(axes[0]).norm() >= std::sin(DegToRad(5.0))) return "";
  const Eigen::Vector3d w = poses[0].rotation * axes[0];
  char buf[160];
  std::snprintf(
      buf, sizeof(buf),
      "all robot rotations were about one axis (%.2f, %.2f, %.2f in world): rotate about a second axis",
      w.x(), w.y(), w.z());
  return buf;
}

bool MotionPairsHandEye(const std::vector<Pose>& base_from_gripper,
                        const std::vector<Pose>& camera_from_target,
                        Pose* x,
                        const InitOptions& opt) {
  // Each pair of snapshots i < j gives A X = X B with A = G_i^-1 G_j and B = C_i C_j^-1. The rotation: the
  // one taking B's rotation vectors onto A's (Procrustes by SVD, which also takes two motions); then the
  // translation from (R_A - I) t = R t_B - t_A, stacked.
  const size_t n = base_from_gripper.size();
  if (n < 3 || camera_from_target.size() != n) return false;
  const size_t stride = std::max<size_t>(1, n / opt.hand_eye_max_poses);
  std::vector<std::pair<Pose, Pose>> pairs;
  for (size_t i = 0; i < n; i += stride)
    for (size_t j = i + stride; j < n; j += stride)
      pairs.emplace_back(base_from_gripper[i].Inverse() * base_from_gripper[j],
                         camera_from_target[i] * camera_from_target[j].Inverse());
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (const auto& [a, b] : pairs)
    h += RotationVectorFromQuaternion(b.rotation) * RotationVectorFromQuaternion(a.rotation).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.singularValues()(1) < 1e-9 * std::max(1.0, svd.singularValues()(0))) return false;
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  Eigen::MatrixXd lhs(3 * pairs.size(), 3);
  Eigen::VectorXd rhs(3 * pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) {
    const auto& [a, b] = pairs[k];
    lhs.block<3, 3>(3 * k, 0) = a.rotation.toRotationMatrix() - Eigen::Matrix3d::Identity();
    rhs.segment<3>(3 * k) = r * b.translation - a.translation;
  }
  const Eigen::Vector3d t = lhs.colPivHouseholderQr().solve(rhs);
  if (!t.allFinite() || !r.allFinite()) return false;
  *x = Pose(r, t);
  return true;
}

namespace {

// The motion pairs' closed form; OpenCV's four methods only where it fails. Those cost more than the rest of
// the initialisation (all pairs of snapshots, each through small cv::Mat products), and the bundle adjustment
// refines the start either way.
bool FastHandEye(const std::vector<Pose>& a, const std::vector<Pose>& b, Pose* x, const InitOptions& opt) {
  return MotionPairsHandEye(a, b, x, opt) || ClosedFormHandEye(a, b, x, opt);
}

}  // namespace

bool RansacHandEye(const std::vector<Pose>& base_from_gripper,
                   const std::vector<std::vector<Pose>>& camera_from_target,
                   Pose* x,
                   const InitOptions& opt) {
  const size_t n = base_from_gripper.size();
  const size_t min_snapshots = static_cast<size_t>(opt.min_hand_eye_snapshots);
  if (n < min_snapshots) return false;
  auto inliers_of = [&](const Pose& cand, std::vector<Pose>* chosen) {
    // The implied constant of each snapshot's best solution, and the snapshots that agree with their median.
    std::vector<Pose> implied;
    for (size_t i = 0; i < n; ++i) implied.push_back(base_from_gripper[i] * cand * camera_from_target[i][0]);
    const Pose centre = RobustAveragePose(implied, opt);
    std::vector<size_t> in;
    chosen->clear();
    for (size_t i = 0; i < n; ++i) {
      double best = 1e300;
      Pose pick;
      for (const Pose& m : camera_from_target[i]) {
        const Pose c = base_from_gripper[i] * cand * m;
        const double rot = RotationAngle(c.rotation.conjugate() * centre.rotation),
                     tr = (c.translation - centre.translation).norm();
        const double score = rot / DegToRad(opt.hand_eye_inlier_deg) + tr / opt.hand_eye_inlier_m;
        if (score < best) best = score, pick = m;
      }
      chosen->push_back(pick);
      if (best < 2.0) in.push_back(i);  // the two errors, each in units of its limit, sum below 2
    }
    return in;
  };
  uint64_t state = 0x2545F4914F6CDD1DULL;
  auto next = [&]() {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return state;
  };
  std::vector<size_t> best_in;
  std::vector<Pose> best_chosen;
  const int trials = n <= 8 ? opt.hand_eye_trials_few : opt.hand_eye_trials;
  for (int trial = -1; trial < trials; ++trial) {
    std::vector<Pose> a, b;
    if (trial < 0) {
      for (size_t i = 0; i < n; ++i) a.push_back(base_from_gripper[i]), b.push_back(camera_from_target[i][0]);
    } else {
      std::set<size_t> pick;
      while (pick.size() < min_snapshots) pick.insert(next() % n);
      for (size_t i : pick)
        a.push_back(base_from_gripper[i]),
            b.push_back(camera_from_target[i][next() % camera_from_target[i].size()]);
    }
    Pose cand;
    if (!FastHandEye(a, b, &cand, opt)) continue;
    std::vector<Pose> chosen;
    const auto in = inliers_of(cand, &chosen);
    if (in.size() > best_in.size()) best_in = in, best_chosen = chosen, *x = cand;
    if (best_in.size() == n) break;
  }
  if (best_in.size() < min_snapshots) return false;
  std::vector<Pose> a, b;
  for (size_t i : best_in) a.push_back(base_from_gripper[i]), b.push_back(best_chosen[i]);
  Pose refit;
  if (FastHandEye(a, b, &refit, opt)) *x = refit;
  return true;
}

Pose RobustAveragePose(const std::vector<Pose>& samples, const InitOptions& opt) {
  if (samples.empty()) return Pose::Identity();
  if (samples.size() == 1) return samples[0];
  const size_t n = samples.size(), stride = std::max<size_t>(1, n / opt.medoid_max_samples);
  size_t best = 0;
  double best_cost = 1e300;
  for (size_t i = 0; i < n; i += stride) {
    double cost = 0;
    for (size_t j = 0; j < n; j += stride)
      cost += RotationAngle(samples[i].rotation.conjugate() * samples[j].rotation);
    if (cost < best_cost) best_cost = cost, best = i;
  }
  const Eigen::Quaterniond centre = samples[best].rotation;
  std::vector<double> angles;
  for (const Pose& s : samples) angles.push_back(RotationAngle(centre.conjugate() * s.rotation));
  // Inlier scales from the closer quarter of the samples, so that up to about half may be outliers.
  std::vector<double> sorted = angles;
  std::nth_element(sorted.begin(), sorted.begin() + n / 4, sorted.end());
  const double rot_limit =
      std::max(opt.average_spread_factor * sorted[n / 4], DegToRad(opt.average_rotation_floor_deg));
  std::vector<size_t> inliers;
  for (size_t i = 0; i < n; ++i)
    if (angles[i] <= rot_limit) inliers.push_back(i);
  // Translation: component-wise median of the rotation inliers, then the samples near it.
  Eigen::Vector3d median;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> v;
    for (size_t i : inliers) v.push_back(samples[i].translation[a]);
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    median[a] = v[v.size() / 2];
  }
  std::vector<double> dist;
  for (size_t i : inliers) dist.push_back((samples[i].translation - median).norm());
  std::vector<double> ds = dist;
  std::nth_element(ds.begin(), ds.begin() + ds.size() / 4, ds.end());
  const double t_limit =
      std::max(opt.average_spread_factor * ds[ds.size() / 4], opt.average_translation_floor_m);
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (size_t j = 0; j < inliers.size(); ++j) {
    if (dist[j] > t_limit) continue;
    Eigen::Quaterniond q = samples[inliers[j]].rotation;
    if (q.coeffs().dot(centre.coeffs()) < 0) q.coeffs() *= -1;
    q_sum += q.coeffs();
    t_sum += samples[inliers[j]].translation;
    ++count;
  }
  if (count == 0) return Pose(centre, median);
  Eigen::Quaterniond q;
  q.coeffs() = q_sum.normalized();
  return Pose(q, t_sum / count);
}

Pose MeanPose(const std::vector<Pose>& samples) {
  if (samples.empty()) return Pose::Identity();
  Eigen::Vector4d q = Eigen::Vector4d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const Pose& s : samples) {
    Eigen::Vector4d c = s.rotation.coeffs();
    if (c.dot(samples[0].rotation.coeffs()) < 0) c = -c;
    q += c;
    t += s.translation;
  }
  Eigen::Quaterniond mean;
  mean.coeffs() = q.normalized();
  return Pose(mean, t / static_cast<double>(samples.size()));
}

std::vector<Pose> ReportedFlangePosesSeenBy(const CellProblem& cp, int camera) {
  std::set<int> snapshots;
  for (const Image& image : cp.images())
    if (image.camera == camera) snapshots.insert(image.snapshot);
  std::vector<Pose> poses;
  for (int k : snapshots)
    if (cp.dataset().snapshots[k].measured_world_from_flange)
      poses.push_back(*cp.dataset().snapshots[k].measured_world_from_flange);
  return poses;
}

}  // namespace cellcal
