// Tests of the triangulation (solver/localise/triangulation.h): exact recovery without noise through strong
// distortion, the pixel part of the covariance against a numeric linearisation through OpenCV's own
// projection, the cameras' part against finite differences of the estimator, the flange camera's covariance
// against finite differences of the pose chain, gating, rays and inconsistent pairs.
#include "solver/localise/triangulation.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include "problems/random.h"
#include "solver/localise/ball_tracking.h"

namespace cellcal {
namespace {

struct Rig {
  std::vector<CameraIntrinsics> intrinsics;
  std::vector<Pose> poses;  // world_from_camera
};

// Four of the report's cameras around a point near (0, 0, 0.8) m.
Rig MakeRig() {
  Rig rig;
  const Eigen::Vector3d target(0, 0, 0.8);
  const std::vector<Eigen::Vector3d> at = {
      {2.0, -1.0, 1.5}, {-1.8, -1.4, 1.4}, {0.3, 2.2, 1.7}, {1.5, 1.6, 0.6}};
  for (const Eigen::Vector3d& p : at) {
    rig.intrinsics.push_back(ReportCamera());
    rig.poses.push_back(LookAt(p, target, Eigen::Vector3d(0, 0, 1)));
  }
  return rig;
}

std::vector<TriangulationView> ViewsOfPoint(const Rig& rig, const Eigen::Vector3d& x, int cameras) {
  std::vector<TriangulationView> views;
  for (int c = 0; c < cameras; ++c) {
    TriangulationView v;
    v.camera = "cam_" + std::to_string(c);
    v.intrinsics = &rig.intrinsics[c];
    v.world_from_camera = rig.poses[c];
    v.pixel_sigma_px = 0.5 + 0.25 * c;
    EXPECT_TRUE(Project(rig.intrinsics[c], rig.poses[c].Inverse() * x, &v.uv_px));
    views.push_back(v);
  }
  return views;
}

// uv through OpenCV's projectPoints, independent of the project's model.
Eigen::Vector2d OpenCvProject(const CameraIntrinsics& in,
                              const Pose& world_from_camera,
                              const Eigen::Vector3d& x) {
  const Pose cw = world_from_camera.Inverse();
  const Eigen::Vector3d rv = RotationVectorFromQuaternion(cw.rotation);
  const cv::Mat k = (cv::Mat_<double>(3, 3) << in.fx_px, 0, in.cx_px, 0, in.fy_px, in.cy_px, 0, 0, 1);
  std::vector<cv::Point3d> pts = {{x.x(), x.y(), x.z()}};
  std::vector<cv::Point2d> uv;
  cv::projectPoints(pts, cv::Vec3d(rv.x(), rv.y(), rv.z()),
                    cv::Vec3d(cw.translation.x(), cw.translation.y(), cw.translation.z()), k, in.distortion,
                    uv);
  return Eigen::Vector2d(uv[0].x, uv[0].y);
}

TEST(Triangulation, RecoversAPointExactlyWithoutNoiseThroughStrongDistortion) {
  const Rig rig = MakeRig();
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.1, -0.2, 0.9), Eigen::Vector3d(-0.4, 0.3, 0.5)}) {
    for (int cameras = 2; cameras <= 4; ++cameras) {
      const TriangulatedPoint p = TriangulatePoint(ViewsOfPoint(rig, x, cameras));
      ASSERT_EQ(p.status, TriangulatedPoint::Status::kPoint) << p.message;
      EXPECT_LT((p.position_m - x).norm(), 1e-9);
      EXPECT_LT(p.rms_px, 1e-6);
      EXPECT_EQ(static_cast<int>(p.used.size()), cameras);
      EXPECT_TRUE(p.gated.empty());
    }
  }
}

