// The arm's kinematic model (problems/kinematics.h) and its reading from cell.yaml: the UR5e's published DH
// parameters against its published zero pose, the standard and the modified convention against each other,
// the automatic derivatives against central differences, and robot.kinematics read with every field named.
#include "problems/kinematics.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "io/dataset_io.h"
#include "io/text_format.h"
#include "problems/errors.h"
#include "test_util.h"

namespace cellcal {
namespace {

// Universal Robots' published DH parameters of the UR5e (standard convention).
KinematicModel Ur5e() {
  KinematicModel m;
  const double a[6] = {0, -0.425, -0.3922, 0, 0, 0};
  const double d[6] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
  const double alpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
  for (int i = 0; i < 6; ++i)
    m.joints.push_back({"joint_" + std::to_string(i + 1), a[i], alpha[i], d[i], 0.0, std::nullopt, {}});
  return m;
}

std::vector<double> RandomAngles(int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-kPi, kPi);
  std::vector<double> q(n);
  for (double& v : q) v = u(*rng);
  return q;
}

TEST(Kinematics, Ur5eAtZeroIsWhereUniversalRobotsPutIt) {
  // At q = 0 the flange is at (a2 + a3, -(d4 + d6), d1 - d5) and turned by Rx(90 deg) from the base.
  const Pose p = ForwardKinematics(Ur5e(), std::vector<double>(6, 0.0));
  EXPECT_NEAR(p.translation.x(), -0.8172, 1e-12);
  EXPECT_NEAR(p.translation.y(), -0.2329, 1e-12);
  EXPECT_NEAR(p.translation.z(), 0.0628, 1e-12);
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_LT((p.rotation.toRotationMatrix() - expected).norm(), 1e-12);
}

TEST(Kinematics, TheFirstJointTurnsTheWholeArmAboutTheBaseZ) {
  std::vector<double> q(6, 0.0);
  q[0] = 0.7;
  const Pose turned = ForwardKinematics(Ur5e(), q),
             zero = ForwardKinematics(Ur5e(), std::vector<double>(6, 0));
  const Eigen::Quaterniond rz(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  EXPECT_LT((turned.translation - rz * zero.translation).norm(), 1e-12);
  EXPECT_LT((turned.rotation.toRotationMatrix() - (rz * zero.rotation).toRotationMatrix()).norm(), 1e-12);
}

TEST(Kinematics, StandardAndModifiedConventionsDescribeTheSameArm) {
  // Standard link i is Rz Tz(d_i) Tx(a_i) Rx(alpha_i), and Tx, Rx commute: the same chain is the modified
  // convention with (a, alpha) moved one joint on, the last joint's pair ending in the flange transform.
  const KinematicModel standard = Ur5e();
  KinematicModel modified;
  modified.convention = DhConvention::kModified;
  modified.world_from_base = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())),
                                  Eigen::Vector3d(0.1, -0.2, 0.3));
  KinematicModel with_base = standard;
  with_base.world_from_base = modified.world_from_base;
  for (int i = 0; i < 6; ++i) {
    DhJoint j = standard.joints[i];
    j.a_m = i == 0 ? 0.0 : standard.joints[i - 1].a_m;
    j.alpha_rad = i == 0 ? 0.0 : standard.joints[i - 1].alpha_rad;
    modified.joints.push_back(j);
  }
  const DhJoint& last = standard.joints.back();
  modified.last_from_flange =
      Pose(Eigen::Quaterniond(Eigen::AngleAxisd(last.alpha_rad, Eigen::Vector3d::UnitX())),
           Eigen::Vector3d(last.a_m, 0, 0));
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<double> q = RandomAngles(6, &rng);
    const Pose a = ForwardKinematics(with_base, q), b = ForwardKinematics(modified, q);
    EXPECT_LT((a.translation - b.translation).norm(), 1e-12);
    EXPECT_LT(a.rotation.angularDistance(b.rotation), 1e-12);
  }
}

