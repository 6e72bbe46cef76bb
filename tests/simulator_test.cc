// The simulator against ground truth: every observation reprojects under truth within its camera's noise (and
// to 1e-5 px when noise-free), obeys the visibility rules (checked here independently), a fixed camera sees a
// static target once per session, the injected outliers are where truth.yaml says, noise has the declared
// size, and the same seed gives the same bytes. The moving-wand scenarios, whose pixels are off the truth on
// purpose, are checked against their trajectory: each camera on its own clock, each row at its own time.
#include "problems/simulation/simulator.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "io/dataset_io.h"
#include "problems/cell_problem.h"
#include "problems/errors.h"

namespace cellcal {
namespace {

const std::vector<std::string> kSmallScenarios = {"paper_cell",  "eye_in_hand",  "eye_in_hand_planar",
                                                  "eye_to_hand", "multi_camera", "multi_object"};

// observed - predicted of each observation of the dataset (in its own order) under truth, through the true
// lens (`declared_lens`: through the lens cell.yaml declares); NaN behind the camera.
std::vector<Eigen::Vector2d> TruthErrors(const Simulation& sim, bool declared_lens = false) {
  const CellProblem problem(sim.dataset, CellProblem::Frames::kAll);
  const std::vector<Pose> truth = problem.PosesFrom(sim.truth.frames);
  std::vector<Eigen::Vector2d> out;
  for (const Observation& o : sim.dataset.observations) {
    const Pose camera_from_target = WorldFrom(problem.CameraChain(o.camera, o.snapshot), truth).Inverse() *
                                    WorldFrom(problem.TargetChain(o.target, o.snapshot), truth);
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (const TargetPoint& tp : problem.TargetPoints(o.target))
      if (tp.id == o.point) p = tp.position_m;
    Eigen::Vector2d uv;
    const CameraIntrinsics& lens =
        declared_lens ? sim.dataset.cell.cameras[o.camera].intrinsics : sim.intrinsics[o.camera];
    if (Project(lens, camera_from_target * p, &uv))
      out.emplace_back(o.u_px - uv.x(), o.v_px - uv.y());
    else
      out.emplace_back(NAN, NAN);
  }
  return out;
}

// Residual of each observation under truth, divided by the simulated noise.
std::vector<double> NormalisedResiduals(const Simulation& sim, std::vector<Eigen::Vector2d>* raw = nullptr) {
  const auto r = TruthErrors(sim);
  if (raw) *raw = r;
  std::vector<double> out;
  for (size_t i = 0; i < r.size(); ++i) {
    const double sigma =
        sim.truth.pixel_noise_px.at(sim.dataset.cell.cameras[sim.dataset.observations[i].camera].name);
    out.push_back(r[i].norm() / std::max(sigma, 1e-12));
  }
  return out;
}

class EveryScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryScenario, ObservationsReprojectWithinTheirNoiseUnderTruth) {
  const Simulation sim = Simulate(GetParam(), 3, {});
  ASSERT_GT(sim.dataset.observations.size(), 200u);
  EXPECT_TRUE(sim.truth.outliers.empty());
  std::vector<Eigen::Vector2d> r;
  NormalisedResiduals(sim, &r);
  double sum_sq = 0, worst = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    ASSERT_TRUE(std::isfinite(r[i].x())) << "observation " << i << " projects behind its camera under truth";
    const double sigma =
        sim.truth.pixel_noise_px.at(sim.dataset.cell.cameras[sim.dataset.observations[i].camera].name);
    sum_sq += r[i].squaredNorm() / (sigma * sigma);
    worst = std::max(worst, r[i].cwiseAbs().maxCoeff() / sigma);
  }
  const double rms_ratio = std::sqrt(sum_sq / (2.0 * r.size()));  // per axis, should be 1
  EXPECT_GT(rms_ratio, 0.9);
  EXPECT_LT(rms_ratio, 1.1);
  EXPECT_LT(worst, 5.5);  // Gaussian per axis: beyond 5.5 sigma is a bug, not bad luck
}

TEST_P(EveryScenario, NoiseFreePixelsAreExactUnderTruth) {
  SimulationOverrides ov;
  ov.pixel_noise_px = 0.0;
  const Simulation sim = Simulate(GetParam(), 4, ov);
  const auto r = TruthErrors(sim);
  double worst = 0;
  for (const auto& e : r) worst = std::max(worst, e.cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 1e-5);  // pixels are written to 1e-6 px
  // The declared noise stays a positive whitening scale; truth records the real 0.
  for (const Camera& c : sim.dataset.cell.cameras) {
    EXPECT_GT(c.pixel_noise_px, 0);
    EXPECT_EQ(sim.truth.pixel_noise_px.at(c.name), 0.0);
  }
}

