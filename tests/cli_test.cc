// The cellcal binary's command line as scripts use it: help per command, every command's help listing exactly
// the flags it accepts, the validate and solve --json contracts, bench's two formulations agreeing, exit code
// 2 for unknown commands, foreign flags and bad overrides, and nothing written when simulate refuses its
// input.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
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

// What a user of other command lines types (issue 24): --version, `help CMD`, "--flag value", a suggestion
// for a mistyped command or flag, and with --json an error object on stdout for scripts.
TEST(Cli, VersionHelpSpacedValuesSuggestionsAndJsonErrors) {
  const auto version = RunCellcal("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_TRUE(std::regex_search(version.out, std::regex("^cellcal [0-9]+\\.[0-9]+\\.[0-9]+"))) << version.out;
  const auto help = RunCellcal("help solve");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_EQ(help.out, RunCellcal("solve --help").out);
  EXPECT_EQ(RunCellcal("help no_such_command").exit_code, 2);

  TempDir tmp;
  ASSERT_EQ(RunCellcal("simulate --scenario eye_in_hand --seed 5 --out " + (tmp / "spaced")).exit_code, 0);
  ASSERT_EQ(RunCellcal("simulate --scenario=eye_in_hand --seed=5 --out=" + (tmp / "equals")).exit_code, 0);
  for (const char* file : {"cell.yaml", "snapshots.csv", "observations.csv", "truth.yaml"}) {
    std::ifstream a(tmp / ("spaced/" + std::string(file))), b(tmp / ("equals/" + std::string(file)));
    std::stringstream sa, sb;
    sa << a.rdbuf(), sb << b.rdbuf();
    EXPECT_EQ(sa.str(), sb.str()) << file;
  }
  // A negative value is a value, and is then judged as one.
  const auto negative = RunCellcal("simulate --pixel_noise -1 --out " + (tmp / "never"));
  EXPECT_EQ(negative.exit_code, 2);
  EXPECT_NE(negative.err.find("--pixel_noise=-1"), std::string::npos) << negative.err;
  EXPECT_EQ(RunCellcal("simulate --out --seed=1").exit_code, 2) << "a flag is not a value";

  const auto command = RunCellcal("slove --dataset=x");
  EXPECT_EQ(command.exit_code, 2);
  EXPECT_NE(command.err.find("did you mean solve?"), std::string::npos) << command.err;
  const auto flag = RunCellcal("solve --datset=x --out=y");
  EXPECT_EQ(flag.exit_code, 2);
  EXPECT_NE(flag.err.find("did you mean --dataset?"), std::string::npos) << flag.err;
  EXPECT_EQ(RunCellcal("solve --zzzzzz=1").err.find("did you mean"), std::string::npos);

  const auto json = RunCellcal("solve --json --dataset=" + (tmp / "missing") + " --out=" + (tmp / "r.yaml"));
  EXPECT_EQ(json.exit_code, 2);
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["error"]["exit_code"].get<int>(), 2);
  EXPECT_EQ(j["error"]["kind"].get<std::string>(), "bad input");
  ASSERT_EQ(j["error"]["messages"].size(), 1u);
  EXPECT_NE(j["error"]["messages"][0].get<std::string>().find(tmp / "missing"), std::string::npos);
  EXPECT_TRUE(RunCellcal("solve --dataset=" + (tmp / "missing") + " --out=" + (tmp / "r.yaml")).out.empty())
      << "without --json, errors stay on stderr";

  // The result file says which build made it.
  ASSERT_EQ(
      RunCellcal("solve --quiet --dataset=" + (tmp / "equals") + " --out=" + (tmp / "r.yaml")).exit_code, 0);
  const YAML::Node result = YAML::LoadFile(tmp / "r.yaml");
  std::string printed = version.out.substr(std::string("cellcal ").size());
  printed.erase(printed.find_last_not_of('\n') + 1);
  EXPECT_EQ(result["provenance"]["cellcal_version"].as<std::string>(), printed);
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
  // The calibrated values (issue 24): every static frame of the result file, with its value and sigmas, and
  // no per-snapshot frame; the rotation vector is the quaternion's.
  std::map<std::string, YAML::Node> in_result;
  const YAML::Node frames = result["frames"];
  for (size_t i = 0; i < frames.size(); ++i) in_result[frames[i]["name"].as<std::string>()] = frames[i];
  size_t static_frames = 0;
  for (const auto& [name, f] : in_result)
    static_frames += name.find('@') == std::string::npos || name.rfind("object/", 0) == 0;
  ASSERT_EQ(j["frames"].size(), static_frames);
  for (const auto& f : j["frames"]) {
    const std::string name = f["frame"].get<std::string>();
    ASSERT_TRUE(in_result.count(name)) << name;
    const YAML::Node& y = in_result[name];
    EXPECT_EQ(f["parent"].get<std::string>(), y["parent"].as<std::string>()) << name;
    for (int i = 0; i < 3; ++i) {
      EXPECT_DOUBLE_EQ(f["translation_m"][i].get<double>(), y["pose"]["translation_m"][i].as<double>())
          << name;
      EXPECT_DOUBLE_EQ(f["sigma_translation_mm"][i].get<double>(), y["sigma_translation_mm"][i].as<double>())
          << name;
      EXPECT_NEAR(f["sigma_rotation_deg"][i].get<double>(), y["sigma_rotation_deg"][i].as<double>(), 1e-12)
          << name;
    }
    const YAML::Node q = y["pose"]["quaternion_wxyz"];
    const Eigen::Quaterniond quat(q[0].as<double>(), q[1].as<double>(), q[2].as<double>(), q[3].as<double>());
    const Eigen::AngleAxisd aa(quat.normalized());
    const Eigen::Vector3d w = aa.axis() * aa.angle() * 180.0 / M_PI;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(f["rotation_vector_deg"][i].get<double>(), w[i], 1e-9) << name;
  }
  EXPECT_TRUE(j["intrinsics"].empty()) << "nothing refined";
}

