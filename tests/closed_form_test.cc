// Known-answer tests of the closed forms that start a solve (solver/closed_form.h): PnP of exact synthetic
// pixels (made here by the pinhole formula, not by the project's camera model) returns the pose they were
// made with; hand-eye from exact robot and camera poses returns the transform they were made with, also under
// outliers and planar flips; the pose averages return the centre of samples placed symmetrically around it;
// degenerate inputs are refused with the documented reason.
#include "solver/closed_form.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace cellcal {
namespace {

// Tight enough that a solution from a wrong minimum, or an unrefined one, fails.
constexpr double kExactRad = 1e-8, kExactM = 1e-8;

Pose RotVec(double x, double y, double z, const Eigen::Vector3d& t = Eigen::Vector3d::Zero()) {
  return Pose(QuaternionFromRotationVector({x, y, z}), t);
}

void ExpectPoseEq(const Pose& got, const Pose& want, double rad, double m, const std::string& what) {
  EXPECT_LE(RotationAngle(got.rotation.conjugate() * want.rotation), rad) << what;
  EXPECT_LE((got.translation - want.translation).norm(), m) << what;
}

CameraIntrinsics Pinhole() {
  CameraIntrinsics in;
  in.width_px = 1280, in.height_px = 960;
  in.fx_px = 1000, in.fy_px = 990, in.cx_px = 640, in.cy_px = 480;
  return in;
}

// u = fx x / z + cx, v = fy y / z + cy: independent of the code under test.
std::vector<Eigen::Vector2d> PinholePixels(const CameraIntrinsics& in,
                                           const Pose& camera_from_points,
                                           const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector2d> px;
  for (const auto& p : points) {
    const Eigen::Vector3d c = camera_from_points * p;
    px.emplace_back(in.fx_px * c.x() / c.z() + in.cx_px, in.fy_px * c.y() / c.z() + in.cy_px);
  }
  return px;
}

std::vector<Eigen::Vector3d> Grid(int cols, int rows, double square_m, const Eigen::Vector3d& origin) {
  std::vector<Eigen::Vector3d> g;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) g.push_back(origin + Eigen::Vector3d(c * square_m, r * square_m, 0));
  return g;
}

TEST(ClosedFormPnp, NonPlanarPointsGiveThePoseTheirPixelsWereMadeWith) {
  const std::vector<Eigen::Vector3d> points = {
      {0, 0, 0},         {0.1, 0, 0.02},      {0, 0.1, -0.03},      {0.1, 0.1, 0.05},
      {0.05, 0.02, 0.1}, {-0.04, 0.07, 0.04}, {0.08, -0.05, -0.02}, {-0.06, -0.03, 0.07}};
  const Pose truth = RotVec(0.3, -0.5, 0.2, {0.05, -0.02, 0.6});
  const CameraIntrinsics in = Pinhole();
  const auto sols = SolvePnp(in, points, PinholePixels(in, truth, points));
  ASSERT_FALSE(sols.empty());
  ExpectPoseEq(sols[0].first, truth, kExactRad, kExactM, "best solution");
  EXPECT_LT(sols[0].second, 1e-6);
}

TEST(ClosedFormPnp, PlanarTargetSeenObliquelyGivesTheTruePoseFirst) {
  const std::vector<Eigen::Vector3d> board = Grid(6, 5, 0.03, {-0.075, -0.06, 0});
  const Pose truth = RotVec(DegToRad(35), DegToRad(-20), DegToRad(10), {0.02, 0.01, 0.5});
  const CameraIntrinsics in = Pinhole();
  const auto sols = SolvePnp(in, board, PinholePixels(in, truth, board));
  ASSERT_FALSE(sols.empty());
  ASSERT_LE(sols.size(), 2u);  // IPPE has two minima for a plane; several methods finding one count once
  ExpectPoseEq(sols[0].first, truth, kExactRad, kExactM, "best solution");
  const InitOptions opt;
  for (const auto& s : sols) {
    for (const auto& p : board) EXPECT_GT((s.first * p).z(), 0) << "every point in front of the camera";
    // The flip is kept only while it explains the pixels nearly as well (closed_form.h).
    EXPECT_LE(s.second, opt.flip_rms_factor * sols[0].second + opt.flip_rms_offset_px);
  }
}

