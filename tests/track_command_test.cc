// `cellcal track` end to end: a simulated throw rendered and tracked from folders and from videos, smoothed
// and plotted; clocks off by a fraction of a frame, declared or estimated; and its bad input refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "test_util.h"

namespace cellcal {
namespace {

// Cameras whose clocks are off by a fraction of a frame: without the offsets the views disagree and the tool
// says so; declared, or estimated from the ball's views, the trajectory is as good as with synchronous
// clocks.
TEST(TrackCommand, TimeOffsetsAreDeclaredOrEstimated) {
  test::TempDir tmp;
  const std::string d = tmp / "throw";
  ASSERT_EQ(test::RunCellcal(
                "simulate --scenario=ball_tracking --seed=2 --time_offset=cam_1:0.012,cam_2:-0.02 --out=" + d)
                .exit_code,
            0);
  ASSERT_EQ(test::RunCellcal("render --dataset=" + d).exit_code, 0);
  const std::string track =
      "track --calibration=" + d + "/calibration.yaml --images=" + d + "/images --out=" + (tmp / "t.csv");
  auto rmse_mm = [&]() {
    std::ifstream truth(d + "/trajectory_truth.csv"), points(tmp / "t.csv");
    std::string tl, pl;
    std::getline(truth, tl), std::getline(points, pl);
    double sum = 0;
    int n = 0;
    while (std::getline(truth, tl) && std::getline(points, pl)) {
      std::vector<std::string> t, p;
      for (auto [line, out] : {std::make_pair(&tl, &t), std::make_pair(&pl, &p)}) {
        std::stringstream ss(*line);
        for (std::string f; std::getline(ss, f, ',');) out->push_back(f);
      }
      if (p[4].empty()) return 1e9;
      for (int k = 0; k < 3; ++k) sum += std::pow(std::stod(p[4 + k]) - std::stod(t[3 + k]), 2);
      ++n;
    }
    return 1e3 * std::sqrt(sum / n);
  };
  const test::RunResult off = test::RunCellcal(track);
  ASSERT_EQ(off.exit_code, 0) << off.err;
  EXPECT_NE(off.err.find("the detections scatter"), std::string::npos) << off.err;
  const double rmse_off = rmse_mm();
  const test::RunResult declared = test::RunCellcal(track + " --time_offset=cam_1:0.012,cam_2:-0.02");
  ASSERT_EQ(declared.exit_code, 0) << declared.err;
  const double rmse_declared = rmse_mm();
  const test::RunResult estimated = test::RunCellcal(track + " --estimate_time_offset");
  ASSERT_EQ(estimated.exit_code, 0) << estimated.err;
  const double rmse_estimated = rmse_mm();
  std::printf("RMSE %.2f mm without the offsets, %.2f declared, %.2f estimated\n%s", rmse_off, rmse_declared,
              rmse_estimated, estimated.out.c_str());
  EXPECT_GT(rmse_off, 5 * rmse_declared);
  EXPECT_LT(rmse_estimated, 1.2 * rmse_declared);
  for (const auto& [camera, truth] : {std::make_pair("cam_1", 0.012), std::make_pair("cam_2", -0.02)}) {
    const size_t at = estimated.out.find(std::string("time offset of ") + camera + " against cam_0: ");
    ASSERT_NE(at, std::string::npos) << estimated.out;
    std::stringstream ss(estimated.out.substr(estimated.out.find(": ", at) + 2));
    double value = 0, sigma = 0;
    std::string s, pm;
    ss >> value >> s >> pm >> sigma;
    EXPECT_LT(std::abs(value - truth), std::max(3 * sigma, 1e-4))
        << camera << " " << value << " +- " << sigma;
    EXPECT_LT(sigma, 0.002);
  }
}

// track end to end: simulated, rendered, tracked from folders and from videos, smoothed; and its bad input.
TEST(TrackCommand, RenderedThrowFromFoldersAndVideos) {
  test::TempDir tmp;
  const std::string d = tmp / "throw";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=ball_tracking --seed=4 --out=" + d).exit_code, 0);
  ASSERT_EQ(test::RunCellcal("render --dataset=" + d).exit_code, 0);
  const std::string cal = " --calibration=" + d + "/calibration.yaml";
  const test::RunResult r =
      test::RunCellcal("track" + cal + " --images=" + d + "/images --smooth --out=" + (tmp / "track.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("27 of 27 instants paired, 27 triangulated"), std::string::npos) << r.out;
  for (const char* f : {"track.csv", "track_detections.csv", "track_smoothed.csv"})
    EXPECT_TRUE(std::filesystem::exists(tmp / f)) << f;
  // The same frames as two MJPEG videos.
  for (const char* cam : {"cam_0", "cam_1"}) {
    cv::VideoWriter w(tmp / (std::string(cam) + ".avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30,
                      cv::Size(640, 480));
    ASSERT_TRUE(w.isOpened());
    for (int k = 0; k < 27; ++k) {
      char name[32];
      std::snprintf(name, sizeof(name), "/frame_%04d.png", k);
      w.write(cv::imread(d + "/images/" + cam + name));
    }
  }
  const test::RunResult v =
      test::RunCellcal("track" + cal + " --images=cam_0=" + (tmp / "cam_0.avi") +
                       ",cam_1=" + (tmp / "cam_1.avi") + " --out=" + (tmp / "video.csv"));
  ASSERT_EQ(v.exit_code, 0) << v.err;
  EXPECT_NE(v.out.find("27 of 27 instants paired, 27 triangulated"), std::string::npos) << v.out;
  // Bad input: exit 2, naming what is wrong, nothing written.
  auto fails_with = [&](const std::string& args, const std::string& message) {
    const test::RunResult b = test::RunCellcal("track" + cal + " --out=" + (tmp / "bad.csv") + " " + args);
    EXPECT_EQ(b.exit_code, 2) << args;
    EXPECT_NE(b.err.find(message), std::string::npos) << args << "\n" << b.err;
    EXPECT_FALSE(std::filesystem::exists(tmp / "bad.csv"));
  };
  fails_with("--images=cam_0=" + d + "/images/cam_0,cam_7=" + d + "/images/cam_1",
             "'cam_7' is not a camera of the calibration");
  std::ofstream(tmp / "broken.avi") << "not a video";
  fails_with("--images=cam_0=" + (tmp / "broken.avi") + ",cam_1=" + d + "/images/cam_1", "broken.avi");
  fails_with("--images=" + d + "/images --time_offset=cam_1:5,cam_2:5", "overlaps in time with the frames");
  fails_with("--images=" + d + "/images --hsv_low=300,0,0", "--hsv_low=300,0,0: expected H,S,V");
  fails_with("--images=cam_0=" + d + "/images/cam_0", "needs two or more");
  // The plot script, where python3-matplotlib is installed.
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  if (std::system((python + " -c 'import matplotlib' 2>/dev/null").c_str()) != 0) {
    std::printf("skipping tools/plot_track.py: python3-matplotlib is not installed\n");
    return;
  }
  const std::string plot =
      python + " " + CELLCAL_SOURCE_DIR + "/tools/plot_track.py --points=" + (tmp / "track.csv") +
      " --detections=" + (tmp / "track_detections.csv") + " --smoothed=" + (tmp / "track_smoothed.csv") +
      " --truth=" + d + "/trajectory_truth.csv --out=" + (tmp / "track.svg");
  ASSERT_EQ(std::system(plot.c_str()), 0);
  std::ifstream svg(tmp / "track.svg");
  std::stringstream text;
  text << svg.rdbuf();
  EXPECT_NE(text.str().find("<svg"), std::string::npos);
  EXPECT_NE(text.str().find("cam_2: 2-D track"), std::string::npos);
}

}  // namespace
}  // namespace cellcal
