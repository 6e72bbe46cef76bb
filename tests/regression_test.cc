// The refactor guard: every case of tests/data/regression/cases.txt is run again through the cellcal binary
// and its output is compared with what the binary stored before the refactors (issues 9 and 22). A refactor
// changes structure, not answers: every estimate must agree within 1e-6 of its sigma, every sigma within 1e-6
// of itself, every learned noise group within 1e-6 of its own sigma, and the verdict must be the same. Frames
// without a covariance (the averaging baseline) must agree within 1e-9 m / rad; tables (triangulated points,
// tracks) and Monte Carlo summaries number by number within 1e-6 relative.
// With CELLCAL_REGRESSION_STORE=1 in the environment the test writes what the binary gives as the stored
// output instead of comparing (only when the answers are meant to change; say why in cases.txt).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/frame_file.h"
#include "solver/covariance.h"
#include "test_util.h"

namespace cellcal {
namespace {

constexpr double kRelativeTolerance = 1e-6;  // of each sigma
constexpr double kAbsoluteTolerance = 1e-9;  // m or rad, for frames without covariance

// The first line of a stored result that holds the static frames only.
const std::string kKeptOnlyStaticFrames = "# per-snapshot frames: left out (real data)";

const std::string kDataDir = std::string(CELLCAL_SOURCE_DIR) + "/tests/data/regression";

struct Case {
  std::string name, simulate, edit, command;
};

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(' '), b = s.find_last_not_of(' ');
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::vector<Case> ReadCases() {
  std::ifstream in(kDataDir + "/cases.txt");
  std::vector<Case> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    for (size_t start = 0;;) {
      const size_t bar = line.find(" | ", start);
      f.push_back(Trim(line.substr(start, bar == std::string::npos ? std::string::npos : bar - start)));
      if (bar == std::string::npos) break;
      start = bar + 3;
    }
    if (f.size() == 4) out.push_back({f[0], f[1], f[2], f[3]});
  }
  return out;
}

void ReplaceAll(std::string* s, const std::string& from, const std::string& to) {
  for (size_t p = s->find(from); p != std::string::npos; p = s->find(from, p + to.size()))
    s->replace(p, from.size(), to);
}

// The same edit as make_before_refactor.sh: an intrinsics_sigma line after every camera's pixel_noise_px.
void AddIntrinsicsSigma(const std::string& cell_yaml) {
  std::istringstream in(test::ReadFile(cell_yaml));
  std::string out;
  for (std::string line; std::getline(in, line);) {
    out += line + "\n";
    if (line.rfind("    pixel_noise_px: ", 0) == 0)
      out +=
          "    intrinsics_sigma: {focal_px: 5, center_px: 5, distortion: [0.05, 0.05, 0.001, 0.001, 0.01]}\n";
  }
  test::WriteFile(cell_yaml, out);
}

void ComparePoints(const std::string& stored_path, const std::string& fresh_path) {
  const YAML::Node stored = YAML::LoadFile(stored_path)["points"],
                   fresh = YAML::LoadFile(fresh_path)["points"];
  if (!stored) return;
  std::map<std::string, YAML::Node> by_name;
  for (const auto& p : fresh) by_name[p["name"].as<std::string>()] = YAML::Node(p);
  ASSERT_EQ(stored.size(), fresh.size());
  for (const auto& p : stored) {
    const std::string name = p["name"].as<std::string>();
    ASSERT_TRUE(by_name.count(name)) << name;
    const YAML::Node& q = by_name[name];
    for (int i = 0; i < 3; ++i) {
      const double sigma_m = p["sigma_mm"][i].as<double>() * 1e-3;
      const double d = std::abs(p["position_m"][i].as<double>() - q["position_m"][i].as<double>());
      EXPECT_LE(d, kRelativeTolerance * sigma_m) << name << " axis " << i;
      EXPECT_NEAR(q["sigma_mm"][i].as<double>(), p["sigma_mm"][i].as<double>(),
                  kRelativeTolerance * p["sigma_mm"][i].as<double>())
          << name << " axis " << i;
    }
  }
}

void CompareResults(const std::string& stored_path, const std::string& fresh_path) {
  const Truth stored = ReadTruth(stored_path), fresh = ReadTruth(fresh_path);
  if (test::ReadFile(stored_path).rfind(kKeptOnlyStaticFrames, 0) != 0) {
    ASSERT_EQ(stored.frames.frames.size(), fresh.frames.frames.size());
  }
  for (const Frame& s : stored.frames.frames) {
    const Frame* f = fresh.frames.Find(s.name);
    ASSERT_NE(f, nullptr) << s.name;
    EXPECT_EQ(f->parent, s.parent) << s.name;
    const Vector6d e = TangentError(s.parent_from_frame, f->parent_from_frame);
    if (!s.covariance) {
      EXPECT_FALSE(f->covariance.has_value()) << s.name;
      EXPECT_LE(e.cwiseAbs().maxCoeff(), kAbsoluteTolerance) << s.name;
      continue;
    }
    ASSERT_TRUE(f->covariance.has_value()) << s.name;
    for (int i = 0; i < 6; ++i) {
      const double sigma = std::sqrt((*s.covariance)(i, i)), fresh_sigma = std::sqrt((*f->covariance)(i, i));
      EXPECT_LE(std::abs(e[i]), kRelativeTolerance * sigma) << s.name << " tangent axis " << i;
      EXPECT_NEAR(fresh_sigma, sigma, kRelativeTolerance * sigma) << s.name << " tangent axis " << i;
    }
  }
  // The solver's own figures and the dropped observations.
  const YAML::Node a = YAML::LoadFile(stored_path), b = YAML::LoadFile(fresh_path);
  if (a["solver"]) {
    const double s0 = a["solver"]["sigma0"].as<double>();
    EXPECT_NEAR(b["solver"]["sigma0"].as<double>(), s0, kRelativeTolerance * s0);
    EXPECT_EQ(b["solver"]["residuals"].as<long>(), a["solver"]["residuals"].as<long>());
    EXPECT_EQ(b["solver"]["parameters"].as<long>(), a["solver"]["parameters"].as<long>());
    std::set<std::string> dropped_a, dropped_b;
    for (const auto& d : a["dropped"])
      dropped_a.insert(YAML::Dump(d["snapshot"]) + d["camera"].as<std::string>() +
                       d["target"].as<std::string>() + YAML::Dump(d["point"]));
    for (const auto& d : b["dropped"])
      dropped_b.insert(YAML::Dump(d["snapshot"]) + d["camera"].as<std::string>() +
                       d["target"].as<std::string>() + YAML::Dump(d["point"]));
    EXPECT_EQ(dropped_a, dropped_b);
  }
  ComparePoints(stored_path, fresh_path);
}

void CompareIntrinsics(const std::string& stored_path, const std::string& fresh_json) {
  const nlohmann::json a = nlohmann::json::parse(test::ReadFile(stored_path)),
                       b = nlohmann::json::parse(fresh_json);
  const std::vector<std::string> names = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string& n = names[i];
    if (!a["sigma"].contains(n)) continue;
    const double sigma = a["sigma"][n].get<double>();
    const double va = i < 4 ? a[n + "_px"].get<double>() : a["distortion"][i - 4].get<double>();
    const double vb = i < 4 ? b[n + "_px"].get<double>() : b["distortion"][i - 4].get<double>();
    EXPECT_LE(std::abs(va - vb), kRelativeTolerance * sigma) << n;
    EXPECT_NEAR(b["sigma"][n].get<double>(), sigma, kRelativeTolerance * sigma) << n;
  }
  EXPECT_NEAR(b["sigma0"].get<double>(), a["sigma0"].get<double>(),
              kRelativeTolerance * a["sigma0"].get<double>());
}

