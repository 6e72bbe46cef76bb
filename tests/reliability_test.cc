// Hostile input (the reliability campaign's findings, one test each): numbers beyond their range, YAML the
// format refuses, outputs that are not regular files, images too big or too small, snapshots nothing sees.
// Every one ends with exit 2 (or a clean solve) and a message that names the file and the field; no file is
// replaced by a partial or an empty one.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "io/intrinsics_io.h"
#include "problems/errors.h"
#include "test_util.h"

namespace cellcal {
namespace {

namespace fs = std::filesystem;

std::string Simulated(const test::TempDir& tmp, const std::string& scenario, const std::string& extra = "") {
  const std::string ds = tmp / scenario;
  EXPECT_EQ(
      test::RunCellcal("simulate --scenario=" + scenario + " --seed=1 " + extra + " --out=" + ds).exit_code,
      0);
  return ds;
}

// Replaces the first occurrence (the format's files repeat keys per camera); fails the test when absent.
void ReplaceFirst(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = test::ReadFile(path);
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << path;
  text.replace(at, from.size(), to);
  test::WriteFile(path, text);
}

void ExpectRefused(const test::RunResult& r, const std::string& words) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(words), std::string::npos) << r.err;
}

TEST(Hostile, IdsBeyondTheirRangeAreNotTruncated) {
  test::TempDir tmp;
  const std::string ds = Simulated(tmp, "paper_cell");
  std::string obs = test::ReadFile(ds + "/observations.csv");
  obs.replace(obs.find('\n') + 1, 1, "4294967296");  // the first row's snapshot 0
  test::WriteFile(ds + "/observations.csv", obs);
  ExpectRefused(test::RunCellcal("validate --dataset=" + ds), "observations.csv:2: column snapshot");
}

TEST(Hostile, TargetSizesAndMarkerIdsAreBounded) {
  test::TempDir tmp;
  const std::string a = Simulated(tmp, "eye_in_hand");
  ReplaceFirst(a + "/cell.yaml", "cols: 9", "cols: 65536");
  ExpectRefused(test::RunCellcal("validate --dataset=" + a),
                "targets[0].cols: expected an integer in [2, 1000]");
  const std::string b = Simulated(tmp, "paper_cell");
  ReplaceFirst(b + "/cell.yaml", "first_id: 10", "first_id: 2147483647");
  ExpectRefused(test::RunCellcal("validate --dataset=" + b), "first_id");
}

TEST(Hostile, AnOutputThatIsNotARegularFileIsLeftAlone) {
  test::TempDir tmp;
  const std::string ds = Simulated(tmp, "eye_in_hand");
  const std::string fifo = tmp / "fifo", link = tmp / "link", target = tmp / "target.txt";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  test::WriteFile(target, "keep me");
  fs::create_symlink(target, link);
  ExpectRefused(test::RunCellcal("solve --quiet --dataset=" + ds + " --out=" + fifo), "is a FIFO");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  ExpectRefused(test::RunCellcal("solve --quiet --dataset=" + ds + " --out=" + link), "is a symbolic link");
  EXPECT_EQ(test::ReadFile(target), "keep me");
  ExpectRefused(test::RunCellcal("solve --quiet --dataset=" + ds + " --out=" + tmp.path()), "is a directory");
  for (const auto& e : fs::directory_iterator(tmp.path()))
    EXPECT_EQ(e.path().filename().string().find("partial"), std::string::npos) << e.path();
}

TEST(Hostile, ValidateJsonSurvivesAByteThatIsNotUtf8) {
  test::TempDir tmp;
  const std::string ds = Simulated(tmp, "paper_cell");
  test::WriteFile(ds + "/observations.csv",
                  "snapshot,camera,target,point,u_px,v_px\n0,caf\xe9,box_m0,0,1,1\n");
  const auto r = test::RunCellcal("validate --json --dataset=" + ds);
  EXPECT_EQ(r.exit_code, 2);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["valid"].get<bool>());
}

