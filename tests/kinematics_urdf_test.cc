// The calibrated arm written out (issue 26): the URDF export of a solve with the kinematic model passes
// check_urdf, and KDL (kdl_parser, orocos-kdl) builds from it a chain whose forward kinematics is the
// calibrated model's own to 1e-9 m; the dh_deltas export holds the result's corrections in SI units.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <random>

#include "io/cell_reader.h"
#include "io/yaml_field.h"
#include "problems/kinematics.h"
#include "tests/test_util.h"

#ifdef CELLCAL_HAVE_KDL
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl_parser/kdl_parser.hpp>
#endif

namespace cellcal {
namespace {

using test::ReadFile;
using test::RunCellcal;
using test::TempDir;

// A kinematic_arm solve in `dir` (result.yaml) and the calibrated model its kinematic_model section holds.
KinematicModel SolveArm(const TempDir& dir) {
  EXPECT_EQ(RunCellcal("simulate --scenario=kinematic_arm --seed=7 --out=" + dir.path()).exit_code, 0);
  const auto solve = RunCellcal("solve --quiet --dataset=" + dir.path() + " --out=" + (dir / "result.yaml"));
  EXPECT_EQ(solve.exit_code, 0) << solve.err;
  const YamlField root = YamlField::Load(dir / "result.yaml", dir / "result.yaml");
  AngleUnit unit;
  return ReadKinematics(root.Get("kinematic_model"), &unit);
}

TEST(KinematicsUrdf, PassesCheckUrdfAndKdlReproducesTheCalibratedArm) {
  TempDir dir;
  const KinematicModel arm = SolveArm(dir);
  // The calibrated model is not the declared one: the URDF must carry the corrections.
  EXPECT_GT((ForwardKinematics(arm, std::vector<double>(6, 0.3)).translation -
             ForwardKinematics(Ur5eModel(), std::vector<double>(6, 0.3)).translation)
                .norm(),
            1e-3);
  const auto exported =
      RunCellcal("export --result=" + (dir / "result.yaml") + " --format=urdf --out=" + (dir / "arm.urdf"));
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  if (std::system("command -v check_urdf >/dev/null 2>&1") == 0) {
    EXPECT_EQ(std::system(("check_urdf " + (dir / "arm.urdf") + " >/dev/null").c_str()), 0);
  } else {
    std::printf("check_urdf is not installed (liburdfdom-tools): not run\n");
  }
#ifdef CELLCAL_HAVE_KDL
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromString(ReadFile(dir / "arm.urdf"), tree));
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain("base", "tool0", chain));
  ASSERT_EQ(chain.getNrOfJoints(), 6u);
  KDL::ChainFkSolverPos_recursive fk(chain);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> q(6);
    KDL::JntArray joints(6);
    for (int j = 0; j < 6; ++j) joints(j) = q[j] = u(rng);
    KDL::Frame f;
    ASSERT_GE(fk.JntToCart(joints, f), 0);
    const Pose expected = ForwardKinematics(arm, q);
    const Eigen::Vector3d p(f.p.x(), f.p.y(), f.p.z());
    EXPECT_LT((p - expected.translation).norm(), 1e-9);
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) r(i, k) = f.M(i, k);
    EXPECT_LT((r - expected.rotation.toRotationMatrix()).norm(), 1e-9);
  }
#else
  GTEST_SKIP() << "kdl_parser / orocos-kdl not installed (libkdl-parser-dev, liborocos-kdl-dev): the URDF "
                  "was not read back through KDL";
#endif
}

TEST(KinematicsUrdf, DhDeltasHoldTheCorrectionsInRadiansAndMetres) {
  TempDir dir;
  SolveArm(dir);
  const auto exported = RunCellcal("export --result=" + (dir / "result.yaml") +
                                   " --format=dh_deltas --out=" + (dir / "deltas.yaml"));
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  const YAML::Node deltas = YAML::LoadFile(dir / "deltas.yaml");
  ASSERT_EQ(deltas["joints"].size(), 6u);
  for (const YAML::Node& e : YAML::LoadFile(dir / "result.yaml")["kinematic_calibration"]) {
    const std::string name = e["parameter"].as<std::string>();
    const std::string joint = name.substr(0, name.rfind('.')), parameter = name.substr(name.rfind('.') + 1);
    int index = 0;
    while (deltas["joints"][index].as<std::string>() != joint) ++index;
    const std::string list = parameter == "theta_offset" ? "theta" : parameter;
    const double si = e["unit"].as<std::string>() == "mm" ? 1e-3 : kPi / 180;
    EXPECT_NEAR(deltas["delta_" + list][index].as<double>(), e["correction"].as<double>() * si, 1e-15)
        << name;
  }
  // A result without kinematics has none to export, and says so.
  TempDir plain;
  ASSERT_EQ(RunCellcal("simulate --scenario=eye_in_hand --seed=1 --out=" + plain.path()).exit_code, 0);
  ASSERT_EQ(RunCellcal("solve --quiet --dataset=" + plain.path() + " --out=" + (plain / "r.yaml")).exit_code,
            0);
  const auto refused = RunCellcal("export --result=" + (plain / "r.yaml") + " --format=dh_deltas");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("kinematic_calibration"), std::string::npos) << refused.err;
}

}  // namespace
}  // namespace cellcal