// The learned noise, the verdict and the cross-validation of a default solve (absent from the cases solved
// under the declared noise, whose stored results have no such sections or only declared ones).
void CompareNoiseAndVerdict(const YAML::Node& a, const YAML::Node& b) {
  if (a["noise"] && a["noise"]["groups"]) {
    ASSERT_TRUE(b["noise"] && b["noise"]["groups"]);
    EXPECT_EQ(b["noise"]["variance_iterations"].as<int>(), a["noise"]["variance_iterations"].as<int>());
    std::map<std::string, YAML::Node> fresh;
    for (const auto& g : b["noise"]["groups"]) fresh[g["name"].as<std::string>()] = YAML::Node(g);
    EXPECT_EQ(fresh.size(), a["noise"]["groups"].size());
    for (const auto& g : a["noise"]["groups"]) {
      const std::string name = g["name"].as<std::string>();
      ASSERT_TRUE(fresh.count(name)) << name;
      const YAML::Node& f = fresh[name];
      EXPECT_EQ(f["agrees_with_declared"].as<bool>(), g["agrees_with_declared"].as<bool>()) << name;
      EXPECT_EQ(f["estimable"].as<bool>(), g["estimable"].as<bool>()) << name;
      // Within 1e-6 of the estimate's own sigma (of the value itself where it has none).
      const double sigma = g["sigma_of_estimate"].as<double>();
      for (const char* key : {"estimated", "used", "redundancy"}) {
        const double va = g[key].as<double>(), vb = f[key].as<double>();
        const double scale = std::string(key) == "redundancy" || !(sigma > 0) ? std::abs(va) : sigma;
        EXPECT_LE(std::abs(va - vb), kRelativeTolerance * scale + 1e-12) << name << " " << key;
      }
    }
  }
  if (a["verdict"]) {
    ASSERT_TRUE(b["verdict"]);
    EXPECT_EQ(b["verdict"]["rating"].as<std::string>(), a["verdict"]["rating"].as<std::string>());
    ASSERT_EQ(b["verdict"]["reasons"].size(), a["verdict"]["reasons"].size());
    for (size_t k = 0; k < a["verdict"]["reasons"].size(); ++k)
      EXPECT_EQ(b["verdict"]["reasons"][k]["severity"].as<std::string>(),
                a["verdict"]["reasons"][k]["severity"].as<std::string>())
          << a["verdict"]["reasons"][k]["finding"].as<std::string>();
  }
  if (a["cross_validation"]) {
    ASSERT_TRUE(b["cross_validation"]);
    for (const char* key : {"calibration_factor", "rms_px", "rms_mm"}) {
      const double va = a["cross_validation"][key].as<double>();
      EXPECT_NEAR(b["cross_validation"][key].as<double>(), va, kRelativeTolerance * std::abs(va)) << key;
    }
  }
}