TEST(ClosedFormPnp, FewerThanFourPointsAreRefused) {
  const std::vector<Eigen::Vector3d> three = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}};
  const Pose truth = RotVec(0.1, 0.2, 0.3, {0, 0, 0.5});
  const CameraIntrinsics in = Pinhole();
  EXPECT_TRUE(SolvePnp(in, three, PinholePixels(in, truth, three)).empty());
}

TEST(ClosedFormPnp, ReprojectionRmsIsTheRootMeanSquareOfThePixelOffsets) {
  const std::vector<Eigen::Vector3d> points = Grid(3, 2, 0.05, {0, 0, 0});
  const Pose pose = RotVec(0.1, -0.1, 0.05, {0, 0, 0.4});
  const CameraIntrinsics in = Pinhole();
  std::vector<Eigen::Vector2d> px = PinholePixels(in, pose, points);
  // Offsets of length 3, 4, 5, 3, 4, 5 px: RMS sqrt((9 + 16 + 25) * 2 / 6) = sqrt(50 / 3).
  const Eigen::Vector2d offsets[3] = {{3, 0}, {0, -4}, {3, 4}};
  for (size_t i = 0; i < px.size(); ++i) px[i] += offsets[i % 3];
  EXPECT_NEAR(ReprojectionRms(in, pose, points, px), std::sqrt(50.0 / 3.0), 1e-9);
  // A point behind the camera: the documented 1e9.
  EXPECT_EQ(ReprojectionRms(in, RotVec(0, 0, 0, {0, 0, -0.4}), points, px), 1e9);
}

// A group of three targets, one of whose pixels were made with a pose 20 degrees off (a swapped id): the
// largest consistent set gives the true pose.
TEST(ClosedFormPnp, GroupPnpKeepsTheLargestConsistentSetOfTargets) {
  const CameraIntrinsics in = Pinhole();
  const Pose truth = RotVec(DegToRad(20), DegToRad(15), 0, {0, 0, 0.8});
  const Pose wrong = RotVec(DegToRad(20), DegToRad(35), 0, {0, 0, 0.8});
  std::vector<std::vector<Eigen::Vector3d>> points = {Grid(4, 4, 0.02, {-0.15, -0.05, 0}),
                                                      Grid(4, 4, 0.02, {0.05, -0.05, 0}),
                                                      Grid(4, 4, 0.02, {-0.05, 0.08, 0})};
  std::vector<std::vector<Eigen::Vector2d>> pixels = {PinholePixels(in, truth, points[0]),
                                                      PinholePixels(in, truth, points[1]),
                                                      PinholePixels(in, wrong, points[2])};
  const auto sols = SolveGroupPnp(in, 3.0, points, pixels);
  ASSERT_FALSE(sols.empty());
  ExpectPoseEq(sols[0].first, truth, kExactRad, kExactM, "group pose");
  EXPECT_LT(sols[0].second, 1e-6);
  // The wrong target alone can explain only its own 16 points: fewer than the two consistent ones.
  EXPECT_GT(ReprojectionRms(in, sols[0].first, points[2], pixels[2]), 3.0);
}

// Robot poses with rotations about several axes, a hand-eye and a static target; the camera's view of the
// target follows from base_from_gripper * X * camera_from_target = world_from_target.
struct HandEyeCase {
  Pose x = RotVec(0.2, -0.4, 1.1, {0.03, -0.05, 0.12});
  Pose world_from_target = RotVec(0.1, 3.0, 0.05, {0.6, 0.1, 0.02});
  std::vector<Pose> base_from_gripper, camera_from_target;
  explicit HandEyeCase(int n) {
    for (int i = 0; i < n; ++i) {
      const double a = 0.4 * std::sin(1.7 * i + 0.3), b = 0.35 * std::cos(1.1 * i),
                   c = 0.5 * std::sin(0.6 * i);
      const Pose bg = RotVec(a, b, c + 3.0, {0.5 + 0.1 * std::sin(i), 0.1 * std::cos(2.0 * i), 0.5});
      base_from_gripper.push_back(bg);
      camera_from_target.push_back(x.Inverse() * bg.Inverse() * world_from_target);
    }
  }
};