TEST(Hostile, YamlTheFormatRefusesIsRefused) {
  test::TempDir tmp;
  const std::string ds = Simulated(tmp, "paper_cell");
  auto variant = [&](const std::string& name, const std::function<void(const std::string&)>& edit) {
    const std::string d = tmp / name;
    fs::copy(ds, d, fs::copy_options::recursive);
    edit(d);
    return test::RunCellcal("validate --dataset=" + d);
  };
  ExpectRefused(variant("dup",
                        [](const std::string& d) {
                          ReplaceFirst(d + "/cell.yaml", "format: 1", "format: 1\nformat: 2");
                        }),
                "duplicate key");
  ExpectRefused(variant("doc",
                        [](const std::string& d) {
                          std::ofstream(d + "/cell.yaml", std::ios::app) << "---\nformat: 2\n";
                        }),
                "a second YAML document");
  ExpectRefused(variant("images",
                        [](const std::string& d) {
                          std::ofstream(d + "/cell.yaml", std::ios::app) << "images: {colour: red}\n";
                        }),
                "images.colour: unknown field");
  ExpectRefused(variant("key",
                        [](const std::string& d) {
                          std::ofstream(d + "/cell.yaml", std::ios::app) << "? [a, b]\n: 1\n";
                        }),
                "a key that is a list or a map");
  ExpectRefused(variant("yes",
                        [](const std::string& d) {
                          ReplaceFirst(d + "/cell.yaml", "    pixel_noise_px: 1\n",
                                       "    pixel_noise_px: 1\n    fixed: yes\n");
                        }),
                "expected true or false, got 'yes'");
  ExpectRefused(variant("tiny_noise",
                        [](const std::string& d) {
                          ReplaceFirst(d + "/cell.yaml", "pixel_noise_px: 1\n", "pixel_noise_px: 1e-300\n");
                        }),
                "pixel_noise_px: expected a sigma in [0.001, 1000] px");
  ExpectRefused(variant("unit",
                        [](const std::string& d) {
                          ReplaceFirst(d + "/cell.yaml", "length_unit: mm", "length_unit: cm");
                        }),
                "robot.poses.length_unit");
  const auto unit = variant("unit2", [](const std::string& d) {
    ReplaceFirst(d + "/cell.yaml", "length_unit: mm", "length_unit: cm");
  });
  EXPECT_EQ(unit.err.find("needs a robot"), std::string::npos) << unit.err;
  // A byte order mark before the CSV header is not part of it.
  const auto bom = variant("bom", [](const std::string& d) {
    test::WriteFile(d + "/observations.csv", "\xef\xbb\xbf" + test::ReadFile(d + "/observations.csv"));
  });
  EXPECT_EQ(bom.exit_code, 0) << bom.err;
  ExpectRefused(variant("dir",
                        [](const std::string& d) {
                          fs::remove(d + "/snapshots.csv");
                          fs::create_directory(d + "/snapshots.csv");
                        }),
                "snapshots.csv: is a directory");
}

TEST(Hostile, TruthFilesTakeMapsOfValuesOnly) {
  test::TempDir tmp;
  const std::string ds = Simulated(tmp, "eye_in_hand");
  ReplaceFirst(ds + "/truth.yaml", "provenance:\n", "provenance:\n  note: [1, 2]\n");
  ExpectRefused(test::RunCellcal("compare --truth=" + ds + "/truth.yaml --result=" + ds + "/truth.yaml"),
                "provenance.note: expected a text value");
}

TEST(Hostile, ImagesAreCheckedFromTheirHeaderAndTooSmallOnesNamed) {
  test::TempDir tmp;
  const std::string ds = Simulated(tmp, "eye_in_hand", "--snapshots=3");
  ASSERT_EQ(test::RunCellcal("render --dataset=" + ds).exit_code, 0);
  const std::string before = test::ReadFile(ds + "/observations.csv");
  // A PNG header that claims 20000 x 20000 px (no pixel data: it must not be needed).
  const unsigned char png[] = {0x89, 'P', 'N', 'G',  '\r', '\n', 0x1a, '\n', 0,    0, 0, 13, 'I', 'H', 'D',
                               'R',  0,   0,   0x4e, 0x20, 0,    0,    0x4e, 0x20, 8, 0, 0,  0,   0};
  std::ofstream(test::RenderedImage(ds, "arm", 1), std::ios::binary)
      .write(reinterpret_cast<const char*>(png), sizeof(png));
  const auto r = test::RunCellcal("detect --quiet --threads=1 --dataset=" + ds);
  ExpectRefused(r, "arm/snapshot_0001.png: image is 20000x20000 px, camera 'arm' is 640x480");
  EXPECT_EQ(test::ReadFile(ds + "/observations.csv"), before);
  // A header-only manifest: nothing detected, nothing replaced.
  test::WriteFile(ds + "/images.csv", "snapshot,camera,file\n");
  ExpectRefused(test::RunCellcal("detect --quiet --dataset=" + ds), "the image manifest names no image");
  EXPECT_EQ(test::ReadFile(ds + "/observations.csv"), before);
}