TEST(Kinematics, AutomaticDerivativesMatchCentralDifferences) {
  // d world_from_flange / d (joint angles, DH parameters) from jets against central differences.
  const KinematicModel m = Ur5e();
  std::mt19937 rng(3);
  const std::vector<double> q = RandomAngles(6, &rng), dh = m.DhParameters();
  constexpr int kN = 6 + 24;
  using J = ceres::Jet<double, kN>;
  std::vector<J> qj(6), dhj(24);
  for (int i = 0; i < 6; ++i) qj[i] = J(q[i], i);
  for (int i = 0; i < 24; ++i) dhj[i] = J(dh[i], 6 + i);
  J out[kPoseBlockSize];
  FlangeBlock(m, dhj.data(), qj.data(), out);
  const auto value = [&](std::vector<double> qq, std::vector<double> dd) {
    double b[kPoseBlockSize];
    FlangeBlock(m, dd.data(), qq.data(), b);
    return Eigen::Map<Eigen::Matrix<double, kPoseBlockSize, 1>>(b).eval();
  };
  const double h = 1e-6;
  double largest = 0;
  for (int k = 0; k < kN; ++k) {
    std::vector<double> qp = q, qm = q, dp = dh, dm = dh;
    if (k < 6) {
      qp[k] += h, qm[k] -= h;
    } else {
      dp[k - 6] += h, dm[k - 6] -= h;
    }
    const Eigen::Matrix<double, kPoseBlockSize, 1> numeric = (value(qp, dp) - value(qm, dm)) / (2 * h);
    for (int r = 0; r < kPoseBlockSize; ++r) {
      EXPECT_NEAR(out[r].v[k], numeric[r], 1e-7) << "row " << r << " column " << k;
      largest = std::max(largest, std::abs(numeric[r]));
    }
  }
  EXPECT_GT(largest, 0.5);  // the derivatives are not all zero
}

// robot.kinematics read from a simulated paper cell's cell.yaml, edited.
class KinematicsYaml : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto r = test::RunCellcal("simulate --scenario=paper_cell --seed=1 --out=" + dir_.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  // Inserts `block` (lines indented under robot:) into the robot section.
  void WithKinematics(const std::string& block) {
    ASSERT_TRUE(test::EditFile(dir_ / "cell.yaml", "robot:\n", "robot:\n" + block));
  }
  test::TempDir dir_;
};

TEST_F(KinematicsYaml, ReadsTheModelInDegreesMillimetresAndRadians) {
  WithKinematics(
      "  kinematics:\n"
      "    convention: modified_dh\n"
      "    joint_unit: deg\n"
      "    base: {translation_m: [0, 0, 0.5], quaternion_wxyz: [1, 0, 0, 0]}\n"
      "    joints:\n"
      "      - {name: shoulder, a_m: 0, alpha_deg: 0, d_mm: 333, theta_offset_deg: 90}\n"
      "      - {a_mm: -88, alpha_rad: -1.5707963267948966, d_m: 0}\n");
  const Dataset d = ReadDataset(dir_.path());
  ASSERT_TRUE(d.cell.robot.kinematics.has_value());
  const KinematicModel& m = *d.cell.robot.kinematics;
  EXPECT_EQ(m.convention, DhConvention::kModified);
  ASSERT_EQ(m.num_joints(), 2);
  EXPECT_EQ(m.joints[0].name, "shoulder");
  EXPECT_EQ(m.joints[1].name, "joint_2");
  EXPECT_NEAR(m.joints[0].d_m, 0.333, 1e-15);
  EXPECT_NEAR(m.joints[0].theta_offset_rad, kPi / 2, 1e-15);
  EXPECT_NEAR(m.joints[1].a_m, -0.088, 1e-15);
  EXPECT_NEAR(m.joints[1].alpha_rad, -kPi / 2, 1e-15);
  EXPECT_EQ(m.joints[1].theta_offset_rad, 0.0);
  EXPECT_NEAR(m.world_from_base.translation.z(), 0.5, 1e-15);
}