bool NearlyEqual(double a, double b) { return std::abs(a - b) <= kRelativeTolerance * std::abs(a) + 1e-12; }

// Every number of two JSON documents within 1e-6 relative, every other value equal; timings left out.
void CompareJson(const nlohmann::json& a, const nlohmann::json& b, const std::string& where) {
  if (a.is_number()) {
    ASSERT_TRUE(b.is_number()) << where;
    EXPECT_TRUE(NearlyEqual(a.get<double>(), b.get<double>()))
        << where << ": " << a.get<double>() << " stored, " << b.get<double>() << " now";
  } else if (a.is_object()) {
    ASSERT_TRUE(b.is_object()) << where;
    for (const auto& [key, value] : a.items()) {
      if (key.find("seconds") != std::string::npos || key.rfind("timing", 0) == 0) continue;
      ASSERT_TRUE(b.contains(key)) << where << "." << key;
      CompareJson(value, b[key], where + "." + key);
    }
  } else if (a.is_array()) {
    ASSERT_TRUE(b.is_array()) << where;
    ASSERT_EQ(a.size(), b.size()) << where;
    for (size_t k = 0; k < a.size(); ++k) CompareJson(a[k], b[k], where + "[" + std::to_string(k) + "]");
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

// Two CSV tables: the same rows and fields, numbers within 1e-6 relative (1e-12 absolute).
void CompareCsv(const std::string& stored_path, const std::string& fresh_path) {
  std::istringstream a(test::ReadFile(stored_path)), b(test::ReadFile(fresh_path));
  int line = 0;
  for (std::string la, lb; std::getline(a, la);) {
    ++line;
    ASSERT_TRUE(static_cast<bool>(std::getline(b, lb))) << fresh_path << " ends at line " << line;
    std::istringstream fa(la), fb(lb);
    for (std::string x, y; std::getline(fa, x, ',');) {
      ASSERT_TRUE(static_cast<bool>(std::getline(fb, y, ','))) << fresh_path << ":" << line;
      char* end_x = nullptr;
      char* end_y = nullptr;
      const double vx = std::strtod(x.c_str(), &end_x), vy = std::strtod(y.c_str(), &end_y);
      if (!x.empty() && *end_x == '\0' && !y.empty() && *end_y == '\0')
        EXPECT_TRUE(NearlyEqual(vx, vy)) << fresh_path << ":" << line << ": " << x << " stored, " << y;
      else
        EXPECT_EQ(x, y) << fresh_path << ":" << line;
    }
  }
  std::string rest;
  EXPECT_FALSE(static_cast<bool>(std::getline(b, rest))) << fresh_path << " has more lines than stored";
}

bool Storing() {
  const char* e = std::getenv("CELLCAL_REGRESSION_STORE");
  return e && std::string(e) == "1";
}

// The dataset a case starts from: simulated (the simulate flags), one of the real sets of ../shared
// ("real:visp", "real:visp_datasheet", "real:stereo"), or none ("-"). Empty when it is there, else why not.
std::string Prepare(const Case& c, const std::string& dataset) {
  if (c.simulate == "-") return "";
  if (c.simulate == "real:visp")
    return test::MakeVispDataset(dataset, "{translation_mm: 0.5, rotation_deg: 0.05}");
  if (c.simulate == "real:visp_datasheet")
    return test::MakeVispDataset(dataset, "{translation_mm: 0.1, rotation_deg: 0.01}");
  if (c.simulate == "real:stereo") return test::MakeStereoDataset(dataset);
  const auto r = test::RunCellcal("simulate " + c.simulate + " --out=" + dataset);
  return r.exit_code == 0 ? "" : "simulate failed: " + r.err;
}

// A result file as stored: a large one (over 150 kB) without its propagated points, which the smaller cases
// check, to keep the repository small.
// A result of real data without its per-snapshot frames (the flange and board poses, which stay close to the
// data they were measured from: ../shared's data are not copied here).
std::string StoredResult(const std::string& path, bool real) {
  std::string text = test::ReadFile(path);
  if (real) {
    std::istringstream in(text);
    std::string kept;
    bool skipping = false;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("  - {name: ", 0) == 0)
        skipping = line.find(", kind: flange,") != std::string::npos ||
                   line.find(", kind: board,") != std::string::npos;
      else if (line.rfind("      ", 0) != 0)
        skipping = false;
      if (!skipping) kept += line + "\n";
    }
    text = kKeptOnlyStaticFrames + "\n" + kept;
  }
  const size_t at = text.find("\npoints:\n");
  if (text.size() < 150000 || at == std::string::npos) return text;
  size_t end = at + 1;
  while (end < text.size() && (end == at + 1 || text[end] == ' ' || text[end] == '\n'))
    end = text.find('\n', end) + 1;
  return text.substr(0, at + 1) + "# points: left out to keep this file small\n" + text.substr(end);
}

