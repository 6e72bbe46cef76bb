// solve, compare, baseline and montecarlo as scripts use them: the result file appears only for a usable
// solution and carries every frame's covariance, compare's JSON has the documented keys and NEES, baseline's
// result reads in compare, montecarlo's JSON has its keys, and an ill-posed problem exits 3 writing nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "io/dataset_io.h"
#include "test_util.h"

namespace cellcal {
namespace {

using test::RunCellcal;
using test::TempDir;

// solve and compare as scripts use them: the result file appears only for a usable solution, compare's JSON
// has the documented keys, and an ill-posed problem exits 3 with the reason and writes nothing.
TEST(SolveAndCompare, ResultFileAndJsonContract) {
  TempDir tmp;
  const std::string ds = tmp / "eih", result = tmp / "result.yaml";
  ASSERT_EQ(RunCellcal("simulate --scenario=eye_in_hand --seed=3 --out=" + ds).exit_code, 0);
  const auto solve = RunCellcal("solve --quiet --dataset=" + ds + " --out=" + result);
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  EXPECT_NE(solve.out.find("reprojection RMS"), std::string::npos);
  const Truth back = ReadTruth(result);  // the result reads back in the truth schema
  EXPECT_NE(back.frames.Find("camera/arm"), nullptr);
  EXPECT_NE(back.frames.Find("target/chessboard"), nullptr);
  const std::string text = test::ReadFile(result);
  for (const char* key :
       {"kind: result", "solver:", "termination:", "final_cost:", "sigma0:", "reprojection_rms_px:",
        "per_camera:", "per_target:", "per_snapshot:", "robot_corrections:", "dropped:"})
    EXPECT_NE(text.find(key), std::string::npos) << key;
  const auto cmp = RunCellcal("compare --json --truth=" + ds + "/truth.yaml --result=" + result);
  ASSERT_EQ(cmp.exit_code, 0) << cmp.err;
  const auto j = nlohmann::json::parse(cmp.out);
  ASSERT_FALSE(j["frames"].empty());
  std::set<std::string> kinds;
  for (const auto& f : j["frames"]) {
    for (const char* k : {"name", "kind", "translation_error_mm", "rotation_error_deg"})
      EXPECT_TRUE(f.contains(k)) << k;
    kinds.insert(f["kind"].get<std::string>());
    EXPECT_LT(f["translation_error_mm"].get<double>(), 2.0) << f["name"];
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"hand_eye", "target", "flange"}));
  // Text for people.
  const auto table = RunCellcal("compare --truth=" + ds + "/truth.yaml --result=" + result);
  EXPECT_NE(table.out.find("camera/arm"), std::string::npos);
}

// `pixel_noise_px: learn` (what init writes, issue 24): the camera declares no noise, the solve learns it and
// uses the estimate, and the verdict has nothing to compare it with; a wrong guess declared as a value is
// named instead. --noise=declared with nothing declared is refused naming the camera and the field.
TEST(SolveAndCompare, ANoiseLeftToBeLearnedDoesNotLowerTheVerdict) {
  TempDir tmp;
  ASSERT_EQ(RunCellcal("simulate --scenario=eye_in_hand --seed=2 --out=" + (tmp / "ds")).exit_code, 0);
  std::string cell = test::ReadFile(tmp / "ds/cell.yaml");
  const std::string declared = "pixel_noise_px: 0.3";
  ASSERT_NE(cell.find(declared), std::string::npos);
  auto solve = [&](const std::string& value, const std::string& flags) {
    std::string c = cell;
    c.replace(c.find(declared), declared.size(), "pixel_noise_px: " + value);
    test::WriteFile(tmp / "ds/cell.yaml", c);
    return RunCellcal("solve --quiet --json " + flags + " --dataset=" + (tmp / "ds") +
                      " --out=" + (tmp / "r.yaml"));
  };
  auto noise_reason = [](const nlohmann::json& j) {
    for (const auto& r : j["verdict"]["reasons"])
      if (r["finding"].get<std::string>().find("camera/arm pixels") != std::string::npos) return true;
    return false;
  };
  const auto guessed = solve("1.5", "");  // a guess five times the simulated 0.3 px, declared as a value
  ASSERT_EQ(guessed.exit_code, 0) << guessed.err;
  EXPECT_TRUE(noise_reason(nlohmann::json::parse(guessed.out))) << guessed.out;
  const auto learned = solve("learn", "");
  ASSERT_EQ(learned.exit_code, 0) << learned.err;
  const auto j = nlohmann::json::parse(learned.out);
  EXPECT_FALSE(noise_reason(j)) << learned.out;
  bool found = false;
  for (const auto& g : j["noise"]["groups"])
    if (g["name"].get<std::string>() == "camera/arm pixels") {
      found = true;
      EXPECT_NEAR(g["used"].get<double>(), 0.3, 0.06) << "the learned value is used";
      EXPECT_DOUBLE_EQ(g["used"].get<double>(), g["estimated"].get<double>());
    }
  EXPECT_TRUE(found);
  EXPECT_EQ(RunCellcal("validate --dataset=" + (tmp / "ds")).exit_code, 0);
  const auto refused = solve("learn", "--noise=declared");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("arm: pixel_noise_px: learn"), std::string::npos) << refused.err;
}