TEST_F(KinematicsYaml, ValidateListsTheModelAndSaysSnapshotsWithoutAnglesKeepTheReportedPoses) {
  WithKinematics(
      "  kinematics: {convention: dh, joint_unit: rad, joints: [{name: base, a_m: 0, alpha_deg: 90, d_m: "
      "0.16}]}\n");
  const auto r = test::RunCellcal("validate --json --dataset=" + dir_.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["kinematics"]["convention"], "dh");
  EXPECT_EQ(j["kinematics"]["joints"], nlohmann::json::array({"base"}));
  EXPECT_EQ(j["kinematics"]["snapshots_with_joint_angles"], 0);
  bool warned = false;
  for (const auto& w : j["warnings"])
    warned =
        warned || w.get<std::string>().find("30 of 30 snapshots carry no joint angles") != std::string::npos;
  EXPECT_TRUE(warned) << j["warnings"];
}

TEST_F(KinematicsYaml, WrittenAndReadAgainItIsTheSameModel) {
  Dataset d = ReadDataset(dir_.path());
  KinematicModel m = Ur5e();
  m.convention = DhConvention::kModified;
  m.joints[2].theta_offset_rad = -0.25;
  m.world_from_base = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())),
                           Eigen::Vector3d(0.5, 0, 0.02));
  m.last_from_flange.translation = Eigen::Vector3d(0, 0, 0.01);
  d.cell.robot.kinematics = m;
  test::TempDir again;
  WriteDataset(again.path(), d, nullptr);
  const KinematicModel read = *ReadDataset(again.path()).cell.robot.kinematics;
  EXPECT_EQ(read.convention, m.convention);
  ASSERT_EQ(read.num_joints(), m.num_joints());
  for (int i = 0; i < m.num_joints(); ++i) EXPECT_EQ(read.joints[i].name, m.joints[i].name);
  const std::vector<double> a = read.DhParameters(), b = m.DhParameters();
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-15) << i;
  std::mt19937 rng(5);
  const std::vector<double> q = RandomAngles(6, &rng);
  EXPECT_LT((ForwardKinematics(read, q).translation - ForwardKinematics(m, q).translation).norm(), 1e-14);
}

// The UR5e's model under robot:, its six joint columns added to snapshots.csv: joint j at snapshot row k is
// `value(j, k)` (degrees as written).
class JointColumns : public KinematicsYaml {
 protected:
  void SetUp() override {
    KinematicsYaml::SetUp();
    std::string joints;
    for (int j = 1; j <= 6; ++j)
      joints += "      - {name: j" + std::to_string(j) + ", a_m: 0, alpha_deg: 90, d_m: 0.1}\n";
    WithKinematics("  kinematics:\n    convention: dh\n    joint_unit: deg\n    joints:\n" + joints);
  }
  static double Value(int j, int k) { return 10.0 * j + 0.5 * k - 40.0; }
  // Rewrites snapshots.csv with the joint columns `names` after the pose columns (time_s stays last).
  void AddJoints(const std::vector<std::string>& names, const std::string& last_value = "") {
    std::istringstream in(test::ReadFile(dir_ / "snapshots.csv"));
    std::string out;
    int row = -1;
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') {
        out += line + "\n";
        continue;
      }
      std::string add;
      for (size_t j = 0; j < names.size(); ++j)
        add += "," + (row < 0 ? names[j]
                      : (row == 0 && j + 1 == names.size() && !last_value.empty())
                          ? last_value
                          : FormatDouble(Value(static_cast<int>(j) + 1, row)));
      out += line + add + "\n";
      ++row;
    }
    test::WriteFile(dir_ / "snapshots.csv", out);
  }
  std::vector<std::string> Names() const { return {"q_j1", "q_j2", "q_j3", "q_j4", "q_j5", "q_j6"}; }
};

TEST_F(JointColumns, AreReadInRadians) {
  AddJoints(Names());
  const Dataset d = ReadDataset(dir_.path());
  ASSERT_FALSE(d.snapshots.empty());
  for (size_t k = 0; k < d.snapshots.size(); ++k) {
    ASSERT_EQ(d.snapshots[k].joint_angles_rad.size(), 6u);
    for (int j = 0; j < 6; ++j)
      EXPECT_NEAR(d.snapshots[k].joint_angles_rad[j], DegToRad(Value(j + 1, static_cast<int>(k))), 1e-15);
    EXPECT_TRUE(d.snapshots[k].measured_world_from_flange.has_value());  // the flange poses stay
  }
}