TEST(ClosedFormHandEye, ExactPosesGiveTheTrueTransform) {
  const HandEyeCase c(8);
  Pose x;
  ASSERT_TRUE(ClosedFormHandEye(c.base_from_gripper, c.camera_from_target, &x));
  ExpectPoseEq(x, c.x, 1e-7, 1e-7, "hand-eye");
}

TEST(ClosedFormHandEye, MotionPairsGiveTheTrueTransformFromThreeSnapshotsOn) {
  for (int n : {3, 8}) {
    const HandEyeCase c(n);
    Pose x;
    ASSERT_TRUE(MotionPairsHandEye(c.base_from_gripper, c.camera_from_target, &x)) << n;
    ExpectPoseEq(x, c.x, 1e-9, 1e-9, "hand-eye from motion pairs");
  }
}

TEST(ClosedFormHandEye, MotionPairsRefuseRotationsAboutOneAxis) {
  const Pose x = RotVec(0.2, -0.4, 1.1, {0.03, -0.05, 0.12}),
             world_from_target = RotVec(0, 0, 0, {0.6, 0.1, 0});
  std::vector<Pose> g, c;
  for (int i = 0; i < 5; ++i) {
    g.push_back(RotVec(0, 0, 0.3 * i, {0.5, 0.1 * i, 0.5}));
    c.push_back(x.Inverse() * g.back().Inverse() * world_from_target);
  }
  Pose out;
  EXPECT_FALSE(MotionPairsHandEye(g, c, &out));
  EXPECT_FALSE(MotionPairsHandEye({g[0], g[1]}, {c[0], c[1]}, &out)) << "two snapshots are one motion";
}

// Two snapshots whose best PnP solution is a flip (the true one second) and one whose only solution is wrong:
// RANSAC finds the inliers, picks each one's consistent solution and refits to the truth.
TEST(ClosedFormHandEye, RansacIgnoresOutliersAndPicksTheConsistentFlip) {
  const HandEyeCase c(10);
  std::vector<std::vector<Pose>> solutions;
  for (const Pose& m : c.camera_from_target) solutions.push_back({m});
  const Pose flip = RotVec(DegToRad(30), 0, 0);
  solutions[2] = {c.camera_from_target[2] * flip, c.camera_from_target[2]};
  solutions[5] = {c.camera_from_target[5] * flip, c.camera_from_target[5]};
  solutions[7] = {RotVec(0, DegToRad(25), 0, {0.05, 0, 0}) * c.camera_from_target[7]};
  Pose x;
  ASSERT_TRUE(RansacHandEye(c.base_from_gripper, solutions, &x));
  ExpectPoseEq(x, c.x, 1e-7, 1e-7, "robust hand-eye");
}

TEST(ClosedFormHandEye, RansacRefusesFewerSnapshotsThanTheMinimum) {
  const HandEyeCase c(2);
  std::vector<std::vector<Pose>> solutions;
  for (const Pose& m : c.camera_from_target) solutions.push_back({m});
  const Pose untouched = RotVec(1, 2, 3, {4, 5, 6});
  Pose x = untouched;
  EXPECT_FALSE(RansacHandEye(c.base_from_gripper, solutions, &x));
  ExpectPoseEq(x, untouched, 0, 0, "left as it was");
}