TEST_P(EveryScenario, ObservationsObeyTheVisibilityRules) {
  SimulationOverrides ov;
  ov.pixel_noise_px = 0.0;
  const Simulation sim = Simulate(GetParam(), 5, ov);
  const Dataset& d = sim.dataset;
  const CellProblem problem(d, CellProblem::Frames::kAll);
  const std::vector<Pose> truth = problem.PosesFrom(sim.truth.frames);
  const double cos_max = std::cos(DegToRad(kMaxViewAngleDeg));
  std::map<std::tuple<int, int, int>, std::set<int>> static_views;
  for (const Observation& o : d.observations) {
    const Camera& cam = d.cell.cameras[o.camera];
    const Target& t = d.cell.targets[o.target];
    const Pose camera_from_target = WorldFrom(problem.CameraChain(o.camera, o.snapshot), truth).Inverse() *
                                    WorldFrom(problem.TargetChain(o.target, o.snapshot), truth);
    Eigen::Vector3d p;
    for (const auto& tp : t.geometry.Points())
      if (tp.id == o.point) p = camera_from_target * tp.position_m;
    ASSERT_GT(p.z(), 0) << "behind camera " << cam.name;
    EXPECT_GT(p.norm(), 0.1);
    EXPECT_LT(p.norm(), 6.0);
    if (auto n = t.geometry.FrontNormal()) {
      const Eigen::Vector3d n_cam = camera_from_target.rotation * *n;
      EXPECT_GT(n_cam.dot(-p.normalized()), cos_max)
          << t.name << " seen from behind or edge-on by " << cam.name;
    }
    EXPECT_GE(o.u_px, kImageMarginPx - 1e-6);
    EXPECT_LE(o.u_px, cam.intrinsics.width_px - 1 - kImageMarginPx + 1e-6);
    EXPECT_GE(o.v_px, kImageMarginPx - 1e-6);
    EXPECT_LE(o.v_px, cam.intrinsics.height_px - 1 - kImageMarginPx + 1e-6);
    if (cam.mount.kind == MountKind::kWorld && t.mount.IsStatic())
      static_views[{o.camera, o.target, d.snapshots[o.snapshot].session}].insert(o.snapshot);
  }
  // A fixed camera looking at a static target: one image per session, not one per snapshot.
  for (const auto& [key, snaps] : static_views) EXPECT_EQ(snaps.size(), 1u);
  // Markers are detected whole: 4 corners or none per image.
  std::map<std::tuple<int, int, int>, int> corners;
  for (const Observation& o : d.observations)
    if (d.cell.targets[o.target].geometry.kind == TargetKind::kMarker)
      ++corners[{o.snapshot, o.camera, o.target}];
  for (const auto& [key, n] : corners) EXPECT_EQ(n, 4);
}

TEST_P(EveryScenario, SameSeedSameBytesOtherSeedOtherBytes) {
  const Simulation a = Simulate(GetParam(), 11, {}), b = Simulate(GetParam(), 11, {}),
                   c = Simulate(GetParam(), 12, {});
  EXPECT_EQ(CellYamlText(a.dataset), CellYamlText(b.dataset));
  EXPECT_EQ(SnapshotsCsvText(a.dataset), SnapshotsCsvText(b.dataset));
  EXPECT_EQ(ObservationsCsvText(a.dataset), ObservationsCsvText(b.dataset));
  EXPECT_EQ(TruthYamlText(a.truth), TruthYamlText(b.truth));
  EXPECT_NE(ObservationsCsvText(a.dataset), ObservationsCsvText(c.dataset));
}

INSTANTIATE_TEST_SUITE_P(Scenarios, EveryScenario, ::testing::ValuesIn(kSmallScenarios));

// multi_camera_focal and multi_camera_rational: cam_2's pixels are made with its true lens (exact under the
// truth through it, more than a pixel off through the declared one), every other camera's declared lens is
// its true one, and the truth says what is wrong.
class WrongLens : public ::testing::TestWithParam<std::string> {};

