// Known-answer tests of the noise model's closed forms (solver/noise.h): the per-frame part of a camera's
// noise measured from repeated detections of static corners is the pooled sample variance, computed here by
// hand for pixels scattered by known offsets; observations marked dropped are left out, too few repeats
// measure nothing, and the declared model caps it; the variance of a view and of the mean of n views follow
// their formulas.
#include "solver/noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace cellcal {
namespace {

constexpr double kD = 0.3;  // px: the scale of the scatter

// A fixed camera ("fixed") and an arm camera ("arm") see three points on the world in `snapshots` snapshots
// of one session. The fixed camera's detections of point p at snapshot k are its base pixel plus scale[p] *
// kD * offset[k], with offsets (+1, 0), (-1, 0), (0, +1), (0, -1) (zero mean over four snapshots); the arm
// camera's pixels move with the robot and are no repeats.
Dataset RepeatedViews(int snapshots, double declared_px = 1.0) {
  Dataset d;
  d.cell.sessions = {"s"};
  d.cell.robot.present = true;
  CameraIntrinsics in;
  in.width_px = 640, in.height_px = 480, in.fx_px = in.fy_px = 500, in.cx_px = 320, in.cy_px = 240;
  Camera fixed;
  fixed.name = "fixed";
  fixed.intrinsics = in;
  fixed.pixel_noise_px = declared_px;
  Camera arm = fixed;
  arm.name = "arm";
  arm.mount.kind = MountKind::kFlange;
  d.cell.cameras = {fixed, arm};
  Target t;
  t.name = "leds";
  t.geometry.kind = TargetKind::kPoints;
  t.geometry.points = {{0, {0, 0, 0}}, {1, {0.1, 0, 0}}, {2, {0, 0.1, 0.02}}};
  d.cell.targets = {t};
  const double scale[3] = {1, 2, 0};
  const Eigen::Vector2d offset[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (int k = 0; k < snapshots; ++k) {
    Snapshot s;
    s.id = k + 1;
    s.measured_world_from_flange = Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1 * k, 0, 0.5));
    d.snapshots.push_back(s);
    for (int p = 0; p < 3; ++p) {
      const Eigen::Vector2d px = Eigen::Vector2d(200 + 50 * p, 300 - 40 * p) + scale[p] * kD * offset[k % 4];
      d.observations.push_back({k, 0, 0, p, px.x(), px.y()});
      d.observations.push_back({k, 1, 0, p, 100 + 30.0 * k + 10 * p, 100 + 20.0 * k});
    }
  }
  return d;
}

NoiseModel Declared(const CellProblem& cp) { return NoiseModel::Declared(cp.cell()); }

TEST(FrameNoise, IsThePooledSampleVarianceOfRepeatedDetections) {
  const CellProblem cp(RepeatedViews(4));
  NoiseModel noise = Declared(cp);
  const std::vector<long> dof = MeasureFrameNoise(cp, {}, &noise);
  // Squares about each point's mean: 4 kD^2, 16 kD^2, 0; each point 2 (4 - 1) degrees of freedom.
  ASSERT_EQ(dof.size(), 2u);
  EXPECT_EQ(dof[0], 18);
  EXPECT_NEAR(noise.cameras[0].frame_px, kD * std::sqrt(20.0 / 18.0), 1e-12);
  // The arm camera has no static scene: nothing measured.
  EXPECT_EQ(dof[1], 0);
  EXPECT_EQ(noise.cameras[1].frame_px, 0.0);
}

TEST(FrameNoise, LeavesDroppedObservationsOut) {
  const CellProblem cp(RepeatedViews(4));
  std::vector<char> dropped(cp.num_observations(), 0);
  int marked = 0;
  for (int i = 0; i < cp.num_observations(); ++i) {
    const Observation& o = cp.observations()[i];
    if (o.snapshot == 3 && o.camera == 0 && o.point == 1) dropped[i] = 1, ++marked;
  }
  ASSERT_EQ(marked, 1);
  NoiseModel noise = Declared(cp);
  const std::vector<long> dof = MeasureFrameNoise(cp, dropped, &noise);
  // Point 1 keeps offsets 2 kD (1, 0), (-1, 0), (0, 1): mean (0, 2 kD / 3), squares 32 kD^2 / 3 on 4 degrees
  // of freedom; with points 0 and 2: 44 kD^2 / 3 on 16.
  EXPECT_EQ(dof[0], 16);
  EXPECT_NEAR(noise.cameras[0].frame_px, kD * std::sqrt(44.0 / 48.0), 1e-12);
}

TEST(FrameNoise, TooFewRepeatsMeasureNothing) {
  const CellProblem cp(RepeatedViews(2));  // 3 points x 2 (2 - 1) = 6 degrees of freedom, under 10
  NoiseModel noise = Declared(cp);
  noise.cameras[0].frame_px = 0.7;
  EXPECT_EQ(MeasureFrameNoise(cp, {}, &noise)[0], 6);
  EXPECT_EQ(noise.cameras[0].frame_px, 0.0);
}

TEST(FrameNoise, CannotExceedTheDeclaredWholeUnlessThePersistentPartIsEstimated) {
  const double declared = 0.1;  // below the scatter's kD sqrt(20 / 18)
  const CellProblem cp(RepeatedViews(4, declared));
  NoiseModel noise = Declared(cp);
  MeasureFrameNoise(cp, {}, &noise);
  EXPECT_EQ(noise.cameras[0].frame_px, declared);
  noise.cameras[0].static_persistent_px = 0.05;
  MeasureFrameNoise(cp, {}, &noise);
  EXPECT_NEAR(noise.cameras[0].frame_px, kD * std::sqrt(20.0 / 18.0), 1e-12);
}

// variance = base^2 + oblique^2 (w - 1); the mean of n static views persistent^2 + frame^2 / n, the
// persistent part sqrt(image^2 - frame^2) until estimated.
TEST(CameraNoise, ViewAndMeanVariancesFollowTheirFormulas) {
  CameraNoise n;
  n.image_px = 0.5, n.oblique_px = 0.2, n.frame_px = 0.3;
  EXPECT_NEAR(n.ViewVariance(1.0), 0.25, 1e-15);
  EXPECT_NEAR(n.ViewVariance(4.0), 0.25 + 0.04 * 3, 1e-15);
  EXPECT_NEAR(n.persistent_px(), 0.4, 1e-15);
  EXPECT_NEAR(n.MeanVariance(1), n.ViewVariance(1.0), 1e-15);  // one view is a view of its own
  EXPECT_NEAR(n.MeanVariance(4), 0.16 + 0.09 / 4, 1e-15);
  n.static_persistent_px = 0.1;
  n.static_oblique_px = 0.5;
  EXPECT_NEAR(n.MeanVariance(1, 2.0), 0.01 + 0.25 + 0.09, 1e-15);
  EXPECT_NEAR(n.MeanVariance(9, 1.0), 0.01 + 0.01, 1e-15);
}

TEST(CameraNoise, ForeshorteningIsOneOverCosineSquaredFlooredAtTheMinimumCosine) {
  NoiseModel m;
  EXPECT_EQ(m.Foreshortening(0.5), 1.0);  // the declared model has no obliquity
  m.obliquity = true;
  EXPECT_NEAR(m.Foreshortening(0.5), 4.0, 1e-15);
  EXPECT_NEAR(m.Foreshortening(-0.5), 4.0, 1e-15);
  EXPECT_NEAR(m.Foreshortening(0.01), 1.0 / (kMinObliquityCosine * kMinObliquityCosine), 1e-12);
}

}  // namespace
}  // namespace cellcal