TEST(Triangulation, PixelCovarianceIsTheInverseInformationOfOpenCvsProjection) {
  const Rig rig = MakeRig();
  const Eigen::Vector3d x(0.2, 0.1, 0.7);
  const auto views = ViewsOfPoint(rig, x, 3);
  const TriangulatedPoint p = TriangulatePoint(views);
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  for (const TriangulationView& v : views) {
    Eigen::Matrix<double, 2, 3> j;
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6;
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(k) * h;
      j.col(k) = (OpenCvProject(*v.intrinsics, v.world_from_camera, x + e) -
                  OpenCvProject(*v.intrinsics, v.world_from_camera, x - e)) /
                 (2 * h);
    }
    information += j.transpose() * j / (v.pixel_sigma_px * v.pixel_sigma_px);
  }
  const Eigen::Matrix3d expected = information.inverse();
  EXPECT_LT((p.covariance_pixels_m2 - expected).norm(), 1e-5 * expected.norm());
  EXPECT_LT(p.covariance_cameras_m2.norm(), 1e-20);  // exact cameras
}

TEST(Triangulation, CameraCovarianceIsTheEstimatorsSensitivityToThePoses) {
  const Rig rig = MakeRig();
  const Eigen::Vector3d x(-0.1, 0.2, 0.85);
  auto views = ViewsOfPoint(rig, x, 3);
  Rng rng(7);
  for (TriangulationView& v : views) {
    Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero();
    for (int i = 0; i < 6; ++i)
      for (int k = 0; k < 6; ++k) a(i, k) = rng.Normal() * (i < 3 ? 1e-3 : 2e-3);
    v.pose_covariance = a * a.transpose();
  }
  for (const bool weighted : {false, true}) {
    TriangulationOptions opt;
    opt.weight_by_calibration = weighted;
    const TriangulatedPoint p = TriangulatePoint(views, opt);
    ASSERT_EQ(p.status, TriangulatedPoint::Status::kPoint);
    // dX/d(pose) by moving each camera along each axis of the convention (R' = Exp(theta) R, t' = t + dt)
    // and triangulating the unchanged pixels again.
    Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
    for (size_t c = 0; c < views.size(); ++c) {
      Eigen::Matrix<double, 3, 6> d;
      for (int k = 0; k < 6; ++k) {
        const double h = 1e-6;
        Eigen::Vector3d x_at[2];
        for (int s = 0; s < 2; ++s) {
          auto moved = views;
          Vector6d delta = Vector6d::Zero();
          delta[k] = s == 0 ? h : -h;
          Pose& pose = moved[c].world_from_camera;
          pose = Pose(QuaternionFromRotationVector(delta.head<3>()) * pose.rotation,
                      pose.translation + delta.tail<3>());
          x_at[s] = TriangulatePoint(moved, opt).position_m;
        }
        d.col(k) = (x_at[0] - x_at[1]) / (2 * h);
      }
      expected += d * views[c].pose_covariance * d.transpose();
    }
    EXPECT_LT((p.covariance_cameras_m2 - expected).norm(), 1e-4 * expected.norm()) << "weighted " << weighted;
    EXPECT_LT((p.covariance_m2 - p.covariance_pixels_m2 - p.covariance_cameras_m2).norm(),
              1e-12 * p.covariance_m2.norm());
  }
}