TEST_P(WrongLens, PixelsAreMadeWithTheTrueLensNotTheDeclaredOne) {
  SimulationOverrides ov;
  ov.pixel_noise_px = 0.0;
  const Simulation sim = Simulate(GetParam(), 4, ov);
  EXPECT_FALSE(sim.truth.provenance.at("model_error").empty());
  const std::vector<Eigen::Vector2d> through_true = TruthErrors(sim),
                                     through_declared = TruthErrors(sim, true);
  std::map<int, double> sum_sq;
  std::map<int, int> n;
  for (size_t i = 0; i < through_true.size(); ++i) {
    ASSERT_LT(through_true[i].cwiseAbs().maxCoeff(), 1e-5) << "observation " << i;
    const int c = sim.dataset.observations[i].camera;
    sum_sq[c] += through_declared[i].squaredNorm(), ++n[c];
  }
  for (const auto& [c, s] : sum_sq) {
    const double rms = std::sqrt(s / n[c]);
    if (c == 2)
      EXPECT_GT(rms, 1.0) << "cam_2";
    else
      EXPECT_LT(rms, 1e-5) << "camera " << c;
  }
  // The rest is multi_camera's: the other cameras' lenses, declared and true.
  const Simulation rig = Simulate("multi_camera", 4, ov);
  auto same = [](const CameraIntrinsics& a, const CameraIntrinsics& b) {
    return a.fx_px == b.fx_px && a.fy_px == b.fy_px && a.cx_px == b.cx_px && a.cy_px == b.cy_px &&
           a.distortion == b.distortion;
  };
  for (int c = 0; c < 4; ++c) {
    const CameraIntrinsics& declared = sim.dataset.cell.cameras[c].intrinsics;
    if (c == 2) continue;
    EXPECT_TRUE(same(declared, rig.intrinsics[c])) << "camera " << c;
    EXPECT_TRUE(same(sim.intrinsics[c], rig.intrinsics[c])) << "camera " << c;
  }
  const CameraIntrinsics &declared = sim.dataset.cell.cameras[2].intrinsics, &truth = sim.intrinsics[2];
  if (GetParam() == "multi_camera_focal") {
    EXPECT_TRUE(same(truth, rig.intrinsics[2]));
    EXPECT_DOUBLE_EQ(declared.fx_px, 1.02 * truth.fx_px);
    EXPECT_DOUBLE_EQ(declared.fy_px, 1.02 * truth.fy_px);
  } else {
    EXPECT_TRUE(same(declared, rig.intrinsics[2]));
    ASSERT_EQ(truth.distortion.size(), 8u);
    EXPECT_EQ(truth.distortion[5], 0.2);
  }
  EXPECT_FALSE(sim.dataset.cell.cameras[2].intrinsics_sigma) << "declared exact";
}

INSTANTIATE_TEST_SUITE_P(Simulator,
                         WrongLens,
                         ::testing::Values("multi_camera_focal", "multi_camera_rational"));

TEST(Simulator, RobotAndMarkerNoiseHaveTheDeclaredSize) {
  SimulationOverrides ov;
  ov.snapshots = 400;
  ov.robot_noise_mm = 0.2;
  ov.robot_noise_deg = 0.02;
  const Simulation sim = Simulate("paper_cell", 6, ov);
  const Dataset& d = sim.dataset;
  EXPECT_DOUBLE_EQ(d.cell.robot.noise_translation_m, 0.2e-3);
  double sum_t = 0, sum_r = 0;
  for (const Snapshot& s : d.snapshots) {
    const Pose truth = sim.truth.frames.Find(FlangeFrameName(s.id))->parent_from_frame;
    const Vector6d e = LogPose(truth.Inverse() * *s.measured_world_from_flange);
    sum_r += e.head<3>().squaredNorm();
    sum_t += e.tail<3>().squaredNorm();
  }
  const double n = 3.0 * d.snapshots.size();
  EXPECT_NEAR(std::sqrt(sum_t / n) / 0.2e-3, 1.0, 0.1);
  EXPECT_NEAR(std::sqrt(sum_r / n) / DegToRad(0.02), 1.0, 0.1);
  // Marker offsets: truth = CAD perturbed by the placement tolerance declared in cell.yaml.
  int markers = 0;
  for (const Target& t : d.cell.targets) {
    if (t.mount.kind != MountKind::kObject) continue;
    ++markers;
    ASSERT_EQ(t.prior, OffsetPrior::kPrior);
    EXPECT_DOUBLE_EQ(t.prior_sigma_translation_m, 0.5e-3);
    const Pose truth = sim.truth.frames.Find(TargetFrameName(t.name))->parent_from_frame;
    const Vector6d e = LogPose(t.mount_from_target->Inverse() * truth);
    EXPECT_GT(e.tail<3>().norm(), 0);
    EXPECT_LT(e.tail<3>().cwiseAbs().maxCoeff(), 5 * 0.5e-3);
    EXPECT_LT(e.head<3>().cwiseAbs().maxCoeff(), 5 * DegToRad(0.3));
  }
  EXPECT_EQ(markers, 6);
}