TEST(Hostile, SnapshotsNothingSeesAreLeftOutAndNamed) {
  test::TempDir tmp;
  const std::string ds = Simulated(tmp, "paper_cell");
  std::ofstream rows(ds + "/snapshots.csv", std::ios::app);
  for (int i = 0; i < 3000; ++i) rows << 1000 + i << ",session_0,1,2,3,1,0,0,0\n";
  rows.close();
  const auto v = test::RunCellcal("validate --dataset=" + ds);
  EXPECT_EQ(v.exit_code, 0) << v.err;
  EXPECT_NE(v.out.find("3000 snapshot(s) that no camera observes"), std::string::npos) << v.out;
  const auto s = test::RunCellcal("solve --quiet --dataset=" + ds + " --out=" + (tmp / "r.yaml"));
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const std::string result = test::ReadFile(tmp / "r.yaml");
  EXPECT_EQ(result.find("flange@1000"), std::string::npos);
  EXPECT_NE(result.find("flange@29"), std::string::npos);
}

TEST(Hostile, PoseFilesMustBeRowMajorTransforms) {
  test::TempDir tmp;
  const std::string ds = Simulated(tmp, "eye_in_hand", "--snapshots=3");
  fs::create_directories(tmp / "p");
  test::WriteFile(tmp / "p/p_0.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0.5 0.2 0.3 1\n");
  test::WriteFile(tmp / "p/p_1.txt", "1 0 0 0.5\n0 1 0 0.2\n0 0 1 0.3\n0 0 0 1\n");
  const std::string before = test::ReadFile(ds + "/snapshots.csv");
  ExpectRefused(
      test::RunCellcal("import-poses --dataset=" + ds + " --pattern=" + (tmp / "p/p_{snapshot}.txt")),
      "p_0.txt: the bottom row of the 4x4 transform must be 0 0 0 1");
  EXPECT_EQ(test::ReadFile(ds + "/snapshots.csv"), before);
  test::WriteFile(tmp / "p/p_0.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  test::WriteFile(tmp / "p/p_00.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  ExpectRefused(
      test::RunCellcal("import-poses --dataset=" + ds + " --pattern=" + (tmp / "p/p_{snapshot}.txt")),
      "snapshot 0 is also named by");
}

TEST(Hostile, FlagsOutOfRangeAreRefused) {
  test::TempDir tmp;
  const std::string ds = Simulated(tmp, "eye_in_hand");
  ExpectRefused(test::RunCellcal("detect --threads=-1 --dataset=" + ds), "--threads=-1");
  ExpectRefused(
      test::RunCellcal("solve --quiet --outlier_sigma=inf --dataset=" + ds + " --out=" + (tmp / "r.yaml")),
      "outlier_sigma");
  test::WriteFile(tmp / "afile", "x");
  ASSERT_EQ(test::RunCellcal("render --dataset=" + ds).exit_code, 0);
  ExpectRefused(test::RunCellcal("detect --quiet --dataset=" + ds + " --annotate=" + (tmp / "afile")),
                "exists and is not a directory");
}

// Heavy pixel noise, declared correctly (reproducer 01): one snapshot's planar views cannot tell a board from
// its flip, and a first pose from them led the solve into a wrong minimum, cameras metres off and "good". The
// seeds are those that did (1 before the consensus initialisation, 5 and 8 before the second opinion).
TEST(Hostile, HeavyPixelNoiseFindsTheRightMinimum) {
  test::TempDir tmp;
  for (int seed : {1, 5, 8}) {
    const std::string ds = tmp / ("s" + std::to_string(seed)),
                      out = tmp / ("r" + std::to_string(seed) + ".yaml");
    ASSERT_EQ(test::RunCellcal("simulate --scenario=multi_camera --pixel_noise=20 --seed=" +
                               std::to_string(seed) + " --out=" + ds)
                  .exit_code,
              0);
    const auto r = test::RunCellcal("solve --quiet --dataset=" + ds + " --out=" + out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto c = test::RunCellcal("compare --json --truth=" + ds + "/truth.yaml --result=" + out);
    ASSERT_EQ(c.exit_code, 0) << c.err;
    int cameras = 0;
    const nlohmann::json frames = nlohmann::json::parse(c.out)["frames"];
    for (const auto& f : frames) {
      if (f["kind"] != "camera" || !f.contains("nees")) continue;
      ++cameras;
      // Within the result's own 3 sigma: the 99.73 % point of a chi-square with 6 degrees of freedom.
      EXPECT_LT(f["nees"].get<double>(), 20.06) << "seed " << seed << " " << f["name"];
    }
    EXPECT_EQ(cameras, 3) << c.out;
  }
}

// Inputs the readers' fuzzers (tests/fuzz/) found, as the binary meets them.
TEST(Hostile, WhatTheFuzzersFoundIsRefusedCleanly) {
  test::TempDir tmp;
  const std::string ds = Simulated(tmp, "paper_cell");
  const std::string obs = test::ReadFile(ds + "/observations.csv");
  // A stray ',' starting the file made yaml-cpp's multi-document loader loop and allocate without bound.
  const std::string cell = test::ReadFile(ds + "/cell.yaml");
  test::WriteFile(ds + "/cell.yaml", ", " + cell);
  ExpectRefused(test::RunCellcal("validate --dataset=" + ds), "cell.yaml:1: YAML syntax error");
  test::WriteFile(ds + "/cell.yaml", cell);
  // An empty camera or target name on the first row matched the name cache's empty start.
  std::string bad = obs;
  bad.insert(bad.find('\n') + 1, "0,,,0,1,1\n");
  test::WriteFile(ds + "/observations.csv", bad);
  ExpectRefused(test::RunCellcal("validate --dataset=" + ds),
                "observations.csv:2: column camera: unknown camera ''");
  // An OpenCV matrix whose cols does not parse made OpenCV allocate 48 GB.
  const std::string k = tmp / "k.yml";
  test::WriteFile(k,
                  "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
                  "   rows: 3\n   cols: ,\n   dt: d\n   data: [ 500, 0, 320, 0, 500, 240, 0, 0, 1 ]\n");
  try {
    ReadIntrinsicsFile(k, IntrinsicsFormat::kAuto, "k.yml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k.yml: camera_matrix: expected an OpenCV matrix"),
              std::string::npos)
        << e.what();
  }
  // A NUL byte inside a key made OpenCV's parser throw std::length_error.
  test::WriteFile(k, std::string("%YAML:1.0\n---\nimage_widt\0h: 640\n", 32));
  try {
    ReadIntrinsicsFile(k, IntrinsicsFormat::kAuto, "k.yml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k.yml:3: a NUL byte"), std::string::npos) << e.what();
  }
  // A line indented less than the first key made OpenCV's YAML reader loop for ever.
  test::WriteFile(k, "%YAML:1.0\n%rows: 3\n   cols: 3\n   dt: d\n   data: [ 5. ]\ndi---s\nimat");
  try {
    ReadIntrinsicsFile(k, IntrinsicsFormat::kAuto, "k.yml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k.yml:6: indented less than the first key (line 3)"),
              std::string::npos)
        << e.what();
  }
  // A document marker with more on its line, then four dashes, made it loop for ever too.
  test::WriteFile(k, "%YAML:1.0\n--- x: 2\n----\n");
  try {
    ReadIntrinsicsFile(k, IntrinsicsFormat::kAuto, "k.yml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k.yml:2: a document marker with more on its line"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cellcal
