// Tests of the HTML report (io/report.h): written by `solve --report` for the paper cell, opened in headless
// Chromium (Debian's chromium; the test skips, saying so, where it is absent): it renders without a script
// error, with its plots and the 3-D view in the DOM, and a screenshot is kept as a build artefact
// (report_screenshot.png in the test's working directory). Bad input is refused.
#include <gtest/gtest.h>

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

// The report's data: the JSON it embeds.
nlohmann::json ReportData(const std::string& html_path) {
  const std::string html = test::ReadFile(html_path);
  const std::string open = "id=\"data\">";
  const size_t from = html.find(open) + open.size(), to = html.find("</script>", from);
  return nlohmann::json::parse(html.substr(from, to - from));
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
