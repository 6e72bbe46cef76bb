// The convention checks, as a user meets them: a dataset whose cell.yaml misdeclares how the robot's poses
// are written (inverted, quaternion order, millimetres as metres, degrees as radians, another Euler
// sequence or frame) or a board whose two axes are swapped is refused before the solve (exit 2), naming the
// field and the setting that fits; on simulated cells and on the real data of ../shared (ViSP's Panda, the
// OpenCV ChArUco images). And the other side: a camera that is connected to the world but cannot be located
// is not called "not connected".
#include "solver/conventions.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "io/dataset_io.h"
#include "problems/errors.h"
#include "problems/pose_values.h"
#include "problems/simulation/simulator.h"
#include "solver/bundle_adjustment.h"
#include "test_util.h"

namespace cellcal {
namespace {

struct Misread {
  std::string name, scenario;
  std::string from, to;     // the edit of cell.yaml
  std::string field, fits;  // what the error must name
};

void PrintTo(const Misread& m, std::ostream* os) { *os << m.name; }

class MisreadSimulated : public ::testing::TestWithParam<Misread> {};

TEST_P(MisreadSimulated, RefusedNamingTheFieldAndTheReadingThatFits) {
  const Misread& m = GetParam();
  test::TempDir tmp;
  const std::string ds = tmp / "ds";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=" + m.scenario + " --seed=3 --out=" + ds).exit_code, 0);
  // As written, the dataset solves.
  const auto good = test::RunCellcal("solve --quiet --dataset=" + ds + " --out=" + (tmp / "good.yaml"));
  ASSERT_EQ(good.exit_code, 0) << good.err;
  ASSERT_TRUE(test::EditFile(ds + "/cell.yaml", m.from, m.to)) << m.from;
  const auto bad = test::RunCellcal("solve --quiet --dataset=" + ds + " --out=" + (tmp / "bad.yaml"));
  EXPECT_EQ(bad.exit_code, 2) << bad.out << bad.err;
  EXPECT_NE(bad.err.find("cell.yaml: " + m.field + ":"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find(m.fits), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "bad.yaml"));
}

INSTANTIATE_TEST_SUITE_P(
    Conventions,
    MisreadSimulated,
    ::testing::Values(
        Misread{"inverted", "eye_in_hand", "rotation: rotation_vector_rad}",
                "rotation: rotation_vector_rad, direction: flange_from_world}", "robot.poses.direction",
                "direction: world_from_flange"},
        Misread{"quaternion_order", "paper_cell", "poses: {length_unit: mm, rotation: quaternion_wxyz}",
                "poses: {length_unit: mm, rotation: quaternion_xyzw}", "robot.poses.rotation",
                "rotation: quaternion_wxyz"},
        Misread{"millimetres_as_metres", "eye_to_hand", "poses: {length_unit: mm,", "poses: {length_unit: m,",
                "robot.poses.length_unit", "length_unit: mm"},
        Misread{"degrees_as_radians", "eye_to_hand", "rotation: euler_deg,", "rotation: euler_rad,",
                "robot.poses.rotation", "rotation: euler_deg"},
        Misread{"euler_sequence", "eye_to_hand", "euler_sequence: ZYX", "euler_sequence: XYZ",
                "robot.poses.euler_sequence", "euler_sequence: ZYX"},
        Misread{"euler_frame", "eye_to_hand", "euler_frame: intrinsic", "euler_frame: extrinsic",
                "robot.poses.euler_frame", "euler_frame: intrinsic"},
        Misread{"inverted_and_quaternion_order", "paper_cell",
                "poses: {length_unit: mm, rotation: quaternion_wxyz}",
                "poses: {length_unit: mm, rotation: quaternion_xyzw, direction: flange_from_world}",
                "robot.poses", "direction: world_from_flange, rotation: quaternion_wxyz"},
        Misread{"charuco_swapped", "eye_to_hand", "squares_x: 7\n    squares_y: 5",
                "squares_x: 5\n    squares_y: 7", "targets[charuco].squares_x", "squares_x: 7, squares_y: 5"},
        Misread{"charuco_swapped_on_a_board", "multi_camera", "squares_x: 6\n    squares_y: 8",
                "squares_x: 8\n    squares_y: 6", "targets[wand_board].squares_x",
                "squares_x: 6, squares_y: 8"}),
    [](const ::testing::TestParamInfo<Misread>& i) { return i.param.name; });

// The same on a real robot: ViSP's Panda poses (metres, theta-u in radians, base to flange) declared in four
// wrong ways, each one named.
TEST(MisreadReal, VispPosesDeclaredWrongly) {
  test::TempDir tmp;
  const std::string base = tmp / "base";
  const std::string why = test::MakeVispDataset(base, "{translation_mm: 0.1, rotation_deg: 0.01}");
  if (why.find("not found") != std::string::npos) GTEST_SKIP() << why;
  ASSERT_EQ(why, "");
  // Also written as quaternions (w, x, y, z), to be declared in the other order.
  const std::string quaternions = tmp / "quaternions";
  {
    Dataset d = ReadDataset(base);
    d.cell.robot.pose_rotation =
        RotationConvention{RotationType::kQuaternionWxyz, "", EulerFrame::kIntrinsic};
    WriteDataset(quaternions, d, nullptr);
    ASSERT_EQ(
        test::RunCellcal("solve --quiet --dataset=" + quaternions + " --out=" + (tmp / "q.yaml")).exit_code,
        0);
  }
  const std::string declared = "poses: {length_unit: m, rotation: rotation_vector_rad}";
  struct Case {
    std::string dataset, to, field, fits;
  };
  const Case cases[] = {
      {base, "poses: {length_unit: m, rotation: rotation_vector_rad, direction: flange_from_world}",
       "robot.poses.direction", "direction: world_from_flange"},
      {base, "poses: {length_unit: mm, rotation: rotation_vector_rad}", "robot.poses.length_unit",
       "length_unit: m"},
      {base, "poses: {length_unit: m, rotation: rotation_vector_deg}", "robot.poses.rotation",
       "rotation: rotation_vector_rad"},
      {quaternions, "poses: {length_unit: m, rotation: quaternion_xyzw}", "robot.poses.rotation",
       "rotation: quaternion_wxyz"},
  };
  for (const Case& c : cases) {
    const std::string ds = tmp / "edited";
    std::filesystem::remove_all(ds);
    std::filesystem::copy(c.dataset, ds);
    const std::string from =
        c.dataset == base ? declared : "poses: {length_unit: m, rotation: quaternion_wxyz}";
    ASSERT_TRUE(test::EditFile(ds + "/cell.yaml", from, c.to)) << from;
    const auto r = test::RunCellcal("solve --quiet --dataset=" + ds + " --out=" + (tmp / "r.yaml"));
    EXPECT_EQ(r.exit_code, 2) << c.to << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(c.field + ":"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.fits), std::string::npos) << r.err;
  }
}

// A ChArUco board given with its squares swapped: `intrinsics` on the real OpenCV images refuses it, naming
// the flag and the layout the markers fit.
TEST(MisreadReal, CharucoSwappedInTheTargetSpec) {
  const std::string dir = std::string(CELLCAL_SHARED_DIR) + "/datasets/real/opencv_charuco";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "shared real data not found at " << dir;
  test::TempDir tmp;
  const auto r =
      test::RunCellcal("intrinsics --images=" + dir +
                       "/img_0*.jpg --target=charuco:7x5:0.04:0.02:DICT_6X6_250 --out=" + (tmp / "k.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("--target"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("give 5x7"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "k.yaml"));
}

// `detect` on rendered images of a ChArUco board declared with its squares swapped: refused, naming the
// target's field; the observations file is left as it was.
TEST(MisreadDetect, SwappedCharucoInCellYaml) {
  test::TempDir tmp;
  const std::string ds = tmp / "ds";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=eye_to_hand --seed=1 --snapshots=6 --out=" + ds).exit_code,
            0);
  ASSERT_EQ(test::RunCellcal("render --dataset=" + ds).exit_code, 0);
  const std::string before = test::ReadFile(ds + "/observations.csv");
  ASSERT_TRUE(
      test::EditFile(ds + "/cell.yaml", "squares_x: 7\n    squares_y: 5", "squares_x: 5\n    squares_y: 7"));
  const auto r = test::RunCellcal("detect --quiet --dataset=" + ds);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("cell.yaml: targets[charuco].squares_x:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("swap squares_x and squares_y"), std::string::npos) << r.err;
  EXPECT_EQ(test::ReadFile(ds + "/observations.csv"), before);
}

// A right declaration is never questioned: every scenario, as simulated, has no finding.
TEST(Conventions, NoFindingOnRightDeclarations) {
  for (const std::string s : {"paper_cell", "eye_in_hand", "eye_to_hand", "multi_camera", "multi_object"}) {
    const Simulation sim = Simulate(s, 4, {});
    const auto findings = CheckConventions(*CellProblem::Make(sim.dataset));
    EXPECT_TRUE(findings.empty()) << s << ": " << (findings.empty() ? "" : findings[0].message);
  }
}

// The swapped layout is told from the PnP of each view: the declared layout fits to noise, the swap by
// squares.
TEST(Conventions, BoardLayoutFit) {
  const Simulation sim = Simulate("eye_to_hand", 2, {});
  const auto cp = CellProblem::Make(sim.dataset);
  const LayoutFit right = FitBoardLayout(*cp, 0, 30);
  EXPECT_GT(right.views, 5);
  EXPECT_LT(right.declared_px, 1.5);  // 0.5 px noise
  EXPECT_GT(right.swapped_px, 10.0);  // a square is 40 px and more
  Dataset swapped = sim.dataset;
  swapped.cell.targets[0].geometry = SwappedLayout(swapped.cell.targets[0].geometry);
  const LayoutFit wrong = FitBoardLayout(*CellProblem::Make(swapped), 0, 30);
  EXPECT_NEAR(wrong.swapped_px, right.declared_px, 1e-6);
  EXPECT_NEAR(wrong.declared_px, right.swapped_px, 1e-6);
}

// A camera whose views connect it to the world but disagree (its views of the flange target given under a
// wrong board id layout) is "could not be located", not "not connected".
TEST(Conventions, ConnectedButUnlocatedIsNotCalledDisconnected) {
  Simulation sim = Simulate("eye_to_hand", 1, {});
  SolveOptions opt;
  opt.check_conventions = false;  // let the initialisation meet the wrong layout
  opt.threads = 1;
  sim.dataset.cell.targets[0].geometry = SwappedLayout(sim.dataset.cell.targets[0].geometry);
  try {
    SolveBundleAdjustment(sim.dataset, opt);
    ADD_FAILURE() << "solved a cell whose only camera cannot be located";
  } catch (const UnsolvableError& e) {
    const std::string why = e.what();
    EXPECT_NE(why.find("camera/fixed_cam could not be located"), std::string::npos) << why;
    EXPECT_EQ(why.find("not connected"), std::string::npos) << why;
  }
}

}  // namespace
}  // namespace cellcal