TEST(Simulator, OutliersAreWhereTruthSaysTheyAre) {
  SimulationOverrides ov;
  ov.outliers = 0.1;
  const Simulation sim = Simulate("multi_object", 7, ov);
  const Dataset& d = sim.dataset;
  const double fraction = static_cast<double>(sim.truth.outliers.size()) / d.observations.size();
  EXPECT_GT(fraction, 0.08);
  EXPECT_LT(fraction, 0.12);
  std::set<std::string> kinds;
  std::set<std::tuple<int, std::string, std::string, int>> listed;
  for (const auto& o : sim.truth.outliers) {
    kinds.insert(o.kind);
    listed.insert({o.snapshot_id, o.camera, o.target, o.point});
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"swapped_id", "wrong_pixel"}));
  const auto r = NormalisedResiduals(sim);
  int listed_far = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    const Observation& o = d.observations[i];
    const bool is_outlier = listed.count(
        {d.snapshots[o.snapshot].id, d.cell.cameras[o.camera].name, d.cell.targets[o.target].name, o.point});
    if (is_outlier)
      listed_far += r[i] > 6.0;
    else
      EXPECT_LT(r[i], 7.0) << "observation " << i << " is far from truth but not listed as an outlier";
  }
  EXPECT_GT(listed_far, 0.95 * sim.truth.outliers.size());
}

TEST(Simulator, OutlierFractionIsAsAskedAndDatasetsStayValid) {
  for (const std::string scenario : {"paper_cell", "eye_in_hand", "multi_camera"})
    for (const double f : {0.05, 0.3, 0.5})
      for (uint64_t seed : {1, 3}) {
        SimulationOverrides ov;
        ov.outliers = f;
        const Simulation sim = Simulate(scenario, seed, ov);
        const double got = static_cast<double>(sim.truth.outliers.size()) / sim.dataset.observations.size();
        EXPECT_NEAR(got, f, 0.35 * f + 0.01) << scenario << " seed " << seed;
        // No (snapshot, camera, target, point) twice: a swapped id never collides with a real detection.
        std::set<std::tuple<int, int, int, int>> keys;
        for (const Observation& o : sim.dataset.observations)
          EXPECT_TRUE(keys.insert({o.snapshot, o.camera, o.target, o.point}).second)
              << scenario << " f=" << f;
      }
}

TEST(Simulator, LargeCellHasAMillionObservations) {
  const Simulation sim = Simulate("large_cell", 1, {});
  const Dataset& d = sim.dataset;
  EXPECT_GE(d.observations.size(), 1000000u);
  EXPECT_EQ(d.cell.cameras.size(), 9u);
  EXPECT_EQ(d.cell.objects.size(), 10u);
  int markers = 0;
  for (const Target& t : d.cell.targets) markers += t.geometry.kind == TargetKind::kMarker;
  EXPECT_EQ(markers, 200);
  EXPECT_EQ(d.snapshots.size(), 2000u);
  // Every camera sees something.
  std::vector<int> per_camera(d.cell.cameras.size(), 0);
  for (const Observation& o : d.observations) ++per_camera[o.camera];
  for (int n : per_camera) EXPECT_GT(n, 1000);
}

TEST(Simulator, BadOverridesAndScenariosAreRefused) {
  SimulationOverrides ov;
  ov.pixel_noise_px = -1;
  EXPECT_THROW(Simulate("paper_cell", 1, ov), InputError);
  ov = {};
  ov.outliers = 0.9;
  EXPECT_THROW(Simulate("paper_cell", 1, ov), InputError);
  ov = {};
  ov.snapshots = 0;
  EXPECT_THROW(Simulate("paper_cell", 1, ov), InputError);
  EXPECT_THROW(Simulate("no_such_cell", 1, {}), InputError);
}

