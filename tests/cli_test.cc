// The cellcal binary as scripts use it: help per command, the validate JSON contract (keys cameras, targets,
// snapshots, observations), exit code 2 for unknown commands, foreign flags and bad overrides, and nothing
// written when simulate refuses its input.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "io/dataset_io.h"
#include "test_util.h"

namespace cellcal {
namespace {

using test::RunCellcal;
using test::TempDir;

TEST(Cli, HelpListsCommandsAndTheirFlags) {
  const auto main_help = RunCellcal("--help");
  EXPECT_EQ(main_help.exit_code, 0);
  EXPECT_NE(main_help.out.find("validate"), std::string::npos);
  EXPECT_NE(main_help.out.find("simulate"), std::string::npos);
  const auto sim_help = RunCellcal("simulate --help");
  EXPECT_EQ(sim_help.exit_code, 0);
  for (const char* flag :
       {"--scenario", "--seed", "--out", "--pixel_noise", "--robot_noise_mm", "--robot_noise_deg",
        "--marker_noise_mm", "--marker_noise_deg", "--outliers", "--snapshots"})
    EXPECT_NE(sim_help.out.find(flag), std::string::npos) << flag;
  EXPECT_EQ(sim_help.out.find("--dataset"), std::string::npos) << "validate's flag listed under simulate";
}

TEST(Cli, BadCommandsAndFlagsExitWith2) {
  EXPECT_EQ(RunCellcal("").exit_code, 2);
  EXPECT_EQ(RunCellcal("calibrate-everything").exit_code, 2);
  const auto foreign = RunCellcal("validate --dataset=x --scenario=paper_cell");
  EXPECT_EQ(foreign.exit_code, 2);
  EXPECT_NE(foreign.err.find("--scenario"), std::string::npos);
  EXPECT_EQ(RunCellcal("validate --no_such_flag=1").exit_code, 2);
  const auto bad_value = RunCellcal("simulate --seed=abc --out=x");
  EXPECT_EQ(bad_value.exit_code, 2);
  EXPECT_NE(bad_value.err.find("--seed=abc"), std::string::npos) << bad_value.err;
  EXPECT_EQ(RunCellcal("simulate --out").exit_code, 2);  // a value is required
  const auto missing = RunCellcal("validate");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--dataset"), std::string::npos);
}

TEST(Cli, SimulateRefusesBadInputAndWritesNothing) {
  TempDir tmp;
  const std::string out = tmp / "never";
  for (const std::string args : {"--pixel_noise=-1", "--outliers=0.9", "--snapshots=0",
                                 "--scenario=moon_base", "--robot_noise_deg=nan"}) {
    const auto r = RunCellcal("simulate --seed=1 --out=" + out + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_NE(r.err.find(args.substr(0, args.find('='))), std::string::npos)
        << "message should name the flag: " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
  EXPECT_EQ(RunCellcal("simulate --scenario=paper_cell").exit_code, 2);  // no --out
}

TEST(Cli, ValidateJsonCountsMatchTheDataset) {
  TempDir tmp;
  const std::string ds = tmp / "mo";
  ASSERT_EQ(RunCellcal("simulate --scenario=multi_object --seed=2 --out=" + ds).exit_code, 0);
  const auto r = RunCellcal("validate --json --dataset=" + ds);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const Dataset d = ReadDataset(ds);
  EXPECT_EQ(j["cameras"], d.cell.cameras.size());
  EXPECT_EQ(j["targets"], d.cell.targets.size());
  EXPECT_EQ(j["snapshots"], d.snapshots.size());
  EXPECT_EQ(j["observations"], d.observations.size());
  EXPECT_EQ(j["objects"], 3);
  EXPECT_EQ(j["sessions"], 2);
  long sum = 0;
  for (const auto& [name, v] : j["observations_per_camera"].items()) sum += v["points"].get<long>();
  EXPECT_EQ(sum, static_cast<long>(d.observations.size()));
  sum = 0;
  for (const auto& [name, v] : j["observations_per_target"].items()) sum += v["points"].get<long>();
  EXPECT_EQ(sum, static_cast<long>(d.observations.size()));
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];
  // Text for people names every camera.
  const auto text = RunCellcal("validate --dataset=" + ds);
  for (const auto& c : d.cell.cameras) EXPECT_NE(text.out.find(c.name), std::string::npos);
}

TEST(Cli, ValidateWarnsAboutARepeatedStaticImage) {
  TempDir tmp;
  const std::string ds = tmp / "pc";
  ASSERT_EQ(RunCellcal("simulate --scenario=paper_cell --seed=1 --out=" + ds).exit_code, 0);
  // Copy a fixed camera's view of the object into a second snapshot.
  std::string obs = test::ReadFile(ds + "/observations.csv");
  obs += "5,global_0,box_m0,0,300,300\n";
  test::WriteFile(ds + "/observations.csv", obs);
  const auto r = RunCellcal("validate --json --dataset=" + ds);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_NE(j["warnings"][0].get<std::string>().find("global_0"), std::string::npos);
}

TEST(Cli, SimulateIsByteIdenticalForTheSameSeed) {
  TempDir tmp;
  ASSERT_EQ(RunCellcal("simulate --scenario=eye_to_hand --seed=9 --out=" + (tmp / "a")).exit_code, 0);
  ASSERT_EQ(RunCellcal("simulate --scenario=eye_to_hand --seed=9 --out=" + (tmp / "b")).exit_code, 0);
  for (const char* f : {"cell.yaml", "snapshots.csv", "observations.csv", "truth.yaml"})
    EXPECT_EQ(test::ReadFile(tmp / (std::string("a/") + f)), test::ReadFile(tmp / (std::string("b/") + f)))
        << f;
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// The committed example datasets are what the command in datasets/README.md writes, and they validate.
TEST(BundledDatasets, AreValidAndReproducible) {
  const std::string readme = test::ReadFile(std::string(CELLCAL_SOURCE_DIR) + "/datasets/README.md");
  for (const std::string name : {"paper_cell", "eye_in_hand"}) {
    const std::string dir = std::string(CELLCAL_SOURCE_DIR) + "/datasets/" + name;
    const std::string args = "simulate --scenario=" + name + " --seed=1 --out=datasets/" + name;
    EXPECT_NE(readme.find("cellcal " + args), std::string::npos)
        << "datasets/README.md lacks the command for " << name;
    TempDir tmp;
    ASSERT_EQ(RunCellcal("simulate --scenario=" + name + " --seed=1 --out=" + (tmp / "x")).exit_code, 0);
    for (const char* f : {"cell.yaml", "snapshots.csv", "observations.csv", "truth.yaml"})
      EXPECT_EQ(test::ReadFile(dir + "/" + f), test::ReadFile(tmp / (std::string("x/") + f)))
          << "datasets/" << name << "/" << f
          << " is stale: regenerate it with the command in datasets/README.md";
    EXPECT_EQ(RunCellcal("validate --dataset=" + dir).exit_code, 0);
  }
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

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

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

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

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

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

namespace cellcal {
namespace {

// Robot poses from one file per snapshot, in each form controllers and tools write.
TEST(ImportPoses, EveryFileFormReadsToTheSamePose) {
  TempDir tmp;
  test::WriteFile(
      tmp / "cell.yaml",
      "format: 1\nrobot:\n  noise: {translation_mm: 0.1, rotation_deg: 0.01}\n  poses: {length_unit: mm, "
      "rotation: rotation_vector_rad}\n"
      "cameras:\n  - {name: arm, mount: flange, pixel_noise_px: 0.3,\n"
      "     intrinsics: {width_px: 640, height_px: 480, fx_px: 600, fy_px: 600, cx_px: 320, cy_px: 240}}\n"
      "targets:\n  - {name: board, kind: chessboard, cols: 9, rows: 6, square_mm: 25, mount: world}\n");
  // The pose: 90 deg about z, translation (100, 200, 300) mm.
  test::WriteFile(tmp / "p_1.yaml",
                  "rows: 6\ncols: 1\ndata:\n  - [100]\n  - [200]\n  - [300]\n  - [0]\n  - [0]\n  - "
                  "[1.5707963267948966]\n");
  test::WriteFile(tmp / "p_2.csv", "100, 200, 300, 0, 0, 1.5707963267948966\n");
  test::WriteFile(tmp / "p_3.txt", "# a 4x4 transform, mm\n0 -1 0 100\n1 0 0 200\n0 0 1 300\n0 0 0 1\n");
  test::WriteFile(tmp / "p_4.csv",
                  "100 200 300 0.7071067811865476 0 0 0.7071067811865476\n");  // 7 values: translation +
                                                                               // quaternion w,x,y,z
  // Flat key-value files as ROS tools and industrial_calibration write them (units as cell.yaml declares).
  test::WriteFile(tmp / "p_5.yaml",
                  "x: 100\ny: 200\nz: 300\nqx: 0\nqy: 0\nqz: 0.7071067811865476\nqw: 0.7071067811865476\n");
  test::WriteFile(tmp / "p_6.yaml",
                  "position: {x: 100, y: 200, z: 300}\norientation: {x: 0, y: 0, z: 0.7071067811865476, w: "
                  "0.7071067811865476}\n");
  test::WriteFile(
      tmp / "p_7.txt",
      "x = 100\ny = 200\nz = 300\nqx = 0\nqy = 0\nqz = 0.7071067811865476\nqw = 0.7071067811865476\n");
  // A relative pattern is relative to the dataset directory.
  const auto r = RunCellcal("import-poses --dataset=" + tmp.path() + " '--pattern=p_{snapshot}.*'");
  // The pattern's extension is a glob here; each file is read by its own extension.
  ASSERT_EQ(r.exit_code, 0) << r.err;
  test::WriteFile(tmp / "observations.csv", "snapshot,camera,target,point,u_px,v_px\n");
  const Dataset d = ReadDataset(tmp.path());
  ASSERT_EQ(d.snapshots.size(), 7u);
  const Pose expected(QuaternionFromRotationVector({0, 0, kPi / 2}), Eigen::Vector3d(0.1, 0.2, 0.3));
  for (const Snapshot& s : d.snapshots)
    test::ExpectPoseNear(*s.measured_world_from_flange, expected, 1e-9, "snapshot " + std::to_string(s.id));
  test::WriteFile(tmp / "p_8.csv", "100, 200, x\n");
  const auto bad =
      RunCellcal("import-poses --dataset=" + tmp.path() + " '--pattern=" + (tmp / "p_{snapshot}") + ".*'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("p_8.csv:1"), std::string::npos) << bad.err;
  std::filesystem::remove(tmp / "p_8.csv");
  test::WriteFile(tmp / "p_9.yaml", "x: 100\ny: 200\nz: 300\nqx: 0\nqy: 0\nqz: 0.7\nqw: 0.7\n");
  const auto norm = RunCellcal("import-poses --dataset=" + tmp.path() + " '--pattern=p_{snapshot}.*'");
  EXPECT_EQ(norm.exit_code, 2);
  EXPECT_NE(norm.err.find("p_9.yaml"), std::string::npos) << norm.err;
  EXPECT_NE(norm.err.find("expected a unit quaternion"), std::string::npos) << norm.err;
}

}  // namespace
}  // namespace cellcal

namespace cellcal::test {
// The benchmark measures both formulations on the same problem: they must find the same estimate (far below
// a sigma), and every step it reports must be there. Timings are printed, never asserted.
TEST(Cli, BenchFindsTheSameEstimateWithBothFormulations) {
  const RunResult r = RunCellcal("bench --scenario=paper_cell --repetitions=1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["cases"].size(), 1u);
  const auto& c = j["cases"][0];
  EXPECT_GT(c["corners"].get<int>(), 100);
  for (const char* key : {"read_seconds", "initialize_seconds", "peak_mb"})
    EXPECT_GT(c[key].get<double>(), 0) << key;
  EXPECT_GT(c["evaluate"]["fast_ns_per_corner"].get<double>(), 0);
  EXPECT_GT(c["evaluate"]["reference_ns_per_corner"].get<double>(), 0);
  EXPECT_LT(c["plain_solve"]["largest_difference_sigmas"].get<double>(), 1e-3);
  EXPECT_GT(c["solve"]["phases"].size(), 3u);
  EXPECT_GT(c["solve"]["covariance_seconds"].get<double>(), 0);
}

TEST(Cli, BenchRefusesABadSweep) {
  const RunResult r = RunCellcal("bench --sweep=30,abc");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--sweep"), std::string::npos) << r.err;
  const RunResult both = RunCellcal("bench --sweep=30 --snapshots=40");
  EXPECT_EQ(both.exit_code, 2);
}
}  // namespace cellcal::test

namespace cellcal {
namespace {

// `solve --json`: the summary for scripts, the same numbers as the result file it wrote.
TEST(Cli, SolveJsonSummaryMatchesTheResultFile) {
  test::TempDir tmp;
  const test::RunResult r =
      test::RunCellcal("solve --quiet --json --dataset=" + std::string(CELLCAL_SOURCE_DIR) +
                       "/datasets/paper_cell --out=" + (tmp / "result.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const YAML::Node result = YAML::LoadFile(tmp / "result.yaml");
  EXPECT_EQ(j["verdict"]["rating"].get<std::string>(), result["verdict"]["rating"].as<std::string>());
  EXPECT_DOUBLE_EQ(j["solver"]["sigma0"].get<double>(), result["solver"]["sigma0"].as<double>());
  EXPECT_DOUBLE_EQ(j["reprojection_rms_px"]["overall"]["rms_px"].get<double>(),
                   result["reprojection_rms_px"]["overall"]["rms_px"].as<double>());
  EXPECT_EQ(j["reprojection_rms_px"]["per_camera"].size(), 3u);
  EXPECT_EQ(j["noise"]["groups"].size(), result["noise"]["groups"].size());
  EXPECT_EQ(j["noise"]["mode"].get<std::string>(), "estimated");
  EXPECT_EQ(j["dropped"]["points"].get<long>(), static_cast<long>(result["dropped"].size()));
  EXPECT_FALSE(j["timing_s"].empty());
  bool hand_eye = false;
  for (const auto& u : j["uncertainty"]) hand_eye |= u["frame"].get<std::string>() == "camera/arm";
  EXPECT_TRUE(hand_eye);
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// Every command's --help lists exactly the flags its usage names, each in that command's own words.
TEST(Cli, EveryCommandsHelpShowsOnlyItsOwnFlags) {
  const test::RunResult main_help = test::RunCellcal("--help");
  ASSERT_EQ(main_help.exit_code, 0);
  std::vector<std::string> commands;
  std::stringstream ss(main_help.out.substr(main_help.out.find("commands:\n") + 10));
  for (std::string line; std::getline(ss, line) && line.rfind("  ", 0) == 0;) {
    std::stringstream words(line);
    std::string name;
    words >> name;
    commands.push_back(name);
  }
  ASSERT_GE(commands.size(), 13u);
  auto flags_in = [](const std::string& text) {
    std::set<std::string> out;
    for (size_t at = text.find("--"); at != std::string::npos; at = text.find("--", at + 2)) {
      size_t end = at + 2;
      while (end < text.size() && (std::isalnum(static_cast<unsigned char>(text[end])) || text[end] == '_'))
        ++end;
      std::string name = text.substr(at + 2, end - at - 2);
      if (name.empty()) continue;
      out.insert(name);
    }
    return out;
  };
  for (const std::string& c : commands) {
    SCOPED_TRACE(c);
    const test::RunResult h = test::RunCellcal(c + " --help");
    ASSERT_EQ(h.exit_code, 0);
    const size_t usage = h.out.find("usage: "), flags = h.out.find("\nflags:\n");
    ASSERT_NE(usage, std::string::npos);
    ASSERT_NE(flags, std::string::npos);
    std::set<std::string> in_usage = flags_in(h.out.substr(usage, flags - usage)), listed;
    for (std::string name : std::set<std::string>(in_usage))
      if (name.rfind("no", 0) == 0 && h.out.find("\n  --" + name.substr(2) + " (") != std::string::npos)
        in_usage.erase(name), in_usage.insert(name.substr(2));
    std::stringstream body(h.out.substr(flags + 8));
    for (std::string line; std::getline(body, line);) {
      if (line.rfind("  --", 0) == 0) {
        listed.insert(line.substr(4, line.find(' ', 4) - 4));
        continue;
      }
      // A description in the command's own words: no other command's name as its label, no list of commands.
      for (const std::string& other : commands) EXPECT_NE(line.rfind("      " + other + ": ", 0), 0u) << line;
      EXPECT_EQ(line.find("(simulate, render)"), std::string::npos) << line;
    }
    EXPECT_EQ(in_usage, listed);
  }
}

// One flag of a command's --help: its name, its type, and whether it is required.
struct HelpFlag {
  std::string name, type;
  bool required = false;
};

std::vector<HelpFlag> HelpFlags(const std::string& help) {
  std::vector<HelpFlag> out;
  std::stringstream body(help.substr(help.find("\nflags:\n") + 8));
  for (std::string line; std::getline(body, line);) {
    if (line.rfind("  --", 0) != 0) continue;
    const size_t open = line.find(" ("), close = line.find_first_of(",)", open);
    out.push_back({line.substr(4, open - 4), line.substr(open + 2, close - open - 2),
                   line.find(", required)") != std::string::npos});
  }
  return out;
}

// Whether the usage line writes the flag as required: --NAME without a bracket before it.
bool WrittenRequired(const std::string& usage, const std::string& name) {
  for (size_t at = usage.find("--" + name); at != std::string::npos; at = usage.find("--" + name, at + 2)) {
    const size_t end = at + 2 + name.size();
    const bool whole =
        end == usage.size() || !(std::isalnum(static_cast<unsigned char>(usage[end])) || usage[end] == '_');
    if (whole && (at == 0 || usage[at - 1] != '[')) return true;
  }
  return false;
}

// The parser accepts exactly the flags a command's --help lists: all of them at once (each with a value of
// its type, before --help so that nothing runs), and none of another command's. A flag the help calls
// required is written without brackets in the usage, and the command refuses to run without it.
TEST(Cli, EveryCommandAcceptsExactlyTheFlagsItsHelpLists) {
  const test::RunResult main_help = test::RunCellcal("--help");
  std::map<std::string, std::vector<HelpFlag>> flags;
  std::map<std::string, std::string> usage;
  std::stringstream ss(main_help.out.substr(main_help.out.find("commands:\n") + 10));
  for (std::string line; std::getline(ss, line) && line.rfind("  ", 0) == 0;) {
    const std::string c = line.substr(2, line.find(' ', 2) - 2);
    const test::RunResult h = test::RunCellcal(c + " --help");
    ASSERT_EQ(h.exit_code, 0) << c;
    flags[c] = HelpFlags(h.out);
    const size_t at = h.out.find("usage: ") + 7;
    usage[c] = h.out.substr(at, h.out.find("\n       cellcal", at) - at);  // the first usage line
    usage[c] = usage[c].substr(0, usage[c].find("\n\nflags:"));
  }
  ASSERT_GE(flags.size(), 13u);
  std::set<std::string> every;
  for (const auto& [c, list] : flags)
    for (const HelpFlag& f : list) every.insert(f.name);
  for (const auto& [c, list] : flags) {
    SCOPED_TRACE(c);
    std::string args;
    std::set<std::string> own;
    for (const HelpFlag& f : list) {
      own.insert(f.name);
      args += " --" + f.name + "=" + (f.type == "bool" ? "true" : f.type == "string" ? "x" : "1");
      EXPECT_EQ(WrittenRequired(usage[c], f.name), f.required) << f.name << " in " << usage[c];
    }
    const test::RunResult all = test::RunCellcal(c + args + " --help");
    EXPECT_EQ(all.exit_code, 0) << all.err;
    for (const std::string& other : every)
      if (!own.count(other)) {
        const test::RunResult foreign = test::RunCellcal(c + " --" + other + "=1");
        EXPECT_EQ(foreign.exit_code, 2) << other;
        EXPECT_NE(foreign.err.find("unknown flag --" + other), std::string::npos) << foreign.err;
        break;  // one foreign flag per command is enough to show the list is enforced
      }
    for (const HelpFlag& f : list)
      if (f.required) {
        const test::RunResult missing = test::RunCellcal(c);
        EXPECT_EQ(missing.exit_code, 2);
        EXPECT_NE(missing.err.find("--" + f.name + ": missing"), std::string::npos) << missing.err;
        break;  // the first required flag is the one named
      }
  }
}

}  // namespace
}  // namespace cellcal