TEST_F(JointColumns, AreOptionalAndWrittenBackAsRead) {
  EXPECT_TRUE(ReadDataset(dir_.path()).snapshots[0].joint_angles_rad.empty());
  AddJoints(Names());
  const Dataset d = ReadDataset(dir_.path());
  test::TempDir again;
  WriteDataset(again.path(), d, nullptr);
  const Dataset e = ReadDataset(again.path());
  ASSERT_EQ(e.snapshots.size(), d.snapshots.size());
  for (size_t k = 0; k < d.snapshots.size(); ++k)
    for (int j = 0; j < 6; ++j)
      EXPECT_NEAR(e.snapshots[k].joint_angles_rad[j], d.snapshots[k].joint_angles_rad[j], 1e-15);
}

TEST_F(JointColumns, MistakesNameTheColumn) {
  const std::string original = test::ReadFile(dir_ / "snapshots.csv");
  const auto error_of = [&]() -> std::string {
    try {
      ReadDataset(dir_.path());
    } catch (const InputError& e) {
      return e.what();
    } catch (const InputErrors& e) {
      return e.what();
    }
    return "accepted";
  };
  AddJoints(Names(), "ninety");
  std::string e = error_of();
  EXPECT_NE(e.find("snapshots.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("column q_j6"), std::string::npos) << e;
  EXPECT_NE(e.find("joint_unit"), std::string::npos) << e;
  test::WriteFile(dir_ / "snapshots.csv", original);
  AddJoints({"q_j1", "q_j2", "q_j3"});  // not every joint
  e = error_of();
  EXPECT_NE(e.find("header"), std::string::npos) << e;
}

TEST_F(KinematicsYaml, WithoutItTheRobotHasNoModel) {
  EXPECT_FALSE(ReadDataset(dir_.path()).cell.robot.kinematics.has_value());
}

// Every mistake is refused with the file, the field and what was expected.
TEST_F(KinematicsYaml, MistakesNameTheField) {
  const struct {
    std::string block;
    std::vector<std::string> expect;
  } cases[] = {
      {"  kinematics: {convention: hd, joint_unit: rad, joints: [{a_m: 0, alpha_deg: 90, d_m: 0.1}]}\n",
       {"cell.yaml", "robot.kinematics.convention", "expected dh", "'hd'"}},
      {"  kinematics: {convention: dh, joint_unit: rad, joints: [{a_m: 0, alpha_deg: 90, d_m: 0.1}, {a_m: 0, "
       "d_m: 0}]}\n",
       {"cell.yaml", "robot.kinematics.joints[1].alpha_deg", "missing field"}},
      {"  kinematics: {convention: dh, joint_unit: rad, joints: [{a_m: 0, alpha_deg: 90, alpha_rad: 1, d_m: "
       "0.1}]}\n",
       {"robot.kinematics.joints[0].alpha_rad", "not both"}},
      {"  kinematics: {convention: dh, joint_unit: rad, joints: [{name: j, a_m: 0, alpha_deg: 0, d_m: 0}, "
       "{name: j, a_m: 0, "
       "alpha_deg: 0, d_m: 0}]}\n",
       {"robot.kinematics.joints[1].name", "a second joint named 'j'"}},
      {"  kinematics: {convention: dh, joint_unit: rad, joints: []}\n",
       {"robot.kinematics.joints", "at least one joint"}},
      {"  kinematics: {convention: dh, joint_unit: rad, joints: [{a_m: 0, alpha_deg: 0, d_m: 0, offset_deg: "
       "3}]}\n",
       {"robot.kinematics.joints[0].offset_deg", "unknown field"}},
  };
  const std::string original = test::ReadFile(dir_ / "cell.yaml");
  for (const auto& c : cases) {
    test::WriteFile(dir_ / "cell.yaml", original);
    WithKinematics(c.block);
    try {
      ReadDataset(dir_.path());
      ADD_FAILURE() << "accepted: " << c.block;
    } catch (const InputError& e) {
      for (const std::string& s : c.expect)
        EXPECT_NE(std::string(e.what()).find(s), std::string::npos) << e.what();
    } catch (const InputErrors& e) {
      for (const std::string& s : c.expect)
        EXPECT_NE(std::string(e.what()).find(s), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace cellcal