// eye_in_hand_planar: every snapshot's rotation from snapshot 0 (the central pose) is a tilt of 10-35 deg
// about an axis within 3 deg of snapshot 0's flange x-y plane, the axes spread over that plane (not one
// axis), and the whole board is seen in every snapshot; true and measured robot poses alike.
TEST(Simulator, EyeInHandPlanarTiltsAboutAxesInOnePlane) {
  const Simulation sim = Simulate("eye_in_hand_planar", 1, {});
  const Dataset& d = sim.dataset;
  ASSERT_EQ(d.snapshots.size(), 30u);
  std::map<int, int> points_per_snapshot;
  for (const Observation& o : d.observations) ++points_per_snapshot[o.snapshot];
  for (size_t k = 0; k < d.snapshots.size(); ++k) EXPECT_EQ(points_per_snapshot[k], 54) << "snapshot " << k;
  for (const bool measured : {false, true}) {
    const auto flange = [&](const Snapshot& s) {
      return measured ? *s.measured_world_from_flange
                      : sim.truth.frames.Find(FlangeFrameName(s.id))->parent_from_frame;
    };
    const Eigen::Quaterniond first = flange(d.snapshots[0]).rotation;
    Eigen::Matrix2d spread = Eigen::Matrix2d::Zero();
    double worst_deg = 0;
    for (size_t k = 1; k < d.snapshots.size(); ++k) {
      const Eigen::AngleAxisd relative(first.inverse() * flange(d.snapshots[k]).rotation);
      const Eigen::Vector3d axis = relative.axis();  // in snapshot 0's flange frame
      EXPECT_GT(RadToDeg(relative.angle()), 9.9) << "snapshot " << k;
      EXPECT_LT(RadToDeg(relative.angle()), 35.1) << "snapshot " << k;
      worst_deg = std::max(worst_deg, RadToDeg(std::asin(std::abs(axis.z()))));
      spread += axis.head<2>() * axis.head<2>().transpose() / (d.snapshots.size() - 1.0);
    }
    // The measured poses carry 0.01 deg of robot noise on a tilt of at least 10 deg: the axis moves by
    // well under 0.1 deg.
    EXPECT_LT(worst_deg, measured ? 3.1 : 3.0 + 1e-9) << (measured ? "measured" : "true");
    EXPECT_GT(worst_deg, 1.0) << "the out-of-plane spread is there";
    // Both in-plane directions are used (uniform azimuth: eigenvalues near 0.5 each).
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(spread).eigenvalues()(0), 0.25);
  }
}

TEST(Simulator, MultiObjectMovesOneObjectBetweenSessions) {
  const Simulation sim = Simulate("multi_object", 2, {});
  ASSERT_EQ(sim.dataset.cell.sessions.size(), 2u);
  int moved = 0;
  for (const std::string& o : sim.dataset.cell.objects) {
    const Pose a = sim.truth.frames.Find(ObjectFrameName(o, "session_0"))->parent_from_frame;
    const Pose b = sim.truth.frames.Find(ObjectFrameName(o, "session_1"))->parent_from_frame;
    moved += (a.translation - b.translation).norm() > 0.01;
  }
  EXPECT_EQ(moved, 1);
}

// The moving wand (multi_camera_unsync, multi_camera_rolling): not in kSmallScenarios, whose checks assume
// the pixels are the truth's projection.

double ProvenanceNumber(const Truth& t, const std::string& key) { return std::stod(t.provenance.at(key)); }

// The time of snapshot `index`: its id is its frame of the recording.
double SnapshotTime(const Simulation& sim, int index) {
  return sim.dataset.snapshots[index].id * ProvenanceNumber(sim.truth, "frame_interval_s");
}

// The pixel of observation o with the wand at world_from_board, through the true camera.
Eigen::Vector2d WithBoardAt(const Simulation& sim, const Observation& o, const Pose& world_from_board) {
  const Cell& cell = sim.dataset.cell;
  const Pose world_from_camera =
      sim.truth.frames.Find(CameraFrameName(cell.cameras[o.camera].name))->parent_from_frame;
  const Target& t = cell.targets[o.target];
  const Pose board_from_target = sim.truth.frames.Find(TargetFrameName(t.name))->parent_from_frame;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (const TargetPoint& tp : t.geometry.Points())
    if (tp.id == o.point) p = tp.position_m;
  Eigen::Vector2d uv(NAN, NAN);
  Project(sim.intrinsics[o.camera], world_from_camera.Inverse() * world_from_board * board_from_target * p,
          &uv);
  return uv;
}