enum class Output { kResult, kIntrinsicsJson, kJson, kTables };

Output OutputOf(const std::string& command) {
  if (command.rfind("intrinsics", 0) == 0) return Output::kIntrinsicsJson;
  if (command.rfind("montecarlo", 0) == 0) return Output::kJson;
  if (command.rfind("triangulate", 0) == 0 || command.rfind("track", 0) == 0) return Output::kTables;
  return Output::kResult;
}

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class Regression : public ::testing::TestWithParam<Case> {};

TEST_P(Regression, SameAnswersAsBeforeTheRefactor) {
  const Case& c = GetParam();
  const std::string shared = CELLCAL_SHARED_DIR;
  if ((c.command.find("SHARED") != std::string::npos || c.simulate.rfind("real:", 0) == 0) &&
      !std::filesystem::exists(shared + "/datasets/real"))
    GTEST_SKIP() << "shared real data not found at " << shared;
  test::TempDir tmp;
  const std::string dataset = tmp / "dataset";
  const std::string prepared = Prepare(c, dataset);
  ASSERT_EQ(prepared, "");
  if (c.edit == "sigma") AddIntrinsicsSigma(dataset + "/cell.yaml");
  if (c.edit == "render") {
    const auto r = test::RunCellcal("render --dataset=" + dataset);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  std::string command = c.command;
  ReplaceAll(&command, "DATASET", dataset);
  ReplaceAll(&command, "SOURCE", CELLCAL_SOURCE_DIR);
  ReplaceAll(&command, "SHARED", shared);
  const Output output = OutputOf(command);
  ReplaceAll(&command, "OUT",
             output == Output::kIntrinsicsJson ? tmp / "camera.yml"
             : output == Output::kTables       ? tmp / "out.csv"
                                               : tmp / "result.yaml");
  if (output == Output::kIntrinsicsJson) {
    // The image glob is quoted for the shell.
    const size_t p = command.find("--images=") + 9, e = command.find(' ', p);
    command = command.substr(0, p) + "'" + command.substr(p, e - p) + "'" + command.substr(e);
  }
  const auto r = test::RunCellcal(command);
  ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.err;
  const std::string stored = kDataDir + "/" + c.name;
  // The tables a command writes: OUT and its siblings (track writes out_detections.csv, out_smoothed.csv).
  std::vector<std::pair<std::string, std::string>> tables;  // fresh, stored
  if (output == Output::kTables)
    for (const auto& entry : std::filesystem::directory_iterator(tmp.path())) {
      const std::string file = entry.path().filename().string();
      if (file.rfind("out", 0) == 0 && entry.path().extension() == ".csv")
        tables.emplace_back(entry.path().string(), stored + file.substr(3));
    }
  if (Storing()) {
    if (output == Output::kResult)
      test::WriteFile(stored + ".yaml", StoredResult(tmp / "result.yaml", c.simulate.rfind("real:", 0) == 0));
    if (output == Output::kIntrinsicsJson || output == Output::kJson)
      test::WriteFile(stored + ".json", r.out);
    for (const auto& [fresh, file] : tables) test::WriteFile(file, test::ReadFile(fresh));
    GTEST_SKIP() << "stored " << stored;
  }
  switch (output) {
    case Output::kIntrinsicsJson:
      CompareIntrinsics(stored + ".json", r.out);
      break;
    case Output::kJson:
      CompareJson(nlohmann::json::parse(test::ReadFile(stored + ".json")), nlohmann::json::parse(r.out),
                  c.name);
      break;
    case Output::kTables:
      ASSERT_FALSE(tables.empty());
      for (const auto& [fresh, file] : tables) {
        ASSERT_TRUE(std::filesystem::exists(file)) << file << " is not stored";
        CompareCsv(file, fresh);
      }
      break;
    case Output::kResult:
      CompareResults(stored + ".yaml", tmp / "result.yaml");
      CompareNoiseAndVerdict(YAML::LoadFile(stored + ".yaml"), YAML::LoadFile(tmp / "result.yaml"));
      break;
  }
}

INSTANTIATE_TEST_SUITE_P(Cases,
                         Regression,
                         ::testing::ValuesIn(ReadCases()),
                         [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

}  // namespace
}  // namespace cellcal
