// Tests of the HTML report (io/report.h): written by `solve --report` for the paper cell, opened in headless
// Chromium (Debian's chromium; the test skips, saying so, where it is absent): it renders without a script
// error, with its plots and the 3-D view in the DOM, and a screenshot is kept as a build artefact
// (report_screenshot.png in the test's working directory). Bad input is refused.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "test_util.h"

namespace cellcal {
namespace {

const char* kChromium = "/usr/bin/chromium";

std::string Chromium(const std::string& args) {
  return std::string("timeout 180 ") + kChromium +
         " --headless --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader "
         "--virtual-time-budget=10000 " +
         args + " 2>/dev/null";
}

// The report's DOM after its scripts ran (empty when Chromium failed).
std::string RenderedDom(const std::string& html, const std::string& dom_file) {
  if (std::system((Chromium("--dump-dom file://" + html) + " > " + dom_file).c_str()) != 0) return "";
  return test::ReadFile(dom_file);
}

// The report's data: the JSON it embeds.
nlohmann::json ReportData(const std::string& html_path) {
  const std::string html = test::ReadFile(html_path);
  const std::string open = "id=\"data\">";
  const size_t from = html.find(open) + open.size(), to = html.find("</script>", from);
  return nlohmann::json::parse(html.substr(from, to - from));
}

// The frame `name` of a result file.
YAML::Node FrameOf(const std::string& result, const std::string& name) {
  for (const YAML::Node& f : YAML::LoadFile(result)["frames"])
    if (f["name"].as<std::string>() == name) return f;
  return YAML::Node();
}

TEST(Report, PaperCellRendersInHeadlessChromium) {
  test::TempDir tmp;
  const std::string html = tmp / "report.html";
  const test::RunResult solve =
      test::RunCellcal("solve --quiet --dataset=" + std::string(CELLCAL_SOURCE_DIR) +
                       "/datasets/paper_cell --out=" + (tmp / "result.yaml") + " --report=" + html);
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const std::string page = test::ReadFile(html);
  // Self-contained: no script or style from the network.
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_EQ(page.find("http://cdn"), std::string::npos);
  EXPECT_EQ(page.find("https://cdn"), std::string::npos);
  if (!std::filesystem::exists(kChromium))
    GTEST_SKIP() << "chromium is not installed (apt-get install chromium)";
  const std::string dom = RenderedDom(html, tmp / "dom.html");
  EXPECT_EQ(dom.find("data-errors="), std::string::npos) << dom.substr(dom.find("data-errors="), 400);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom, m, std::regex("data-rendered=\"([0-9]+) charts, 3-D view\"")))
      << "not rendered";
  EXPECT_GE(std::stoi(m[1]), 10);  // 3 RMS, 3 residual maps, 3 histograms, the corrections
  // The verdict first, then every section; Chart.js and three.js drew into their canvases.
  const size_t verdict = dom.find("id=\"verdict-heading\""), view = dom.find("id=\"view3d\"");
  ASSERT_NE(verdict, std::string::npos);
  ASSERT_NE(view, std::string::npos);
  EXPECT_LT(verdict, dom.find("Reprojection RMS"));
  EXPECT_NE(dom.find("id=\"rating\">good"), std::string::npos);
  EXPECT_NE(dom.find("<canvas", view), std::string::npos) << "no WebGL canvas in the 3-D view";
  for (const char* id : {"rms-camera", "residuals-0", "histogram-2", "corrections"})
    EXPECT_NE(dom.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  for (const char* text :
       {"camera/arm pixels", "Dropped observations", "Strong correlations", "object/box@session_0"})
    EXPECT_NE(dom.find(text), std::string::npos) << text;
  // The results right after the verdict: the hand-eye's value and sigma as the result file holds them.
  const size_t results = dom.find("id=\"results-heading\"");
  ASSERT_NE(results, std::string::npos);
  EXPECT_LT(verdict, results);
  EXPECT_LT(results, dom.find(">Summary<"));
  const YAML::Node arm = FrameOf(tmp / "result.yaml", "camera/arm");
  char text[64];
  std::snprintf(text, sizeof text, "%.2f \u00b1 %.2f", 1e3 * arm["pose"]["translation_m"][0].as<double>(),
                arm["sigma_translation_mm"][0].as<double>());
  EXPECT_NE(dom.find(text, results), std::string::npos) << text;
  EXPECT_NE(dom.find("held as declared", results), std::string::npos) << "no intrinsics table";
  // The 3-D view names what it draws.
  ASSERT_TRUE(std::regex_search(dom, m, std::regex("data-labels=\"([^\"]*)\""))) << "no labels";
  for (const char* name : {"world (robot base)", "camera global_0", "camera global_1",
                           "camera arm (on the arm)", "|box|", "box_m5"})
    EXPECT_NE(m[1].str().find(name), std::string::npos) << name << " not in " << m[1];
  // The screenshot, kept next to the test binary's run.
  const std::string png = (std::filesystem::current_path() / "report_screenshot.png").string();
  ASSERT_EQ(std::system(Chromium("--window-size=1250,5200 --screenshot=" + png + " file://" + html).c_str()),
            0);
  EXPECT_GT(std::filesystem::file_size(png), 100000u);
}

// A rig whose cam_2 focal length is declared 2 % long and exact: the Model checks section names cam_2's
// held intrinsics as rejected and the Uncertainty table carries its model term.
TEST(Report, ModelChecksShowTheRejectedCamera) {
  test::TempDir tmp;
  const std::string d = tmp / "rig", html = tmp / "report.html";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=multi_camera --seed=3 --out=" + d).exit_code, 0);
  const std::string cam_2 =
      "  - name: cam_2\n    mount: world\n    intrinsics: {width_px: 1280, height_px: 800, "
      "fx_px: 900, fy_px: 900";
  ASSERT_TRUE(test::EditFile(d + "/cell.yaml", cam_2,
                             "  - name: cam_2\n    mount: world\n    intrinsics: {width_px: 1280, height_px: "
                             "800, fx_px: 918, fy_px: 918"));
  const test::RunResult solve =
      test::RunCellcal("solve --quiet --dataset=" + d + " --out=" + (tmp / "r.yaml") + " --report=" + html);
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  if (!std::filesystem::exists(kChromium))
    GTEST_SKIP() << "chromium is not installed (apt-get install chromium)";
  const std::string dom = RenderedDom(html, tmp / "dom.html");
  EXPECT_EQ(dom.find("data-errors="), std::string::npos) << dom.substr(dom.find("data-errors="), 400);
  const size_t model = dom.find("id=\"model\"");
  ASSERT_NE(model, std::string::npos);
  const size_t rejected = dom.find(">rejected<", model);
  ASSERT_NE(rejected, std::string::npos) << "no rejected camera in the Model checks section";
  EXPECT_NE(dom.rfind(">cam_2<", rejected), std::string::npos);
  EXPECT_NE(dom.find("camera/cam_2: ", rejected), std::string::npos) << "the largest shift is cam_2's own";
  EXPECT_NE(dom.find("model term, translation (mm)"), std::string::npos);
  EXPECT_NE(dom.find("id=\"rating\">not trustworthy"), std::string::npos);
}

TEST(Report, RefusesAResultOfAnotherDataset) {
  test::TempDir tmp;
  ASSERT_EQ(test::RunCellcal("simulate --scenario=eye_in_hand --out=" + (tmp / "eih")).exit_code, 0);
  ASSERT_EQ(
      test::RunCellcal("solve --quiet --dataset=" + (tmp / "eih") + " --out=" + (tmp / "r.yaml")).exit_code,
      0);
  const test::RunResult r =
      test::RunCellcal("report --dataset=" + std::string(CELLCAL_SOURCE_DIR) +
                       "/datasets/paper_cell --result=" + (tmp / "r.yaml") + " --out=" + (tmp / "x.html"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("r.yaml: frames: not a result of the dataset"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "x.html"));
}

// Each camera's (u, v, du, dv) of every observation, sorted.
std::vector<std::vector<double>> Residuals(const nlohmann::json& camera) {
  std::vector<std::vector<double>> out;
  for (size_t i = 0; i < camera["u"].size(); ++i)
    out.push_back({camera["u"][i].get<double>(), camera["v"][i].get<double>(), camera["du"][i].get<double>(),
                   camera["dv"][i].get<double>()});
  std::sort(out.begin(), out.end());
  return out;
}

// On the paper cell the fixed cameras' 1 px and the arm camera's 0.3 px noise alternate by snapshot: the bars
// are in units of each camera's noise, so a snapshot stands out only where its residuals are large for its
// cameras. The px values are the result's own; the ellipsoids stay smaller than the markers they sit on.
TEST(Report, BarsAreInUnitsOfEachCamerasNoise) {
  test::TempDir tmp;
  const auto r =
      test::RunCellcal("solve --quiet --dataset=" + std::string(CELLCAL_SOURCE_DIR) +
                       "/datasets/paper_cell --out=" + (tmp / "r.yaml") + " --report=" + (tmp / "a.html"));
  if (r.exit_code != 0 && r.err.find("librar") != std::string::npos) GTEST_SKIP() << r.err;
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json data = ReportData(tmp / "a.html");
  const YAML::Node result = YAML::LoadFile(tmp / "r.yaml");
  const auto spread = [](const nlohmann::json& rows, const char* key) {
    double lo = 1e300, hi = 0;
    for (const auto& x : rows)
      lo = std::min(lo, x[key].get<double>()), hi = std::max(hi, x[key].get<double>());
    return hi / lo;
  };
  const nlohmann::json& snapshots = data["rms"]["per_snapshot"];
  ASSERT_EQ(snapshots.size(), 30u);
  EXPECT_GT(spread(snapshots, "rms_px"), 3.0);  // the cameras' noise, not the snapshots
  EXPECT_LT(spread(snapshots, "rms_sigma"), 2.0);
  EXPECT_LT(spread(data["rms"]["per_camera"], "rms_sigma"), 1.3);
  for (const auto& x : snapshots)
    EXPECT_NEAR(
        x["rms_px"].get<double>(),
        result["reprojection_rms_px"]["per_snapshot"][x["name"].get<std::string>()]["rms_px"].as<double>(),
        1e-9)
        << "snapshot " << x["name"];
  for (const auto& x : data["rms"]["per_camera"]) {
    const std::string name = x["name"];
    double used = 0;  // the camera's pixel noise as the solve used it
    for (const YAML::Node& g : result["noise"]["groups"])
      if (g["name"].as<std::string>() == "camera/" + name + " pixels") used = g["used"].as<double>();
    ASSERT_GT(used, 0) << name;
    EXPECT_NEAR(x["rms_sigma"].get<double>(), x["rms_px"].get<double>() / used, 1e-9) << name;
  }
  const nlohmann::json& scene = data["scene"];
  double largest = 0;
  for (const auto& e : scene["ellipsoids"])
    for (const auto& a : e["semi_m"]) largest = std::max(largest, a.get<double>());
  const auto& q = scene["markers"][0]["corners"];
  const double side =
      std::hypot(q[0][0].get<double>() - q[1][0].get<double>(), q[0][1].get<double>() - q[1][1].get<double>(),
                 q[0][2].get<double>() - q[1][2].get<double>());
  EXPECT_LT(largest * scene["ellipsoid_scale"].get<double>(), 0.2 * side);
}

// observations.csv in any row order: every pixel keeps its own residual.
TEST(Report, PairsEveryPixelWithItsResidualWhateverTheRowOrder) {
  test::TempDir tmp;
  ASSERT_EQ(test::RunCellcal("simulate --scenario=eye_in_hand --seed=2 --out=" + (tmp / "eih")).exit_code, 0);
  ASSERT_EQ(test::RunCellcal("solve --quiet --dataset=" + (tmp / "eih") + " --out=" + (tmp / "r.yaml") +
                             " --report=" + (tmp / "a.html"))
                .exit_code,
            0);
  // The rows reversed (the header first).
  std::istringstream in(test::ReadFile(tmp / "eih/observations.csv"));
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> rows;
  while (std::getline(in, line))
    if (!line.empty()) rows.push_back(line);
  std::string reversed = header + "\n";
  for (auto it = rows.rbegin(); it != rows.rend(); ++it) reversed += *it + "\n";
  test::WriteFile(tmp / "eih/observations.csv", reversed);
  const auto r = test::RunCellcal("report --dataset=" + (tmp / "eih") + " --result=" + (tmp / "r.yaml") +
                                  " --out=" + (tmp / "b.html"));
  if (r.exit_code != 0 && r.err.find("librar") != std::string::npos) GTEST_SKIP() << r.err;
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json a = ReportData(tmp / "a.html"), b = ReportData(tmp / "b.html");
  ASSERT_EQ(a["cameras"].size(), b["cameras"].size());
  for (size_t c = 0; c < a["cameras"].size(); ++c) {
    const auto ra = Residuals(a["cameras"][c]), rb = Residuals(b["cameras"][c]);
    ASSERT_EQ(ra.size(), rb.size());
    for (size_t i = 0; i < ra.size(); ++i)
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(ra[i][k], rb[i][k], 1e-9) << "camera " << c << " point " << i;
  }
}

}  // namespace
}  // namespace cellcal
