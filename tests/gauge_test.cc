// Tests of the gauge checks made before a solve (solver/gauge.h): small cells built here whose gauge is known
// by construction, free (no robot and nothing fixed to define the world, an object or a board none of whose
// targets is anchored, a camera with no observations) or fixed by the one change the message proposes; and a
// solve of a free cell refused with exactly those reasons.
#include "solver/gauge.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "problems/errors.h"
#include "solver/bundle_adjustment.h"

namespace cellcal {
namespace {

// Two world cameras ("left", "right") seeing target "chess" (a 4 x 3 point grid on `mount`) in three
// snapshots; no robot, nothing fixed.
Dataset TwoCameras(const Mount& mount = {}) {
  Dataset d;
  d.cell.sessions = {"s"};
  CameraIntrinsics in;
  in.width_px = 640, in.height_px = 480, in.fx_px = in.fy_px = 500, in.cx_px = 320, in.cy_px = 240;
  for (const char* name : {"left", "right"}) {
    Camera c;
    c.name = name;
    c.intrinsics = in;
    d.cell.cameras.push_back(c);
  }
  Target t;
  t.name = "chess";
  t.geometry.kind = TargetKind::kChessboard;
  t.geometry.cols = 4, t.geometry.rows = 3, t.geometry.square_m = 0.03;
  t.mount = mount;
  d.cell.targets = {t};
  if (mount.kind == MountKind::kObject) d.cell.objects = {mount.name};
  if (mount.kind == MountKind::kBoard) d.cell.boards = {mount.name};
  for (int k = 0; k < 3; ++k) {
    Snapshot s;
    s.id = k;
    d.snapshots.push_back(s);
    for (int c = 0; c < 2; ++c)
      for (int p = 0; p < 12; ++p) d.observations.push_back({k, c, 0, p, 100.0 + 20 * p + 5 * c, 200.0 + k});
  }
  return d;
}

std::vector<std::string> Problems(const Dataset& d) { return GaugeProblems(CellProblem(d)); }

bool Says(const std::vector<std::string>& problems, const std::string& words) {
  for (const std::string& p : problems)
    if (p.find(words) != std::string::npos) return true;
  return false;
}

TEST(Gauge, WithoutRobotOrFixedFrameTheWorldIsNotDefined) {
  Dataset d = TwoCameras();
  const auto problems = Problems(d);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("world is not defined"), std::string::npos) << problems[0];
}

TEST(Gauge, AFixedCameraAFixedWorldTargetOrARobotDefinesTheWorld) {
  Dataset camera = TwoCameras();
  camera.cell.cameras[0].fixed = true;
  camera.cell.cameras[0].mount_from_camera = Pose::Identity();
  EXPECT_TRUE(Problems(camera).empty());
  Dataset target = TwoCameras();
  target.cell.targets[0].prior = OffsetPrior::kFixed;
  target.cell.targets[0].mount_from_target = Pose::Identity();
  EXPECT_TRUE(Problems(target).empty());
  Dataset robot = TwoCameras();
  robot.cell.robot.present = true;
  for (Snapshot& s : robot.snapshots) s.measured_world_from_flange = Pose::Identity();
  EXPECT_TRUE(Problems(robot).empty());
  // A world target with a CAD prior only (not fixed) does not define the world.
  Dataset prior = TwoCameras();
  prior.cell.targets[0].prior = OffsetPrior::kPrior;
  prior.cell.targets[0].mount_from_target = Pose::Identity();
  prior.cell.targets[0].prior_sigma_translation_m = 0.001;
  prior.cell.targets[0].prior_sigma_rotation_rad = 0.001;
  EXPECT_TRUE(Says(Problems(prior), "world is not defined"));
}

TEST(Gauge, AnObjectNeedsOneAnchoredTarget) {
  Dataset d = TwoCameras({MountKind::kObject, "box"});
  d.cell.cameras[0].fixed = true;
  d.cell.cameras[0].mount_from_camera = Pose::Identity();
  const auto problems = Problems(d);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("object 'box' has a free frame"), std::string::npos) << problems[0];
  d.cell.targets[0].prior = OffsetPrior::kPrior;
  d.cell.targets[0].mount_from_target = Pose::Identity();
  d.cell.targets[0].prior_sigma_translation_m = 0.001;
  d.cell.targets[0].prior_sigma_rotation_rad = 0.001;
  EXPECT_TRUE(Problems(d).empty());
}

TEST(Gauge, ABoardNeedsItsTargetAnchored) {
  Dataset d = TwoCameras({MountKind::kBoard, "b"});
  d.cell.cameras[0].fixed = true;
  d.cell.cameras[0].mount_from_camera = Pose::Identity();
  const auto problems = Problems(d);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("board 'b' has a free frame"), std::string::npos) << problems[0];
  d.cell.targets[0].prior = OffsetPrior::kFixed;
  d.cell.targets[0].mount_from_target = Pose::Identity();
  EXPECT_TRUE(Problems(d).empty());
}

TEST(Gauge, ACameraWithoutObservationsIsReportedUnlessFixed) {
  Dataset d = TwoCameras();
  d.cell.cameras[0].fixed = true;
  d.cell.cameras[0].mount_from_camera = Pose::Identity();
  Camera spare = d.cell.cameras[1];
  spare.name = "spare";
  d.cell.cameras.push_back(spare);
  const auto problems = Problems(d);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("camera 'spare' has no observations"), std::string::npos) << problems[0];
  d.cell.cameras[2].fixed = true;
  d.cell.cameras[2].mount_from_camera = Pose::Identity();
  EXPECT_TRUE(Problems(d).empty());
}

TEST(Gauge, EveryReasonIsReportedAtOnceAndTheSolveRefusesWithThem) {
  Dataset d = TwoCameras({MountKind::kObject, "box"});
  Camera spare = d.cell.cameras[1];
  spare.name = "spare";
  d.cell.cameras.push_back(spare);
  const auto problems = Problems(d);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_TRUE(Says(problems, "world is not defined"));
  EXPECT_TRUE(Says(problems, "object 'box' has a free frame"));
  EXPECT_TRUE(Says(problems, "camera 'spare' has no observations"));
  SolveOptions opt;
  opt.threads = 1;
  try {
    SolveBundleAdjustment(d, opt);
    ADD_FAILURE() << "a free gauge was solved";
  } catch (const UnsolvableError& e) {
    EXPECT_EQ(e.lines(), problems);
  }
}

}  // namespace
}  // namespace cellcal