TEST(MovingWand, TheTruthBoardIsTheTrajectoryOnCameraZerosClock) {
  for (const std::string scenario : {"multi_camera_unsync", "multi_camera_rolling"}) {
    const Simulation sim = Simulate(scenario, 4, {});
    ASSERT_TRUE(sim.world_from_board_at) << scenario;
    EXPECT_EQ(sim.truth.provenance.at("frame_interval_s"), "0.2");
    ASSERT_EQ(sim.dataset.snapshots.size(), 50u);
    for (size_t k = 0; k < sim.dataset.snapshots.size(); ++k) {
      const int id = sim.dataset.snapshots[k].id;
      if (k > 0) {
        EXPECT_GT(id, sim.dataset.snapshots[k - 1].id);
      }
      const Pose truth = sim.truth.frames.Find(BoardFrameName("wand", id))->parent_from_frame;
      const Vector6d e = LogPose(truth.Inverse() * sim.world_from_board_at(SnapshotTime(sim, k))[0]);
      EXPECT_LT(e.norm(), 1e-12) << scenario << " snapshot " << id;
    }
  }
  EXPECT_FALSE(Simulate("multi_camera", 4, {}).world_from_board_at);
}

TEST(MovingWand, UnsyncCamerasSeeTheBoardOnTheirOwnClock) {
  SimulationOverrides ov;
  ov.pixel_noise_px = 0.0;
  const Simulation sim = Simulate("multi_camera_unsync", 4, ov);
  const std::vector<double> offset_ms = {0, 10, 25, 40};
  for (int c = 0; c < 4; ++c)
    EXPECT_EQ(ProvenanceNumber(sim.truth, "clock_offset_ms/cam_" + std::to_string(c)), offset_ms[c]);
  EXPECT_EQ(sim.truth.provenance.at("line_time_us"), "0");
  const auto errors = TruthErrors(sim);  // against the board at the snapshot's time
  std::vector<double> sum_error(4, 0), sum_predicted(4, 0), count(4, 0);
  for (size_t i = 0; i < errors.size(); ++i) {
    const Observation& o = sim.dataset.observations[i];
    const double t = SnapshotTime(sim, o.snapshot), dt = offset_ms[o.camera] * 1e-3;
    // Exact on the camera's clock (pixels are written to 1e-6 px).
    const Eigen::Vector2d uv = WithBoardAt(sim, o, sim.world_from_board_at(t + dt)[0]);
    EXPECT_LT((uv - Eigen::Vector2d(o.u_px, o.v_px)).cwiseAbs().maxCoeff(), 1e-6) << "observation " << i;
    // Off the truth by the pixel velocity times the offset, to second order.
    const Eigen::Vector2d velocity = (WithBoardAt(sim, o, sim.world_from_board_at(t + 1e-3)[0]) -
                                      WithBoardAt(sim, o, sim.world_from_board_at(t - 1e-3)[0])) /
                                     2e-3;
    sum_error[o.camera] += errors[i].norm();
    sum_predicted[o.camera] += (velocity * dt).norm();
    ++count[o.camera];
  }
  for (int c = 0; c < 4; ++c) ASSERT_GT(count[c], 100) << "cam_" << c;
  EXPECT_LT(sum_error[0] / count[0], 1e-6);
  EXPECT_GT(sum_error[3] / count[3], 0.5);
  for (int c = 1; c < 4; ++c) EXPECT_NEAR(sum_error[c] / sum_predicted[c], 1.0, 0.03) << "cam_" << c;
}

