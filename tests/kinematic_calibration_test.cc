// The arm's kinematics in the solve (issue 26): the identifiability analysis against what the geometry of
// the UR5e says must alias (the first joint with the base, the last joint with the flange mounts, the d of
// three parallel axes with each other), and the kinematic_arm scenario solved with and without the model,
// its DH corrections checked against the simulated truth within their own sigmas.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "problems/kinematic_identifiability.h"
#include "tests/test_util.h"

namespace cellcal {
namespace {

using test::RunCellcal;
using test::RunResult;
using test::TempDir;

std::vector<std::vector<double>> GenericAngles(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  std::vector<std::vector<double>> q(count, std::vector<double>(6));
  for (auto& v : q)
    for (double& a : v) a = u(rng);
  return q;
}

const KinematicParameter& Find(const KinematicIdentifiability& id, const std::string& name) {
  for (const KinematicParameter& p : id.parameters)
    if (p.name == name) return p;
  ADD_FAILURE() << "no parameter " << name;
  return id.parameters.front();
}

TEST(KinematicIdentifiability, Ur5eAliasesAreTheOnesItsGeometryHas) {
  const KinematicIdentifiability id =
      AnalyseKinematics(Ur5eModel(), GenericAngles(30, 1), true, true, 1e-4, 1e-4);
  // 24 DH parameters; the base's six and the tool's six directions take 2 + 4 of them, and the d of the
  // three parallel axes (shoulder_lift, elbow, wrist_1) are seen only as their sum: 16 are left.
  EXPECT_EQ(id.NumEstimated(), 16);
  EXPECT_EQ(id.rank, 16);
  for (const char* name : {"shoulder_pan.theta_offset", "shoulder_pan.d"}) {
    EXPECT_FALSE(Find(id, name).estimated) << name;
    EXPECT_NE(Find(id, name).aliases.find("world frame"), std::string::npos) << Find(id, name).aliases;
  }
  for (const char* name : {"wrist_3.theta_offset", "wrist_3.d", "wrist_3.a", "wrist_3.alpha"}) {
    EXPECT_FALSE(Find(id, name).estimated) << name;
    EXPECT_NE(Find(id, name).aliases.find("flange mounts"), std::string::npos) << Find(id, name).aliases;
  }
  for (const char* name : {"elbow.d", "wrist_1.d"}) {
    EXPECT_FALSE(Find(id, name).estimated) << name;
    EXPECT_NE(Find(id, name).aliases.find("shoulder_lift.d"), std::string::npos) << Find(id, name).aliases;
  }
  for (const char* name : {"shoulder_lift.theta_offset", "elbow.a", "wrist_2.alpha", "shoulder_pan.a"})
    EXPECT_TRUE(Find(id, name).estimated) << name;
  // Each held parameter is named in a finding.
  int named = 0;
  for (const std::string& f : id.findings) named += f.find("aliases") != std::string::npos;
  EXPECT_EQ(named, 8);
}

TEST(KinematicIdentifiability, AWorldHeldByAFixedFrameFreesTheFirstJoint) {
  const KinematicIdentifiability id =
      AnalyseKinematics(Ur5eModel(), GenericAngles(30, 2), false, true, 1e-4, 1e-4);
  EXPECT_TRUE(Find(id, "shoulder_pan.theta_offset").estimated);
  EXPECT_TRUE(Find(id, "shoulder_pan.d").estimated);
  EXPECT_FALSE(Find(id, "wrist_3.theta_offset").estimated);
}

TEST(KinematicIdentifiability, AJointThatNeverMovesCannotShowItsOffset) {
  std::vector<std::vector<double>> q = GenericAngles(30, 3);
  for (auto& v : q) v[4] = 0.3;  // wrist_2 held still
  const KinematicIdentifiability id = AnalyseKinematics(Ur5eModel(), q, true, true, 1e-4, 1e-4);
  EXPECT_LT(id.NumEstimated(), 16);
}

TEST(KinematicIdentifiability, AJointThatHardlyMovesNamesTheCorrelationsItLeaves) {
  std::vector<std::vector<double>> q = GenericAngles(30, 6);
  for (auto& v : q) v[1] *= 0.02;  // shoulder_lift within 1.4 deg
  const KinematicIdentifiability id = AnalyseKinematics(Ur5eModel(), q, true, true, 1e-4, 1e-4);
  ASSERT_FALSE(id.correlations.empty());
  for (const KinematicCorrelation& c : id.correlations) EXPECT_GT(std::abs(c.value), 0.9);
  bool said = false;
  for (const std::string& f : id.findings)
    said = said ||
           f.find("shoulder_lift.theta_offset and elbow.theta_offset are correlated") != std::string::npos;
  EXPECT_TRUE(said);
  // Generic poses have none.
  EXPECT_TRUE(
      AnalyseKinematics(Ur5eModel(), GenericAngles(30, 6), true, true, 1e-4, 1e-4).correlations.empty());
}

TEST(KinematicIdentifiability, APriorLetsAnAliasedParameterBeEstimated) {
  KinematicModel m = Ur5eModel();
  m.joints[2].prior_sigma = {1e-3, 0, 1e-3, 0};  // elbow: a and d
  const KinematicIdentifiability id = AnalyseKinematics(m, GenericAngles(30, 4), true, true, 1e-4, 1e-4);
  EXPECT_TRUE(Find(id, "elbow.d").estimated);
  EXPECT_FALSE(Find(id, "elbow.d").aliases.empty());
  bool said = false;
  for (const std::string& f : id.findings)
    said = said || (f.find("elbow.d aliases") != std::string::npos && f.find("prior") != std::string::npos);
  EXPECT_TRUE(said);
}

TEST(KinematicIdentifiability, AParameterLeftOutOfEstimateIsHeld) {
  KinematicModel m = Ur5eModel();
  m.joints[1].estimate = std::array<bool, 4>{false, false, false, true};  // shoulder_lift: theta offset only
  const KinematicIdentifiability id = AnalyseKinematics(m, GenericAngles(30, 5), true, true, 1e-4, 1e-4);
  EXPECT_TRUE(Find(id, "shoulder_lift.theta_offset").estimated);
  EXPECT_FALSE(Find(id, "shoulder_lift.a").estimated);
  EXPECT_FALSE(Find(id, "shoulder_lift.d").requested);
  // elbow.d no longer aliases the held shoulder_lift.d: it carries the parallel axes' sum now.
  EXPECT_TRUE(Find(id, "elbow.d").estimated);
}

// The result's kinematic_calibration entries by parameter name.
std::map<std::string, YAML::Node> Calibration(const std::string& result) {
  std::map<std::string, YAML::Node> out;
  for (const YAML::Node& e : YAML::LoadFile(result)["kinematic_calibration"])
    out[e["parameter"].as<std::string>()] = e;
  return out;
}

TEST(KinematicSolve, TheArmsDhErrorsAreFoundWithinTheirSigmas) {
  TempDir dir;
  ASSERT_EQ(RunCellcal("simulate --scenario=kinematic_arm --seed=3 --out=" + dir.path()).exit_code, 0);
  const RunResult on = RunCellcal("solve --dataset=" + dir.path() + " --out=" + dir.path() + "/on.yaml");
  ASSERT_EQ(on.exit_code, 0) << on.err;
  const YAML::Node truth = YAML::LoadFile(dir.path() + "/truth.yaml")["kinematics"];
  ASSERT_TRUE(truth.IsMap());
  const auto calibration = Calibration(dir.path() + "/on.yaml");
  ASSERT_EQ(calibration.size(), 24u);
  int estimated = 0, moved = 0;
  for (const auto& [name, e] : calibration) {
    const bool length = e["unit"].as<std::string>() == "mm";
    const double truth_value =
        truth[name + (length ? "_m" : "_rad")].as<double>() * (length ? 1e3 : 180.0 / M_PI);
    const double error = e["calibrated"].as<double>() - truth_value;
    if (!e["estimated"].as<bool>()) {
      EXPECT_TRUE(e["aliases"]) << name << " is held without a reason";
      continue;
    }
    ++estimated;
    const double sigma = e["sigma"].as<double>();
    EXPECT_GT(sigma, 0) << name;
    EXPECT_LT(std::abs(error), 4.5 * sigma) << name << ": error " << error << " sigma " << sigma;
    // The nominal value was off by more than the sigma: the calibration moved it towards the truth.
    const double nominal_error = e["nominal"].as<double>() - truth_value;
    if (std::abs(nominal_error) > 5 * sigma) moved += std::abs(error) < std::abs(nominal_error);
  }
  EXPECT_EQ(estimated, 16);
  EXPECT_GE(moved, 5);
  EXPECT_EQ(YAML::LoadFile(dir.path() + "/on.yaml")["verdict"]["rating"].as<std::string>(), "good");
  // compare reports each parameter's error.
  const RunResult compare =
      RunCellcal("compare --json --truth=" + dir.path() + "/truth.yaml --result=" + dir.path() + "/on.yaml");
  ASSERT_EQ(compare.exit_code, 0) << compare.err;
  EXPECT_NE(compare.out.find("\"kinematics\""), std::string::npos);
  EXPECT_NE(compare.out.find("shoulder_lift.theta_offset_rad"), std::string::npos);
}

TEST(KinematicSolve, WithoutTheModelTheRobotsErrorsPassForNoise) {
  TempDir dir;
  ASSERT_EQ(RunCellcal("simulate --scenario=kinematic_arm --seed=4 --out=" + dir.path()).exit_code, 0);
  for (const char* mode : {"on", "off"}) {
    const RunResult r =
        RunCellcal("solve --json --kinematics=" + std::string(mode) + " --dataset=" + dir.path() +
                   " --out=" + dir.path() + "/" + mode + ".yaml");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  // The nominal model leaves millimetres in the reported poses: learned as robot noise several times the
  // declared 0.1 mm without the model, about it with the model.
  auto robot_translation_mm = [&](const std::string& file) {
    for (const YAML::Node& g : YAML::LoadFile(file)["noise"]["groups"])
      if (g["name"] && g["name"].as<std::string>() == "robot translation") return g["estimated"].as<double>();
    ADD_FAILURE() << "no robot translation group in " << file;
    return 0.0;
  };
  EXPECT_GT(robot_translation_mm(dir.path() + "/off.yaml"), 2.0 * 0.1);
  EXPECT_LT(robot_translation_mm(dir.path() + "/on.yaml"), 1.3 * 0.1);
  const RunResult compare_on =
      RunCellcal("compare --json --truth=" + dir.path() + "/truth.yaml --result=" + dir.path() + "/on.yaml");
  const RunResult compare_off =
      RunCellcal("compare --json --truth=" + dir.path() + "/truth.yaml --result=" + dir.path() + "/off.yaml");
  auto hand_eye_mm = [](const std::string& json) {
    const YAML::Node j = YAML::Load(json);
    for (const YAML::Node& f : j["frames"])
      if (f["name"].as<std::string>() == "camera/global_0") return f["translation_error_mm"].as<double>();
    return -1.0;
  };
  EXPECT_LT(hand_eye_mm(compare_on.out), hand_eye_mm(compare_off.out));
}

TEST(KinematicSolve, ValidateNamesTheAliasesBeforeAnySolve) {
  TempDir dir;
  ASSERT_EQ(RunCellcal("simulate --scenario=kinematic_arm --seed=5 --out=" + dir.path()).exit_code, 0);
  const RunResult r = RunCellcal("validate --json --dataset=" + dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const YAML::Node id = YAML::Load(r.out)["kinematics"]["identifiability"];
  ASSERT_TRUE(id.IsMap()) << r.out;
  EXPECT_EQ(id["estimated"].size(), 16u);
  std::map<std::string, std::string> held;
  for (const YAML::Node& h : id["held"])
    held[h["parameter"].as<std::string>()] = h["aliases"].as<std::string>();
  EXPECT_EQ(held.size(), 8u);
  EXPECT_NE(held["shoulder_pan.theta_offset"].find("world frame"), std::string::npos);
  EXPECT_NE(held["wrist_3.alpha"].find("flange mounts"), std::string::npos);
  EXPECT_EQ(held["wrist_1.d"], "shoulder_lift.d");
  const RunResult text = RunCellcal("validate --dataset=" + dir.path());
  EXPECT_NE(text.out.find("16 of 24 DH parameters identifiable"), std::string::npos) << text.out;
}

TEST(KinematicSolve, StagedHoldsTheCellAndFreesWhatItAnchors) {
  TempDir dir;
  ASSERT_EQ(RunCellcal("simulate --scenario=kinematic_arm --seed=6 --out=" + dir.path()).exit_code, 0);
  const RunResult r = RunCellcal("solve --kinematics_stages=staged --dataset=" + dir.path() +
                                 " --out=" + dir.path() + "/staged.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("camera/global_0            in world          t ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mm, held"), std::string::npos) << r.out;
  // The first stage's cameras and targets anchor the world and the flange: the first joint's offset and the
  // last joint's parameters are estimated in the second stage.
  const auto calibration = Calibration(dir.path() + "/staged.yaml");
  EXPECT_TRUE(calibration.at("shoulder_pan.theta_offset")["estimated"].as<bool>());
  EXPECT_TRUE(calibration.at("wrist_3.theta_offset")["estimated"].as<bool>());
  EXPECT_FALSE(calibration.at("elbow.d")["estimated"].as<bool>());
  const RunResult bad = RunCellcal("solve --kinematics_stages=later --dataset=" + dir.path() +
                                   " --out=" + dir.path() + "/x.yaml");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--kinematics_stages=later: expected joint or staged"), std::string::npos)
      << bad.err;
}

TEST(KinematicSolve, AModelThatIsNotTheRobotsIsRefusedAndAFactoryCalibrationNamed) {
  TempDir dir;
  ASSERT_EQ(RunCellcal("simulate --scenario=kinematic_arm --seed=8 --out=" + dir.path()).exit_code, 0);
  // The controller reports the declared model's poses: no warning.
  const RunResult clean = RunCellcal("validate --dataset=" + dir.path());
  EXPECT_EQ(clean.out.find("the declared kinematics puts the flange"), std::string::npos) << clean.out;
  // A model 2 mm off the controller's: named, and solved.
  ASSERT_TRUE(test::EditFile(dir / "cell.yaml", "d_m: 0.1333,", "d_m: 0.1353,"));
  const RunResult off = RunCellcal("validate --dataset=" + dir.path());
  EXPECT_NE(off.out.find("the controller reports another model"), std::string::npos) << off.out;
  EXPECT_EQ(RunCellcal("solve --quiet --dataset=" + dir.path() + " --out=" + (dir / "r.yaml")).exit_code, 0);
  // Radians read as degrees: refused, naming the field and the fixes.
  ASSERT_TRUE(test::EditFile(dir / "cell.yaml", "joint_unit: rad", "joint_unit: deg"));
  const RunResult refused =
      RunCellcal("solve --quiet --dataset=" + dir.path() + " --out=" + (dir / "r2.yaml"));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("robot.kinematics: the declared kinematics puts the flange"), std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("joint_unit"), std::string::npos) << refused.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "r2.yaml"));
  // validate refuses it as solve does.
  const RunResult validated = RunCellcal("validate --dataset=" + dir.path());
  EXPECT_EQ(validated.exit_code, 2);
  EXPECT_NE(validated.err.find("robot.kinematics: the declared kinematics puts the flange"),
            std::string::npos)
      << validated.err;
}

TEST(KinematicSolve, OnWithoutJointAnglesIsRefusedNamingWhatIsMissing) {
  TempDir dir;
  ASSERT_EQ(RunCellcal("simulate --scenario=eye_in_hand --seed=1 --out=" + dir.path()).exit_code, 0);
  const RunResult r =
      RunCellcal("solve --kinematics=on --dataset=" + dir.path() + " --out=" + dir.path() + "/r.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("robot.kinematics"), std::string::npos) << r.err;
  // A robot noise component declared exact would hold the flange at the reported pose: auto says it keeps
  // the reported poses, on refuses.
  TempDir arm;
  ASSERT_EQ(RunCellcal("simulate --scenario=kinematic_arm --seed=9 --out=" + arm.path()).exit_code, 0);
  ASSERT_TRUE(test::EditFile(arm / "cell.yaml", "rotation_deg: 0.01", "rotation_deg: 0"));
  const RunResult kept = RunCellcal("solve --dataset=" + arm.path() + " --out=" + (arm / "r.yaml"));
  EXPECT_NE(kept.out.find("the declared kinematic model is not used: robot.noise declares a component exact"),
            std::string::npos)
      << kept.out;
  const RunResult on =
      RunCellcal("solve --kinematics=on --dataset=" + arm.path() + " --out=" + (arm / "r.yaml"));
  EXPECT_EQ(on.exit_code, 2);
  EXPECT_NE(on.err.find("--kinematics=on: the kinematic model cannot be used"), std::string::npos) << on.err;
}

// montecarlo --json on kinematic_arm: kind kinematics consistent (ANEES in its 99 % band, from its degrees
// of freedom, 16 per trial), every parameter's RMSE near its Cramer-Rao bound, and the tool point on
// held-out poses from millimetres with the declared model to under 0.5 mm and 0.05 deg calibrated.
void CheckArmMonteCarlo(int trials, double max_rmse_over_crlb) {
  const RunResult r =
      RunCellcal("montecarlo --json --scenario=kinematic_arm --trials=" + std::to_string(trials));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const YAML::Node j = YAML::Load(r.out);
  EXPECT_EQ(j["failed"].as<int>(), 0);
  const YAML::Node k = j["kinds"]["kinematics"];
  ASSERT_TRUE(k.IsMap()) << r.out;
  const double dof = 16.0 * k["samples"].as<double>();
  const double band = 2.576 * std::sqrt(2.0 / dof);
  EXPECT_NEAR(k["anees_per_dof"].as<double>(), 1.0, band);
  ASSERT_EQ(j["kinematic_parameters"].size(), 16u);
  for (const YAML::Node& p : j["kinematic_parameters"]) {
    EXPECT_LT(p["rmse_over_crlb"].as<double>(), max_rmse_over_crlb) << p["parameter"].as<std::string>();
    EXPECT_GT(p["rmse_over_crlb"].as<double>(), 1.0 / max_rmse_over_crlb) << p["parameter"].as<std::string>();
  }
  EXPECT_GT(k["tool_point_mm_before"].as<double>(), 2.0);
  EXPECT_LT(k["tool_point_mm_before"].as<double>(), 10.0);
  EXPECT_LT(k["tool_point_mm_after"].as<double>(), 0.5);
  EXPECT_LT(k["tool_rotation_deg_after"].as<double>(), 0.05);
}

// 100 trials: an RMSE's own spread is about 7 %, so the bar is 1.2 (the slow study holds 1.1 on 300).
TEST(KinematicMonteCarlo, ConsistentNearTheBoundAndAccurateAtTheTool) { CheckArmMonteCarlo(100, 1.2); }

TEST(SlowKinematicMonteCarlo, EveryParameterWithinTenPercentOfItsBound) { CheckArmMonteCarlo(300, 1.1); }

}  // namespace
}  // namespace cellcal
