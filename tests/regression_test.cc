// The refactor guard: every case of tests/data/regression/cases.txt is run again through the cellcal binary
// and its estimates and covariances are compared with the results stored before the CellProblem refactor
// (issue 9). A refactor changes structure, not answers: every estimate must agree within 1e-6 of its sigma,
// and every sigma within 1e-6 of itself. Frames without a covariance (the averaging baseline) must agree
// within 1e-9 m / rad.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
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
  ASSERT_EQ(stored.frames.frames.size(), fresh.frames.frames.size());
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

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class Regression : public ::testing::TestWithParam<Case> {};

TEST_P(Regression, SameAnswersAsBeforeTheRefactor) {
  const Case& c = GetParam();
  const std::string shared = CELLCAL_SHARED_DIR;
  if (c.command.find("SHARED") != std::string::npos && !std::filesystem::exists(shared + "/datasets/real"))
    GTEST_SKIP() << "shared real data not found at " << shared;
  test::TempDir tmp;
  const std::string dataset = tmp / "dataset";
  if (c.simulate != "-") {
    const auto r = test::RunCellcal("simulate " + c.simulate + " --out=" + dataset);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  if (c.edit == "sigma") AddIntrinsicsSigma(dataset + "/cell.yaml");
  std::string command = c.command;
  ReplaceAll(&command, "DATASET", dataset);
  ReplaceAll(&command, "SOURCE", CELLCAL_SOURCE_DIR);
  ReplaceAll(&command, "SHARED", shared);
  const bool intrinsics = command.rfind("intrinsics", 0) == 0;
  ReplaceAll(&command, "OUT", intrinsics ? tmp / "camera.yml" : tmp / "result.yaml");
  if (intrinsics) {
    // The image glob is quoted for the shell.
    const size_t p = command.find("--images=") + 9, e = command.find(' ', p);
    command = command.substr(0, p) + "'" + command.substr(p, e - p) + "'" + command.substr(e);
  }
  const auto r = test::RunCellcal(command);
  ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.err;
  if (intrinsics)
    CompareIntrinsics(kDataDir + "/" + c.name + ".json", r.out);
  else
    CompareResults(kDataDir + "/" + c.name + ".yaml", tmp / "result.yaml");
}

INSTANTIATE_TEST_SUITE_P(Cases,
                         Regression,
                         ::testing::ValuesIn(ReadCases()),
                         [](const ::testing::TestParamInfo<Case>& info) { return info.param.name; });

}  // namespace
}  // namespace cellcal