TEST(ClosedFormHandEye, DegenerateMotionNamesWhatIsMissing) {
  const Pose start = RotVec(0, 0, kPi / 2, {0.5, 0, 0.4});  // flange x is world y
  EXPECT_NE(DegenerateMotion({start}).find("single snapshot"), std::string::npos);
  std::vector<Pose> translated = {start};
  for (int i = 1; i < 5; ++i)
    translated.push_back(Pose(start.rotation, start.translation + 0.05 * i * Eigen::Vector3d::UnitX()));
  EXPECT_NE(DegenerateMotion(translated).find("only translated"), std::string::npos);
  std::vector<Pose> one_axis = {start};
  for (int i = 1; i < 5; ++i) one_axis.push_back(start * RotVec(0.2 * i, 0, 0, {0.01 * i, 0.02, 0}));
  const std::string why = DegenerateMotion(one_axis);
  EXPECT_NE(why.find("about one axis"), std::string::npos) << why;
  EXPECT_NE(why.find("(0.00, 1.00, 0.00 in world)"), std::string::npos) << why;
  std::vector<Pose> two_axes = one_axis;
  two_axes.push_back(start * RotVec(0, 0.3, 0));
  EXPECT_EQ(DegenerateMotion(two_axes), "");
}

// Samples in pairs centre * Exp(+d), centre * Exp(-d): their quaternions sum to 2 cos(|d| / 2) centre and
// their translations to twice the centre's, so the average of any set of pairs is the centre exactly.
std::vector<Pose> SymmetricPairs(const Pose& centre) {
  std::vector<Pose> s;
  for (int k = 1; k <= 4; ++k) {
    Vector6d d;
    d << DegToRad(0.1 * k) * std::sin(k), DegToRad(0.1 * k) * std::cos(k), DegToRad(0.05 * k), 0.0002 * k,
        -0.0003 * k, 0.0001 * std::sin(k);
    s.push_back(centre * ExpPose(d));
    s.push_back(centre * ExpPose(-d));
  }
  // q and -q are one rotation: a sign flip must not change the average.
  s[3].rotation.coeffs() *= -1;
  return s;
}

TEST(ClosedFormAverage, RobustAverageIsTheCentreOfSymmetricSamplesWhateverTheOutliers) {
  const Pose centre = RotVec(0.7, -0.2, 2.5, {0.3, -0.4, 1.2});
  std::vector<Pose> samples = SymmetricPairs(centre);
  samples.push_back(centre * RotVec(DegToRad(40), 0, 0));  // rotation outlier
  samples.push_back(Pose(centre.rotation, centre.translation + Eigen::Vector3d(0.3, 0, 0)));  // translation
  samples.push_back(RotVec(0, 0, 0, {5, 5, 5}));                                              // both
  ExpectPoseEq(RobustAveragePose(samples), centre, 1e-12, 1e-12, "robust average");
}

TEST(ClosedFormAverage, MeanPoseIsExactOnSymmetricSamplesAndNotRobust) {
  const Pose centre = RotVec(-1.2, 0.4, 0.3, {1.0, 0.2, -0.5});
  std::vector<Pose> samples = SymmetricPairs(centre);
  ExpectPoseEq(MeanPose(samples), centre, 1e-12, 1e-12, "mean");
  // One sample 0.9 m off in x moves the mean by 0.9 / 9 m.
  samples.push_back(Pose(centre.rotation, centre.translation + Eigen::Vector3d(0.9, 0, 0)));
  const Pose mean = MeanPose(samples);
  EXPECT_NEAR((mean.translation - centre.translation).x(), 0.1, 1e-12);
  EXPECT_LT(RotationAngle(mean.rotation.conjugate() * centre.rotation), 1e-12);
}

TEST(ClosedFormAverage, NoSampleIsTheIdentityAndOneSampleIsItself) {
  const Pose one = RotVec(0.1, 0.2, 0.3, {1, 2, 3});
  for (const Pose& p : {RobustAveragePose({}), MeanPose({})})
    ExpectPoseEq(p, Pose::Identity(), 0, 0, "empty");
  ExpectPoseEq(RobustAveragePose({one}), one, 0, 0, "robust, one sample");
  ExpectPoseEq(MeanPose({one}), one, 1e-15, 1e-15, "mean, one sample");
}

}  // namespace
}  // namespace cellcal
