// cellcal detect on real images (the OpenCV ChArUco samples, read in place from ../shared when present): the
// board is found in every image, the observations validate and solve to sub-pixel residuals; a manifest
// naming a missing file or an image of the wrong size is refused and nothing is written.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "io/dataset_io.h"
#include "io/frame_file.h"
#include "io/text_format.h"
#include "test_util.h"

namespace cellcal {
namespace {

const std::string kCharuco = std::string(CELLCAL_SHARED_DIR) + "/datasets/real/opencv_charuco";

std::string CharucoCell(const std::string& images_yaml, int width) {
  return "format: 1\nboards: [hand]\ncameras:\n"
         "  - {name: cam, mount: world, pixel_noise_px: 0.2, fixed: true, extrinsics: {translation_m: [0, 0, "
         "0], quaternion_wxyz: [1, 0, 0, 0]},\n"
         "     intrinsics: {width_px: " +
         std::to_string(width) +
         ", height_px: 480, fx_px: 452.51, fy_px: 456.77, cx_px: 317.70, cy_px: 277.75,\n"
         "                  distortion: [0.12137, -1.08547, 0.000118, -0.000462, 2.95426]}}\n"
         "targets:\n"
         "  - {name: board, kind: charuco, squares_x: 5, squares_y: 7, square_m: 0.04, marker_side_m: 0.02, "
         "dictionary: DICT_6X6_250,\n"
         "     mount: board/hand, offset: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}, "
         "offset_prior: fixed}\n"
         "  - {name: stray, kind: marker, dictionary: DICT_6X6_250, id: 200, side_mm: 30, mount: world}\n" +
         images_yaml;
}

TEST(Detect, RealCharucoImagesDetectValidateAndSolve) {
  if (!std::filesystem::exists(kCharuco)) GTEST_SKIP() << "shared real data not found at " << kCharuco;
  test::TempDir tmp;
  test::WriteFile(
      tmp / "cell.yaml",
      // OpenCV's img_00.jpg .. img_03.jpg: ids zero-padded to two digits.
      CharucoCell("images: {pattern: \"" + kCharuco + "/img_{snapshot:02d}.jpg\", camera: cam}\n", 640));
  test::WriteFile(tmp / "snapshots.csv", "snapshot,session\n0,default\n1,default\n2,default\n3,default\n");
  const auto det = test::RunCellcal("detect --quiet --dataset=" + tmp.path());
  ASSERT_EQ(det.exit_code, 0) << det.err;
  const Dataset d = ReadDataset(tmp.path());
  std::vector<int> per_image(4, 0);
  for (const Observation& o : d.observations) {
    EXPECT_EQ(d.cell.targets[o.target].name, "board");  // the unseen stray marker gets nothing
    ++per_image[o.snapshot];
  }
  for (int n : per_image) EXPECT_GE(n, 12);
  // The corners are consistent with one board pose per image: sub-pixel residuals.
  const auto solve = test::RunCellcal("solve --quiet --dataset=" + tmp.path() + " --out=" + (tmp / "r.yaml"));
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const std::string result = test::ReadFile(tmp / "r.yaml");
  const size_t at = result.find("overall: {points: ");
  ASSERT_NE(at, std::string::npos);
  const double rms = std::stod(result.substr(result.find("rms_px: ", at) + 8));
  EXPECT_LT(rms, 0.3);
}

TEST(Detect, BadManifestsAreRefusedAndNothingIsWritten) {
  if (!std::filesystem::exists(kCharuco)) GTEST_SKIP() << "shared real data not found at " << kCharuco;
  test::TempDir tmp;
  test::WriteFile(tmp / "snapshots.csv", "snapshot,session\n0,default\n1,default\n");
  // A manifest naming a missing file.
  test::WriteFile(tmp / "images.csv",
                  "snapshot,camera,file\n0,cam," + kCharuco + "/img_00.jpg\n1,cam,no_such_image.jpg\n");
  test::WriteFile(tmp / "cell.yaml", CharucoCell("images: {manifest: images.csv}\n", 640));
  auto r = test::RunCellcal("detect --quiet --dataset=" + tmp.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no_such_image.jpg"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "observations.csv"));
  // An unknown camera in the manifest.
  test::WriteFile(tmp / "images.csv", "snapshot,camera,file\n0,nocam," + kCharuco + "/img_00.jpg\n");
  r = test::RunCellcal("detect --quiet --dataset=" + tmp.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("images.csv:2"), std::string::npos) << r.err;
  // An image whose size is not the camera's.
  test::WriteFile(tmp / "images.csv", "snapshot,camera,file\n0,cam," + kCharuco + "/img_00.jpg\n");
  test::WriteFile(tmp / "cell.yaml", CharucoCell("images: {manifest: images.csv}\n", 1280));
  r = test::RunCellcal("detect --quiet --dataset=" + tmp.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("640x480"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "observations.csv"));
  // An unreadable image.
  test::WriteFile(tmp / "broken.jpg", "not a jpeg");
  test::WriteFile(tmp / "images.csv", "snapshot,camera,file\n0,cam,broken.jpg\n");
  test::WriteFile(tmp / "cell.yaml", CharucoCell("images: {manifest: images.csv}\n", 640));
  r = test::RunCellcal("detect --quiet --dataset=" + tmp.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("broken.jpg"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace cellcal

#include "solver/covariance.h"

namespace cellcal {
namespace {

// A real robot (Franka Panda, ViSP's eye-in-hand data): images and robot poses go in, detect and solve run
// with no initial guess, and the hand-eye comes out close to ViSP's published eMc, within 3 of its own
// sigmas.
void ExpectVispHandEye(const std::string& robot_noise) {
  test::TempDir tmp;
  const std::string why = test::MakeVispDataset(tmp.path(), robot_noise);
  if (why.find("not found") != std::string::npos) GTEST_SKIP() << why;
  ASSERT_EQ(why, "");
  const auto solve =
      test::RunCellcal("solve --quiet --dataset=" + tmp.path() + " --out=" + (tmp / "result.yaml"));
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  // No snapshot is thrown away for the robot's noise being other than declared: it is learned instead.
  const YAML::Node yaml = YAML::LoadFile(tmp / "result.yaml");
  ASSERT_TRUE(yaml["dropped_snapshots"].IsSequence());
  EXPECT_EQ(yaml["dropped_snapshots"].size(), 0u);
  const Truth result = ReadTruth(tmp / "result.yaml");
  const Frame* he = result.frames.Find("camera/arm");
  ASSERT_NE(he, nullptr);
  ASSERT_TRUE(he->covariance.has_value());
  // ViSP's published eMc (flange_from_camera): translation (m) and theta-u (rad).
  const Pose published(QuaternionFromRotationVector({0.001783530191, 0.009173747947, 1.581782359}),
                       Eigen::Vector3d(0.05771519632, -0.03392488515, -0.04227690244));
  const Vector6d e = TangentError(published, he->parent_from_frame);
  EXPECT_LT(e.tail<3>().norm() * 1e3, 2.0);
  EXPECT_LT(RadToDeg(e.head<3>().norm()), 0.2);
  for (int i = 0; i < 6; ++i)
    EXPECT_LT(std::abs(e[i]), 3 * std::sqrt((*he->covariance)(i, i))) << "axis " << i;
  std::printf("hand-eye vs ViSP (robot declared %s): %.3f mm, %.3f deg\n", robot_noise.c_str(),
              e.tail<3>().norm() * 1e3, RadToDeg(e.head<3>().norm()));
}

TEST(Visp, EyeInHandFromImagesAndRobotPoses) {
  // The robot's noise is our assumption for a Panda (0.5 mm, 0.05 deg); it is estimated from the data anyway.
  ExpectVispHandEye("{translation_mm: 0.5, rotation_deg: 0.05}");
}

TEST(Visp, DatasheetRobotNoiseIsCorrectedNotObeyed) {
  // A Panda's datasheet repeatability (0.1 mm, 0.01 deg) is far tighter than the poses this dataset reports:
  // the robot's noise must be learned from the pixels, with no snapshot dropped and the hand-eye as good.
  ExpectVispHandEye("{translation_mm: 0.1, rotation_deg: 0.01}");
}

}  // namespace
}  // namespace cellcal

#include "problems/simulation/simulator.h"
#include "solver/bundle_adjustment.h"
#include "solver/compare.h"

namespace cellcal {
namespace {

double ObjectError(const Truth& truth, const FrameSet& result) {
  for (const FrameError& e : CompareFrames(truth.frames, result))
    if (e.kind == FrameKind::kObject) return e.translation_error_mm;
  return -1;
}

// Render the paper cell, detect, solve: the object pose stays within twice the error of solving the simulated
// observations directly; the detected corners' errors against the true projections are reported.
TEST(EndToEnd, RenderDetectSolveThePaperCell) {
  test::TempDir tmp;
  const std::string ds = tmp / "pc";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=paper_cell --seed=2 --out=" + ds).exit_code, 0);
  SolveOptions so;
  so.threads = 1;
  const Truth truth = ReadTruth(ds + "/truth.yaml");
  const double direct = ObjectError(truth, SolveBundleAdjustment(ReadDataset(ds), so).frames);
  ASSERT_EQ(test::RunCellcal("render --dataset=" + ds).exit_code, 0);
  const auto det = test::RunCellcal("detect --quiet --dataset=" + ds);
  ASSERT_EQ(det.exit_code, 0) << det.err;
  const Dataset rendered = ReadDataset(ds);
  const SolveResult r = SolveBundleAdjustment(rendered, so);
  ASSERT_TRUE(r.usable);
  const double from_images = ObjectError(truth, r.frames);
  EXPECT_LE(from_images, 2.0 * direct) << "direct " << direct << " mm, from images " << from_images << " mm";
  // Detection corner error: detected minus true projection, per image axis.
  const CellProblem problem(rendered);
  const auto res = ReprojectionErrors(problem, problem.PosesFrom(truth.frames));
  double sum = 0, sum2 = 0;
  long n = 0;
  for (const auto& e : res) {
    if (!std::isfinite(e.x()) || e.norm() > 5) continue;  // a misread corner is an outlier, not a statistic
    sum += e.x() + e.y(), sum2 += e.squaredNorm(), n += 2;
  }
  ASSERT_GT(n, 1000);
  const double mean = sum / n, rms = std::sqrt(sum2 / n);
  EXPECT_LT(rms, 1.0);
  std::printf(
      "object error: direct %.3f mm, from rendered images %.3f mm; corner error mean %.3f px, RMS %.3f px "
      "per axis over %ld\n",
      direct, from_images, mean, rms, n / 2);
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// A folder per camera instead of a manifest: the i-th image of a camera's folder (in name order, numbers by
// value) is the i-th snapshot; the same observations as through the manifest. A folder with more images
// than snapshots is refused with the counts.
TEST(ImageLayouts, PerCameraFoldersNeedNoManifest) {
  test::TempDir tmp;
  const std::string ds = tmp / "eih";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=eye_in_hand --seed=2 --out=" + ds).exit_code, 0);
  ASSERT_EQ(test::RunCellcal("render --dataset=" + ds).exit_code, 0);
  ASSERT_EQ(test::RunCellcal("detect --quiet --dataset=" + ds).exit_code, 0);
  const std::string by_manifest = test::ReadFile(ds + "/observations.csv");
  const Dataset d = ReadDataset(ds);
  std::filesystem::create_directories(ds + "/views/arm");
  for (const Snapshot& s : d.snapshots)
    std::filesystem::copy_file(test::RenderedImage(ds, "arm", s.id),
                               ds + "/views/arm/frame_" + std::to_string(s.id) + ".png");
  test::EditFile(ds + "/cell.yaml", "images: {manifest: images.csv}", "images: {per_camera: views}");
  const auto det = test::RunCellcal("detect --quiet --dataset=" + ds);
  ASSERT_EQ(det.exit_code, 0) << det.err;
  EXPECT_EQ(test::ReadFile(ds + "/observations.csv"), by_manifest);
  std::filesystem::copy_file(test::RenderedImage(ds, "arm", 0), ds + "/views/arm/frame_99.png");
  const auto extra = test::RunCellcal("detect --quiet --dataset=" + ds);
  EXPECT_EQ(extra.exit_code, 2);
  EXPECT_NE(extra.err.find("camera 'arm' has 21 images"), std::string::npos) << extra.err;
  // The same images as one video per camera (MJPEG, lossy): the same points, within a fraction of a pixel.
  std::filesystem::remove_all(ds + "/views/arm");
  {
    cv::VideoWriter w(ds + "/views/arm.avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                      cv::Size(d.cell.cameras[0].intrinsics.width_px, d.cell.cameras[0].intrinsics.height_px),
                      false);
    ASSERT_TRUE(w.isOpened());
    for (const Snapshot& s : d.snapshots)
      w.write(cv::imread(test::RenderedImage(ds, "arm", s.id), cv::IMREAD_GRAYSCALE));
  }
  const auto video = test::RunCellcal("detect --quiet --dataset=" + ds);
  ASSERT_EQ(video.exit_code, 0) << video.err;
  const std::vector<Observation> from_video = ReadDataset(ds).observations;
  ASSERT_EQ(from_video.size(), d.observations.size());
  double worst = 0;
  for (size_t i = 0; i < from_video.size(); ++i) {
    ASSERT_EQ(from_video[i].point, d.observations[i].point);
    worst = std::max({worst, std::abs(from_video[i].u_px - d.observations[i].u_px),
                      std::abs(from_video[i].v_px - d.observations[i].v_px)});
  }
  EXPECT_LT(worst, 0.5);
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// A target declared with the wrong dictionary, id or layout is found in no image: detect says what the images
// do show. Nothing found at all: exit 2, nothing written; some targets found: a warning for the others.
TEST(Detect, ATargetFoundNowhereIsExplainedByWhatTheImagesShow) {
  test::TempDir tmp;
  const std::string ds = tmp / "pc";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=paper_cell --seed=3 --out=" + ds).exit_code, 0);
  ASSERT_EQ(test::RunCellcal("render --dataset=" + ds).exit_code, 0);
  const std::string cell = test::ReadFile(ds + "/cell.yaml");
  // One marker with another dictionary: the others are found, a warning names it and what was seen.
  std::string one = cell;
  one.replace(one.find("dictionary: DICT_ARUCO_ORIGINAL"), 31, "dictionary: DICT_4X4_50");
  test::WriteFile(ds + "/cell.yaml", one);
  const auto warn = test::RunCellcal("detect --quiet --dataset=" + ds);
  ASSERT_EQ(warn.exit_code, 0) << warn.err;
  EXPECT_NE(warn.err.find("warning: " + ds + "/cell.yaml: targets[box_m0]: found in none of the"),
            std::string::npos)
      << warn.err;
  EXPECT_NE(warn.err.find("DICT_ARUCO_ORIGINAL markers with ids 0,"), std::string::npos) << warn.err;
  EXPECT_NE(warn.out.find("carry ids no target in cell.yaml has (ignored): DICT_ARUCO_ORIGINAL ids 0"),
            std::string::npos)
      << warn.out;
  // Every target with a wrong dictionary (the tool grid too): nothing found, exit 2, nothing written.
  std::string all = cell;
  for (size_t at = all.find("DICT_ARUCO_ORIGINAL"); at != std::string::npos;
       at = all.find("DICT_ARUCO_ORIGINAL"))
    all.replace(at, 19, "DICT_5X5_100");
  test::WriteFile(ds + "/cell.yaml", all);
  std::filesystem::remove(ds + "/observations.csv");
  const auto none = test::RunCellcal("detect --quiet --dataset=" + ds);
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(
      none.err.find("declared: marker, dictionary DICT_5X5_100, id 0); the images show: DICT_ARUCO_ORIGINAL"),
      std::string::npos)
      << none.err;
  EXPECT_FALSE(std::filesystem::exists(ds + "/observations.csv"));
}

TEST(Detect, AChessboardWithTheWrongLayoutNamesTheLayoutSeen) {
  const std::string real = std::string(CELLCAL_SHARED_DIR) + "/datasets/real/opencv_chessboard";
  if (!std::filesystem::exists(real)) GTEST_SKIP() << "shared real data not found at " << real;
  test::TempDir tmp;
  test::WriteFile(
      tmp / "cell.yaml",
      "format: 1\nsessions: [s]\nboards: [b]\ncameras:\n"
      "  - {name: cam, mount: world, intrinsics_file: {path: " +
          real +
          "/left_intrinsics.yml, format: opencv}, pixel_noise_px: 0.3, extrinsics: {translation_m: [0, 0, "
          "0], "
          "quaternion_wxyz: [1, 0, 0, 0]}, fixed: true}\n"
          "targets:\n  - {name: chess, kind: chessboard, mount: board/b, cols: 10, rows: 7, square_m: "
          "0.025, offset: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}, offset_prior: fixed}\n"
          "images: {pattern: \"" +
          real + "/left0{snapshot}.jpg\", camera: cam}\n");
  test::WriteFile(tmp / "snapshots.csv", "snapshot,session\n1,s\n2,s\n3,s\n4,s\n");
  const auto det = test::RunCellcal("detect --quiet --dataset=" + tmp.path());
  EXPECT_EQ(det.exit_code, 2);
  EXPECT_NE(
      det.err.find("targets[chess]: found in none of the 4 images (declared: chessboard); the images show: "
                   "chessboards of cols: 9, rows: 6"),
      std::string::npos)
      << det.err;
}

}  // namespace
}  // namespace cellcal

namespace cellcal {
namespace {

// `cellcal init` on the real eye-in-hand data: the camera, the chessboard's layout and the pose convention
// are found; with the marked values filled in (the camera's intrinsics from franka_camera.xml, the square's
// side), the skeleton detects and solves to ViSP's published hand-eye.
TEST(Init, VispImagesAndPosesGiveASkeletonThatSolves) {
  const std::string visp = std::string(CELLCAL_SHARED_DIR) + "/datasets/real/visp_eye_in_hand";
  if (!std::filesystem::exists(visp)) GTEST_SKIP() << "shared real data not found at " << visp;
  test::TempDir tmp;
  const std::string ds = tmp / "cell";
  const auto init = test::RunCellcal("init --out=" + ds + " --images=" + visp + " '--poses=" + visp +
                                     "/franka_pose_rPe_{snapshot}.yaml'");
  ASSERT_EQ(init.exit_code, 0) << init.err;
  std::string cell = test::ReadFile(ds + "/cell.yaml");
  for (const char* want :
       {"kind: chessboard", "cols: 9", "rows: 6", "mount: flange", "width_px: 640, height_px: 480",
        "poses: {length_unit: m, rotation: rotation_vector_rad}"})
    EXPECT_NE(cell.find(want), std::string::npos) << want << "\n" << cell;
  EXPECT_EQ(ReadDataset(ds, false).snapshots.size(), 8u);
  // The user's part: the values marked CONFIRM that matter here.
  cell.replace(cell.find("fx_px: 640, fy_px: 640, cx_px: 319.5, cy_px: 239.5"), 50,
               "fx_px: 607.5931396484375, fy_px: 607.574951171875, cx_px: 323.46282958984375, cy_px: "
               "243.25529479980469");
  cell.replace(cell.find("square_m: 0.025"), 15, "square_m: 0.0236");
  test::WriteFile(ds + "/cell.yaml", cell);
  ASSERT_EQ(test::RunCellcal("detect --quiet --dataset=" + ds).exit_code, 0);
  const auto solve = test::RunCellcal("solve --quiet --dataset=" + ds + " --out=" + (tmp / "result.yaml"));
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const Frame* he = ReadTruth(tmp / "result.yaml").frames.Find("camera/camera");
  ASSERT_NE(he, nullptr);
  const Pose published(QuaternionFromRotationVector({0.001783530191, 0.009173747947, 1.581782359}),
                       Eigen::Vector3d(0.05771519632, -0.03392488515, -0.04227690244));
  const Vector6d e = TangentError(published, he->parent_from_frame);
  EXPECT_LT(e.tail<3>().norm() * 1e3, 2.0);
  EXPECT_LT(RadToDeg(e.head<3>().norm()), 0.2);
}

// On the rendered paper cell, render's folder of images per camera: every camera with its size, and every
// marker id of the box and of the tool grid in the right dictionary.
TEST(Init, RenderedPaperCellFindsEveryCameraAndMarker) {
  test::TempDir tmp;
  const std::string ds = tmp / "pc";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=paper_cell --seed=2 --out=" + ds).exit_code, 0);
  ASSERT_EQ(test::RunCellcal("render --dataset=" + ds).exit_code, 0);
  const Dataset d = ReadDataset(ds);
  // render's folder of images per camera is what init reads (issue 24: a flat folder was one camera).
  std::filesystem::rename(ds + "/images", tmp / "views");
  const auto init = test::RunCellcal("init --out=" + (tmp / "skeleton") + " --images=" + (tmp / "views"));
  ASSERT_EQ(init.exit_code, 0) << init.err;
  const std::string cell = test::ReadFile(tmp / "skeleton/cell.yaml");
  for (const Camera& c : d.cell.cameras)
    EXPECT_NE(cell.find("- name: " + c.name + "\n"), std::string::npos) << c.name;
  EXPECT_NE(cell.find("DICT_ARUCO_ORIGINAL markers seen, ids 0, 1, 2, 3, 4, 5, 10, 11, 12, 13"),
            std::string::npos)
      << cell;
  EXPECT_NE(init.out.find("10 DICT_ARUCO_ORIGINAL markers"), std::string::npos) << init.out;
  // The skeleton reads as a cell (every CONFIRM is a valid value).
  EXPECT_EQ(ReadDataset(tmp / "skeleton", false).cell.targets.size(), 10u);
  // Its manifest names the images relative to it (issue 24: absolute paths), and still finds them when the
  // two folders move together.
  const std::string manifest = test::ReadFile(tmp / "skeleton/images.csv");
  EXPECT_NE(manifest.find(",../views/" + d.cell.cameras[0].name + "/snapshot_"), std::string::npos)
      << manifest;
  EXPECT_EQ(manifest.find("," + tmp.path()), std::string::npos) << manifest;
  test::TempDir moved;
  std::filesystem::rename(tmp / "skeleton", moved / "skeleton");
  std::filesystem::rename(tmp / "views", moved / "views");
  EXPECT_EQ(test::RunCellcal("detect --quiet --dataset=" + (moved / "skeleton")).exit_code, 0);
  std::filesystem::rename(moved / "skeleton", tmp / "skeleton");
  std::filesystem::rename(moved / "views", tmp / "views");
  // The flat layout of several cameras in one folder (CAMERA_SNAPSHOT.png) is refused, naming the series,
  // rather than read as one camera (issue 24: one camera of 90 snapshots, a false marker id).
  std::filesystem::create_directories(tmp / "flat");
  for (const Camera& c : d.cell.cameras)
    for (int id : {0, 1, 2})
      std::filesystem::copy_file(tmp / ("views/" + c.name + "/snapshot_000" + std::to_string(id) + ".png"),
                                 tmp / ("flat/" + c.name + "_" + std::to_string(id) + ".png"));
  const auto flat = test::RunCellcal("init --out=" + (tmp / "flat_cell") + " --images=" + (tmp / "flat"));
  EXPECT_EQ(flat.exit_code, 2);
  EXPECT_NE(flat.err.find("fall into 3 numbered series (arm_*, global_0_*, global_1_*)"), std::string::npos)
      << flat.err;
  // Bad input: no folder, a folder with a cell.yaml already.
  EXPECT_EQ(test::RunCellcal("init --out=" + (tmp / "x") + " --images=" + (tmp / "none")).exit_code, 2);
  EXPECT_EQ(test::RunCellcal("init --out=" + (tmp / "skeleton") + " --images=" + (tmp / "views")).exit_code,
            2);
}

// With the robot's pose files, init tells the mounts from how the markers move: on the rendered paper cell
// the fixed cameras see the box's markers keep their place and the tool grid's move, the arm camera sees the
// box's move. With the sizes and intrinsics marked CONFIRM filled in, the skeleton detects and solves, the
// hand-eye within 0.5 mm and 0.05 deg of the truth (issue 24: every camera and marker was put on the world,
// and solve refused the cell with 13 reasons).
TEST(Init, RenderedRobotCellPutsTheArmCameraOnTheFlange) {
  test::TempDir tmp;
  const std::string ds = tmp / "pc";
  ASSERT_EQ(test::RunCellcal("simulate --scenario=paper_cell --seed=2 --out=" + ds).exit_code, 0);
  ASSERT_EQ(test::RunCellcal("render --dataset=" + ds).exit_code, 0);
  const Dataset d = ReadDataset(ds);
  std::filesystem::create_directories(tmp / "poses");
  for (const Snapshot& s : d.snapshots) {  // as a controller writes them: x y z (mm) qw qx qy qz
    const Pose& p = *s.measured_world_from_flange;
    const Eigen::Quaterniond& q = p.rotation;
    test::WriteFile(tmp / ("poses/pose_" + std::to_string(s.id) + ".txt"),
                    FormatDouble(1e3 * p.translation.x()) + " " + FormatDouble(1e3 * p.translation.y()) +
                        " " + FormatDouble(1e3 * p.translation.z()) + " " + FormatDouble(q.w()) + " " +
                        FormatDouble(q.x()) + " " + FormatDouble(q.y()) + " " + FormatDouble(q.z()) + "\n");
  }
  const std::string sk = tmp / "skeleton";
  const auto init = test::RunCellcal("init --out=" + sk + " --images=" + ds +
                                     "/images '--poses=" + (tmp / "poses") + "/pose_{snapshot}.txt'");
  ASSERT_EQ(init.exit_code, 0) << init.err;
  std::string cell = test::ReadFile(sk + "/cell.yaml");
  const Dataset skeleton = ReadDataset(sk, false);
  for (const Camera& c : skeleton.cell.cameras)
    EXPECT_EQ(c.mount.kind, c.name == "arm" ? MountKind::kFlange : MountKind::kWorld) << c.name << "\n"
                                                                                      << cell;
  for (const Target& t : skeleton.cell.targets) {
    const int id = std::stoi(t.name.substr(t.name.find('_') + 1));  // marker_ID
    EXPECT_EQ(t.mount.kind, id >= 10 ? MountKind::kFlange : MountKind::kWorld) << t.name << "\n" << cell;
  }
  EXPECT_NE(cell.find("keeps its place in global_"), std::string::npos) << cell;  // the reason, for the user
  // The user's part: the intrinsics and the markers' sides.
  for (const Camera& c : d.cell.cameras) {
    const size_t at = cell.find("intrinsics: {", cell.find("- name: " + c.name + "\n"));
    const size_t end = cell.find('}', at);
    const CameraIntrinsics& in = c.intrinsics;
    std::string k = "intrinsics: {width_px: 640, height_px: 480, fx_px: " + FormatDouble(in.fx_px) +
                    ", fy_px: " + FormatDouble(in.fy_px) + ", cx_px: " + FormatDouble(in.cx_px) +
                    ", cy_px: " + FormatDouble(in.cy_px) + ", distortion: [";
    for (size_t i = 0; i < in.distortion.size(); ++i) k += (i ? ", " : "") + FormatDouble(in.distortion[i]);
    cell.replace(at, end + 1 - at, k + "]}");
  }
  for (int id : {10, 11, 12, 13}) {
    const size_t at = cell.find("side_m: 0.05", cell.find("name: marker_" + std::to_string(id) + "\n"));
    cell.replace(at, 12, "side_m: 0.1");
  }
  test::WriteFile(sk + "/cell.yaml", cell);
  ASSERT_EQ(test::RunCellcal("detect --quiet --dataset=" + sk).exit_code, 0);
  const auto solve = test::RunCellcal("solve --quiet --dataset=" + sk + " --out=" + (tmp / "result.yaml"));
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const Frame* he = ReadTruth(tmp / "result.yaml").frames.Find("camera/arm");
  const Frame* truth = ReadTruth(ds + "/truth.yaml").frames.Find("camera/arm");
  ASSERT_TRUE(he && truth);
  const Vector6d e = TangentError(truth->parent_from_frame, he->parent_from_frame);
  EXPECT_LT(e.tail<3>().norm() * 1e3, 0.5);
  EXPECT_LT(RadToDeg(e.head<3>().norm()), 0.05);
}

}  // namespace
}  // namespace cellcal