// With --refine_intrinsics the refined values and their sigmas are in --json, and printed.
TEST(Cli, SolveShowsTheCalibratedFramesAndRefinedIntrinsics) {
  test::TempDir tmp;
  const std::string args =
      "solve --quiet --refine_intrinsics --model_check=off --dataset=" + std::string(CELLCAL_SOURCE_DIR) +
      "/datasets/eye_in_hand --out=" + (tmp / "result.yaml");
  const test::RunResult r = test::RunCellcal(args + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["intrinsics"].size(), 1u);
  const auto& k = j["intrinsics"][0];
  EXPECT_EQ(k["camera"].get<std::string>(), "arm");
  EXPECT_NEAR(k["fx_px"].get<double>(), 595.5, 10) << "the scenario's arm camera";
  EXPECT_GT(k["sigma"]["fx_px"].get<double>(), 0);
  EXPECT_EQ(k["sigma"]["distortion"].size(), k["distortion"].size());
  const test::RunResult text = test::RunCellcal(args);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("calibrated frames"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("camera/arm"), std::string::npos);
  EXPECT_NE(text.out.find("intrinsics/arm"), std::string::npos);
}

// Output files get the user's umask (a result handed to a colleague or a ROS node must be readable by them),
// and a file replaced keeps its mode (issue 24: every output was 0600).
TEST(Cli, OutputFilesTakeTheUmaskAndTheModeOfTheFileTheyReplace) {
  test::TempDir tmp;
  auto mode = [](const std::string& path) {
    struct stat st;
    return ::stat(path.c_str(), &st) == 0 ? static_cast<int>(st.st_mode & 07777) : -1;
  };
  const std::string solve =
      "solve --quiet --dataset=" + std::string(CELLCAL_SOURCE_DIR) + "/datasets/paper_cell --out=";
  const mode_t before = ::umask(022);
  ASSERT_EQ(test::RunCellcal(solve + (tmp / "result.yaml")).exit_code, 0);
  EXPECT_EQ(mode(tmp / "result.yaml"), 0644);
  ASSERT_EQ(::chmod((tmp / "result.yaml").c_str(), 0640), 0);
  ASSERT_EQ(test::RunCellcal(solve + (tmp / "result.yaml")).exit_code, 0);
  EXPECT_EQ(mode(tmp / "result.yaml"), 0640) << "the replaced file's mode is kept";
  ASSERT_EQ(test::RunCellcal("export --result=" + (tmp / "result.yaml") +
                             " --format=urdf --out=" + (tmp / "cell.urdf"))
                .exit_code,
            0);
  EXPECT_EQ(mode(tmp / "cell.urdf"), 0644);
  ::umask(077);
  ASSERT_EQ(test::RunCellcal(solve + (tmp / "private.yaml")).exit_code, 0);
  EXPECT_EQ(mode(tmp / "private.yaml"), 0600);
  ::umask(before);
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