TEST(Triangulation, FlangeCameraCovarianceFollowsThePoseChain) {
  const Pose world_from_flange(QuaternionFromRotationVector(Eigen::Vector3d(0.3, -1.1, 0.4)),
                               Eigen::Vector3d(0.5, 0.2, 0.9));
  const Pose flange_from_camera(QuaternionFromRotationVector(Eigen::Vector3d(0.0, 0.2, 1.57)),
                                Eigen::Vector3d(0.06, -0.05, 0.08));
  const Pose base = world_from_flange * flange_from_camera;
  // The world-frame error [rotvec(R' R^-1); t' - t] of world_from_camera per perturbation of each input.
  auto error = [&](const Pose& p) {
    Vector6d e;
    e.head<3>() = RotationVectorFromQuaternion(p.rotation * base.rotation.conjugate());
    e.tail<3>() = p.translation - base.translation;
    return e;
  };
  Eigen::Matrix<double, 6, 6> d_hand_eye, d_robot;
  for (int k = 0; k < 6; ++k) {
    const double h = 1e-7;
    Vector6d delta = Vector6d::Zero();
    delta[k] = h;
    const Pose he(QuaternionFromRotationVector(delta.head<3>()) * flange_from_camera.rotation,
                  flange_from_camera.translation + delta.tail<3>());
    d_hand_eye.col(k) = error(world_from_flange * he) / h;
    d_robot.col(k) = error(world_from_flange * ExpPose(delta) * flange_from_camera) / h;
  }
  Matrix6d he_cov = Matrix6d::Zero(), robot_cov = Matrix6d::Zero();
  he_cov.diagonal() << 1e-6, 2e-6, 3e-6, 1e-8, 4e-8, 9e-8;
  robot_cov.diagonal() << 3e-8, 3e-8, 3e-8, 1e-8, 1e-8, 1e-8;
  const Matrix6d expected =
      d_hand_eye * he_cov * d_hand_eye.transpose() + d_robot * robot_cov * d_robot.transpose();
  const Matrix6d got = FlangeCameraCovariance(world_from_flange, flange_from_camera, he_cov, robot_cov);
  EXPECT_LT((got - expected).norm(), 1e-5 * expected.norm());
}

TEST(Triangulation, AnInconsistentViewIsLeftOutAndNamed) {
  const Rig rig = MakeRig();
  const Eigen::Vector3d x(0.0, 0.1, 0.8);
  auto views = ViewsOfPoint(rig, x, 4);
  views[2].uv_px += Eigen::Vector2d(25, -10);
  const TriangulatedPoint p = TriangulatePoint(views);
  ASSERT_EQ(p.status, TriangulatedPoint::Status::kPoint);
  ASSERT_EQ(p.gated.size(), 1u);
  EXPECT_EQ(p.gated[0], 2);
  EXPECT_GT(p.view_error_sigmas[2], 5.0);
  EXPECT_LT((p.position_m - x).norm(), 1e-9);
  // Within the gate, nothing is left out.
  views = ViewsOfPoint(rig, x, 4);
  views[2].uv_px += Eigen::Vector2d(0.5, 0);
  EXPECT_TRUE(TriangulatePoint(views).gated.empty());
}

TEST(Triangulation, TwoViewsThatDisagreeAreFlaggedNotGated) {
  const Rig rig = MakeRig();
  auto views = ViewsOfPoint(rig, Eigen::Vector3d(0.0, 0.1, 0.8), 2);
  views[1].uv_px += Eigen::Vector2d(0, 30);
  const TriangulatedPoint p = TriangulatePoint(views);
  EXPECT_EQ(p.status, TriangulatedPoint::Status::kInconsistent);
  EXPECT_TRUE(p.gated.empty());
  EXPECT_NE(p.message.find("cam_0 and cam_1"), std::string::npos) << p.message;
}

TEST(Triangulation, OneViewIsARayThroughThePoint) {
  const Rig rig = MakeRig();
  const Eigen::Vector3d x(0.3, -0.1, 0.6);
  const TriangulatedPoint p = TriangulatePoint(ViewsOfPoint(rig, x, 1));
  ASSERT_EQ(p.status, TriangulatedPoint::Status::kRay);
  EXPECT_LT((p.position_m - rig.poses[0].translation).norm(), 1e-12);
  EXPECT_NEAR(p.direction.norm(), 1.0, 1e-12);
  EXPECT_LT(p.direction.cross(x - p.position_m).norm(), 1e-9);
  EXPECT_GT(p.direction.dot(x - p.position_m), 0);
}

TEST(Triangulation, ParallelViewsFail) {
  Rig rig = MakeRig();
  rig.poses[1] = rig.poses[0];
  const TriangulatedPoint p = TriangulatePoint(ViewsOfPoint(rig, Eigen::Vector3d(0.0, 0.0, 0.8), 2));
  EXPECT_EQ(p.status, TriangulatedPoint::Status::kFailed);
  EXPECT_FALSE(p.message.empty());
}

}  // namespace
}  // namespace cellcal