TEST(SolveAndCompare, IllPosedProblemExits3AndWritesNothing) {
  TempDir tmp;
  const std::string ds = tmp / "one", result = tmp / "result.yaml";
  ASSERT_EQ(RunCellcal("simulate --scenario=eye_in_hand --snapshots=1 --seed=1 --out=" + ds).exit_code, 0);
  const auto r = RunCellcal("solve --quiet --dataset=" + ds + " --out=" + result);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("hand-eye"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(result));
  // Bad options are bad input.
  EXPECT_EQ(RunCellcal("solve --dataset=" + ds + " --out=" + result + " --loss=square").exit_code, 2);
  EXPECT_EQ(RunCellcal("solve --dataset=" + ds + " --out=" + result + " --outlier_sigma=1").exit_code, 2);
  EXPECT_EQ(RunCellcal("compare --truth=" + ds + "/truth.yaml").exit_code, 2);
}

// The covariance as scripts see it: every estimated frame of a result carries a 6x6 covariance that reads
// back, compare reports NEES, a user point is propagated, and a rank-deficient problem exits 3 naming the
// direction.
TEST(Uncertainty, ResultCarriesCovarianceAndCompareReportsNees) {
  TempDir tmp;
  const std::string ds = tmp / "pc", result = tmp / "result.yaml";
  ASSERT_EQ(RunCellcal("simulate --scenario=paper_cell --seed=4 --out=" + ds).exit_code, 0);
  const auto solve =
      RunCellcal("solve --quiet --point_in_object=0.1,-0.05,0.2 --dataset=" + ds + " --out=" + result);
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  EXPECT_NE(solve.out.find("95% ellipsoid"), std::string::npos) << solve.out;
  const Truth back = ReadTruth(result);
  for (const Frame& f : back.frames.frames) {
    ASSERT_TRUE(f.covariance.has_value()) << f.name;
    EXPECT_GT(f.covariance->diagonal().minCoeff(), 0) << f.name;
  }
  const std::string text = test::ReadFile(result);
  EXPECT_NE(text.find("object/box@session_0:point 0"), std::string::npos);
  EXPECT_NE(text.find("ellipsoid95_semi_axes_mm"), std::string::npos);
  EXPECT_NE(text.find("covariance_mm2"), std::string::npos);
  EXPECT_NE(text.find("variance_factor"), std::string::npos);
  const auto cmp = RunCellcal("compare --json --truth=" + ds + "/truth.yaml --result=" + result);
  const auto j = nlohmann::json::parse(cmp.out);
  double sum = 0;
  int n = 0;
  for (const auto& f : j["frames"]) {
    ASSERT_TRUE(f.contains("nees")) << f["name"];
    sum += f["nees"].get<double>(), ++n;
  }
  // 30 flange poses and 11 static frames: the mean NEES of 6-dof errors is near 6.
  EXPECT_GT(sum / n, 3.0);
  EXPECT_LT(sum / n, 10.0);
}

TEST(BaselineCommand, WritesAResultThatCompareReads) {
  TempDir tmp;
  const std::string ds = tmp / "pc", out = tmp / "baseline.yaml";
  ASSERT_EQ(RunCellcal("simulate --scenario=paper_cell --seed=2 --out=" + ds).exit_code, 0);
  for (const std::string method : {"per_marker", "per_image"}) {
    const auto r = RunCellcal("baseline --method=" + method + " --dataset=" + ds + " --out=" + out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string text = test::ReadFile(out);
    EXPECT_NE(text.find("global_objects:"), std::string::npos);
    EXPECT_NE(text.find("translation_std_mm"), std::string::npos);
    const auto cmp = RunCellcal("compare --json --truth=" + ds + "/truth.yaml --result=" + out);
    ASSERT_EQ(cmp.exit_code, 0) << cmp.err;
    std::set<std::string> kinds;
    const auto parsed = nlohmann::json::parse(cmp.out);
    for (const auto& f : parsed["frames"]) kinds.insert(f["kind"].get<std::string>());
    EXPECT_EQ(kinds, (std::set<std::string>{"camera", "hand_eye", "target", "object"}));
  }
  EXPECT_EQ(RunCellcal("baseline --method=median --dataset=" + ds + " --out=" + out).exit_code, 2);
  const std::string mc = tmp / "mc";
  ASSERT_EQ(RunCellcal("simulate --scenario=multi_camera --seed=1 --out=" + mc).exit_code, 0);
  EXPECT_EQ(RunCellcal("baseline --dataset=" + mc + " --out=" + out).exit_code, 3);
}

TEST(MonteCarloCommand, JsonWithBaseline) {
  const auto r = RunCellcal("montecarlo --scenario=paper_cell --trials=4 --baseline --json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k :
       {"anees_per_dof", "anees_interval", "rmse_translation_mm", "crlb_translation_mm", "rmse_rotation_deg",
        "crlb_rotation_deg", "baseline_rmse_translation_mm", "ratio_translation"})
    EXPECT_TRUE(j["kinds"]["object"].contains(k)) << k;
  EXPECT_TRUE(j["kinds"].contains("object_global"));
}

}  // namespace
}  // namespace cellcal