TEST(MovingWand, RollingShutterExposesEachRowInTurn) {
  SimulationOverrides ov;
  ov.pixel_noise_px = 0.0;
  const Simulation sim = Simulate("multi_camera_rolling", 4, ov);
  EXPECT_EQ(sim.truth.provenance.at("line_time_us"), "30");
  const double line_time_s = ProvenanceNumber(sim.truth, "line_time_us") * 1e-6;
  for (int c = 0; c < 4; ++c)
    EXPECT_EQ(sim.truth.provenance.at("clock_offset_ms/cam_" + std::to_string(c)), "0");
  const auto errors = TruthErrors(sim);  // against the board at the snapshot's time, row 0's
  double sum_error = 0, sum_predicted = 0, upper = 0, lower = 0, n_upper = 0, n_lower = 0;
  for (size_t i = 0; i < errors.size(); ++i) {
    const Observation& o = sim.dataset.observations[i];
    const double t = SnapshotTime(sim, o.snapshot), dt = o.v_px * line_time_s;
    // The corner is where the board is when its own row is exposed.
    const Eigen::Vector2d uv = WithBoardAt(sim, o, sim.world_from_board_at(t + dt)[0]);
    EXPECT_LT((uv - Eigen::Vector2d(o.u_px, o.v_px)).cwiseAbs().maxCoeff(), 1e-6) << "observation " << i;
    // Off the in-sync projection by the pixel velocity times the time since row 0.
    const Eigen::Vector2d velocity = (WithBoardAt(sim, o, sim.world_from_board_at(t + 1e-3)[0]) -
                                      WithBoardAt(sim, o, sim.world_from_board_at(t - 1e-3)[0])) /
                                     2e-3;
    sum_error += errors[i].norm();
    sum_predicted += (velocity * dt).norm();
    if (o.v_px < 350) upper += errors[i].norm() / velocity.norm(), ++n_upper;
    if (o.v_px > 450) lower += errors[i].norm() / velocity.norm(), ++n_lower;
  }
  EXPECT_NEAR(sum_error / sum_predicted, 1.0, 0.03);
  // Per unit of pixel speed, the error is the exposure delay: larger the lower the row.
  ASSERT_GT(n_upper, 100);
  ASSERT_GT(n_lower, 100);
  EXPECT_LT(upper / n_upper, 350 * line_time_s);
  EXPECT_GT(lower / n_lower, 450 * line_time_s);
}

TEST(MovingWand, MovesAtHandSpeedSeenByTwoCamerasAtLeast) {
  for (uint64_t seed : {1, 2, 3}) {
    const Simulation sim = Simulate("multi_camera_unsync", seed, {});
    const Dataset& d = sim.dataset;
    EXPECT_EQ(CellYamlText(d), CellYamlText(Simulate("multi_camera", seed, {}).dataset)) << "the same rig";
    const TargetGeometry& g = d.cell.targets[0].geometry;
    const Eigen::Vector3d centre(g.cols * g.square_m / 2, g.rows * g.square_m / 2, 0);
    const double end_s = SnapshotTime(sim, static_cast<int>(d.snapshots.size()) - 1), dt = 0.01;
    double speed = 0, rate = 0;
    int steps = 0;
    for (double t = 0; t + dt <= end_s; t += dt, ++steps) {
      const Pose a = sim.world_from_board_at(t)[0], b = sim.world_from_board_at(t + dt)[0];
      speed += (b * centre - a * centre).norm() / dt;
      rate += LogPose(a.Inverse() * b).head<3>().norm() / dt;
    }
    EXPECT_GT(speed / steps, 0.2) << "seed " << seed;
    EXPECT_LT(speed / steps, 0.5) << "seed " << seed;
    EXPECT_GT(rate / steps, 0.3) << "seed " << seed;
    EXPECT_LT(rate / steps, 1.0) << "seed " << seed;
    std::map<int, std::set<int>> cameras_of;
    std::vector<std::set<int>> snapshots_of(4);
    for (const Observation& o : d.observations)
      cameras_of[o.snapshot].insert(o.camera), snapshots_of[o.camera].insert(o.snapshot);
    ASSERT_EQ(cameras_of.size(), d.snapshots.size());
    for (const auto& [k, cams] : cameras_of) EXPECT_GE(cams.size(), 2u) << "seed " << seed;
    for (int c = 0; c < 4; ++c) EXPECT_GE(snapshots_of[c].size(), 8u) << "cam_" << c << " seed " << seed;
  }
}

TEST(MovingWand, SameSeedSameBytes) {
  for (const std::string scenario : {"multi_camera_unsync", "multi_camera_rolling"}) {
    const Simulation a = Simulate(scenario, 11, {}), b = Simulate(scenario, 11, {}),
                     c = Simulate(scenario, 12, {});
    EXPECT_EQ(ObservationsCsvText(a.dataset), ObservationsCsvText(b.dataset));
    EXPECT_EQ(SnapshotsCsvText(a.dataset), SnapshotsCsvText(b.dataset));
    EXPECT_EQ(TruthYamlText(a.truth), TruthYamlText(b.truth));
    EXPECT_NE(ObservationsCsvText(a.dataset), ObservationsCsvText(c.dataset));
  }
}

}  // namespace
}  // namespace cellcal
