// A corpus of malformed datasets, each made from a valid simulated paper cell by one edit. `cellcal validate`
// must refuse every one with exit code 2 and a message naming the file and the field (and, where the parser
// knows it, the line of the edit), and write nothing to stdout.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace cellcal {
namespace {

namespace fs = std::filesystem;

struct Case {
  std::string name;
  std::string file;  // file of the dataset to edit ("" = the directory itself)
  std::string from,
      to;  // replace the first occurrence; from == "" replaces the whole file; to == "<delete>" deletes it
  std::vector<std::string> expect;  // substrings of the error message
  bool check_line = false;          // the message must carry FILE:LINE of the edit
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

const std::vector<Case>& Cases() {
  static const std::vector<Case> cases = {
      {"empty_cell_yaml", "cell.yaml", "", "", {"cell.yaml", "empty"}},
      {"missing_cell_yaml", "cell.yaml", "", "<delete>", {"cell.yaml", "cannot open"}},
      {"missing_dataset_dir", "", "", "<delete>", {"not a directory"}},
      {"yaml_syntax_error",
       "cell.yaml",
       "sessions: [session_0]",
       "sessions: [session_0",
       {"cell.yaml", "YAML syntax error"}},
      {"wrong_version",
       "cell.yaml",
       "format: 1",
       "format: 7",
       {"cell.yaml", "format", "unsupported format version 7"},
       true},
      {"missing_format", "cell.yaml", "format: 1\n", "\n", {"cell.yaml", "format", "missing field"}},
      {"unknown_top_level_field",
       "cell.yaml",
       "objects: [box]",
       "camreas: []\nobjects: [box]",
       {"cell.yaml", "camreas", "unknown field"},
       true},
      {"focal_not_a_number",
       "cell.yaml",
       "fx_px: 525",
       "fx_px: abc",
       {"cell.yaml", "cameras[0].intrinsics.fx_px", "expected a number"},
       true},
      {"negative_focal",
       "cell.yaml",
       "fx_px: 525",
       "fx_px: -525",
       {"cell.yaml", "cameras[0].intrinsics.fx_px", "positive"},
       true},
      {"negative_image_width",
       "cell.yaml",
       "width_px: 640",
       "width_px: -640",
       {"cell.yaml", "cameras[0].intrinsics.width_px", "positive"},
       true},
      {"six_distortion_coefficients",
       "cell.yaml",
       "distortion: [0.02, -0.06, 0, 0, 0]",
       "distortion: [0.02, -0.06, 0, 0, 0, 0]",
       {"cell.yaml", "cameras[0].intrinsics.distortion", "0, 4, 5, 8, 12 or 14"},
       true},
      {"unknown_camera_mount",
       "cell.yaml",
       "mount: world",
       "mount: ceiling",
       {"cell.yaml", "cameras[0].mount", "ceiling"},
       true},
      {"duplicate_camera_name",
       "cell.yaml",
       "name: global_1",
       "name: global_0",
       {"cell.yaml", "cameras[1].name", "duplicate camera name"},
       true},
      {"misspelt_camera_field",
       "cell.yaml",
       "pixel_noise_px: 1",
       "pixel_nosie_px: 1",
       {"cell.yaml", "cameras[0].pixel_nosie_px", "unknown field"},
       true},
      {"negative_pixel_noise",
       "cell.yaml",
       "pixel_noise_px: 1",
       "pixel_noise_px: -1",
       {"cell.yaml", "cameras[0].pixel_noise_px", "positive"},
       true},
      {"unknown_target_kind",
       "cell.yaml",
       "kind: marker",
       "kind: hexagon",
       {"cell.yaml", "targets[0].kind", "unknown target kind"},
       true},
      {"negative_marker_size",
       "cell.yaml",
       "side_m: 0.05",
       "side_m: -0.05",
       {"cell.yaml", "targets[0].side_m", "positive"},
       true},
      {"unknown_dictionary",
       "cell.yaml",
       "dictionary: DICT_ARUCO_ORIGINAL",
       "dictionary: DICT_9X9_50",
       {"cell.yaml", "targets[0].dictionary", "unknown dictionary"},
       true},
      {"marker_id_beyond_dictionary",
       "cell.yaml",
       "id: 0",
       "id: 5000",
       {"cell.yaml", "targets[0].id", "beyond DICT_ARUCO_ORIGINAL"},
       true},
      {"duplicate_marker_id",
       "cell.yaml",
       "id: 1",
       "id: 0",
       {"cell.yaml", "targets[1].id", "duplicate marker id 0"},
       true},
      {"unknown_object",
       "cell.yaml",
       "mount: object/box",
       "mount: object/crate",
       {"cell.yaml", "targets[0].mount", "unknown object 'crate'"},
       true},
      {"non_unit_quaternion",
       "cell.yaml",
       "quaternion_wxyz: [1, 0, 0, 0]",
       "quaternion_wxyz: [1, 0.5, 0, 0]",
       {"cell.yaml", "targets[0].offset.quaternion_wxyz", "unit quaternion"},
       true},
      {"nan_translation",
       "cell.yaml",
       "translation_m: [-0.1, -0.07, 0.2]",
       "translation_m: [.nan, -0.07, 0.2]",
       {"cell.yaml", "targets[0].offset.translation_m[0]", "finite"},
       true},
      {"two_translations",
       "cell.yaml",
       "translation_m: [-0.1, -0.07, 0.2]",
       "translation_m: [-0.1, -0.07, 0.2], translation_mm: [1, 2, 3]",
       {"cell.yaml", "targets[0].offset", "not both"},
       true},
      {"prior_without_offset",
       "cell.yaml",
       "    offset: {translation_m: [-0.1, -0.07, 0.2], quaternion_wxyz: [1, 0, 0, 0]}\n",
       "",
       {"cell.yaml", "targets[0].offset", "needs the nominal offset"}},
      {"robot_covariance_not_symmetric",
       "cell.yaml",
       "noise: {translation_mm: 0.1, rotation_deg: 0.01}",
       "noise: {covariance_rad_m: [1e-8, 1e-9, 0, 0, 0, 0,  0, 1e-8, 0, 0, 0, 0,  0, 0, 1e-8, 0, 0, 0,  0, "
       "0, 0, "
       "1e-8, 0, 0,  0, 0, 0, 0, 1e-8, 0,  0, 0, 0, 0, 0, 1e-8]}",
       {"cell.yaml", "robot.noise.covariance_rad_m", "symmetric"},
       true},
      {"robot_covariance_partly_exact_rotation",
       "cell.yaml",
       "noise: {translation_mm: 0.1, rotation_deg: 0.01}",
       "noise: {covariance_rad_m: [0, 0, 0, 0, 0, 0,  0, 1e-8, 0, 0, 0, 0,  0, 0, 1e-8, 0, 0, 0,  0, 0, 0, "
       "1e-8, 0, "
       "0,  0, 0, 0, 0, 1e-8, 0,  0, 0, 0, 0, 0, 1e-8]}",
       {"cell.yaml", "robot.noise.covariance_rad_m", "some axes only"},
       true},
      {"robot_covariance_and_sigmas",
       "cell.yaml",
       "noise: {translation_mm: 0.1, rotation_deg: 0.01}",
       "noise: {translation_mm: 0.1, rotation_deg: 0.01, covariance_rad_m: [1e-8, 0, 0, 0, 0, 0,  0, 1e-8, "
       "0, 0, 0, "
       "0,  0, 0, 1e-8, 0, 0, 0,  0, 0, 0, 1e-8, 0, 0,  0, 0, 0, 0, 1e-8, 0,  0, 0, 0, 0, 0, 1e-8]}",
       {"cell.yaml", "robot.noise.covariance_rad_m", "not both"},
       true},
      {"robot_without_noise",
       "cell.yaml",
       "  noise: {translation_mm: 0.1, rotation_deg: 0.01}\n",
       "",
       {"cell.yaml", "robot.noise", "missing field"}},
      {"bad_euler_sequence",
       "cell.yaml",
       "rotation: quaternion_wxyz}",
       "rotation: euler_deg, euler_sequence: ZZX, euler_frame: intrinsic}",
       {"cell.yaml", "robot.poses.euler_sequence", "ZZX"},
       true},
      {"kinematics_unknown_convention",
       "cell.yaml",
       "  noise: {",
       "  kinematics: {convention: hd, joint_unit: rad, joints: [{a_m: 0, alpha_deg: 0, d_m: 0}]}\n  noise: "
       "{",
       {"cell.yaml", "robot.kinematics.convention", "expected dh"},
       true},
      {"kinematics_joint_without_alpha",
       "cell.yaml",
       "  noise: {",
       "  kinematics: {convention: dh, joint_unit: rad, joints: [{a_m: 0, d_m: 0}]}\n  noise: {",
       {"cell.yaml", "robot.kinematics.joints[0].alpha_deg", "missing field"},
       true},
      {"kinematics_estimate_unknown_parameter",
       "cell.yaml",
       "  noise: {",
       "  kinematics: {convention: dh, joint_unit: rad, joints: [{a_m: 0, alpha_deg: 0, d_m: 0, estimate: "
       "[a, "
       "beta]}]}\n  noise: {",
       {"cell.yaml", "robot.kinematics.joints[0].estimate", "'beta': expected a, alpha, d or theta_offset"},
       true},
      {"kinematics_negative_prior_sigma",
       "cell.yaml",
       "  noise: {",
       "  kinematics: {convention: dh, joint_unit: rad, joints: [{a_m: 0, alpha_deg: 0, d_m: 0, sigma_mm: "
       "-1}]}\n  noise: {",
       {"cell.yaml", "robot.kinematics.joints[0].sigma_mm"},
       true},
      {"flange_camera_without_robot",
       "cell.yaml",
       "robot:\n  noise: {translation_mm: 0.1, rotation_deg: 0.01}\n  poses: {length_unit: mm, rotation: "
       "quaternion_wxyz}\n",
       "",
       {"cell.yaml", "cameras[2].mount", "needs a robot"}},
      {"missing_intrinsics_file",
       "cell.yaml",
       "intrinsics: {width_px: 640, height_px: 480, fx_px: 525, fy_px: 525, cx_px: 319.5, cy_px: 239.5, "
       "distortion: [0.02, -0.06, 0, 0, 0]}",
       "intrinsics_file: {path: no_such_camera.yml}",
       {"cell.yaml", "cameras[0].intrinsics_file.path", "does not exist"},
       true},
      {"missing_snapshots_file", "snapshots.csv", "", "<delete>", {"snapshots.csv", "cannot open"}},
      {"snapshot_row_too_short",
       "snapshots.csv",
       ",0.15643924638371318,-0.5650571862345276,0.4635308227416487,-0.6643615844132355\n",
       ",0.15643924638371318,-0.5650571862345276,0.4635308227416487\n",
       {"snapshots.csv:3", "expected 9 comma-separated values"}},
      {"duplicate_snapshot_id",
       "snapshots.csv",
       "\n1,session_0",
       "\n0,session_0",
       {"snapshots.csv:4", "column snapshot", "duplicate snapshot id 0"}},
      {"unknown_session",
       "snapshots.csv",
       "\n0,session_0",
       "\n0,session_9",
       {"snapshots.csv:3", "column session", "unknown session 'session_9'"}},
      {"non_unit_robot_quaternion",
       "snapshots.csv",
       ",0.15643924638371318,",
       ",0.95643924638371318,",
       {"snapshots.csv:3", "column r1", "unit quaternion"}},
      {"robot_translation_not_a_number",
       "snapshots.csv",
       "\n0,session_0,",
       "\n0,session_0,x",
       {"snapshots.csv:3", "column tx", "finite number"}},
      {"empty_observations", "observations.csv", "", "", {"observations.csv", "empty"}},
      {"observations_header", "observations.csv", "u_px,v_px", "u,v", {"observations.csv:1", "header"}},
      {"unknown_camera",
       "observations.csv",
       "\n0,global_0,",
       "\n0,global_7,",
       {"observations.csv:2", "column camera", "unknown camera 'global_7'"}},
      {"unknown_target",
       "observations.csv",
       "\n0,global_0,box_m0,",
       "\n0,global_0,box_m9,",
       {"observations.csv:2", "column target", "unknown target 'box_m9'"}},
      {"point_out_of_range",
       "observations.csv",
       "\n0,global_0,box_m0,0,",
       "\n0,global_0,box_m0,7,",
       {"observations.csv:2", "column point", "has no point 7"}},
      {"pixel_outside_image",
       "observations.csv",
       "\n0,global_0,box_m0,0,300.",
       "\n0,global_0,box_m0,0,900.",
       {"observations.csv:2", "column u_px", "outside the image"}},
      {"nan_pixel",
       "observations.csv",
       "\n0,global_0,box_m0,0,300.",
       "\n0,global_0,box_m0,0,nan,300.",
       {"observations.csv:2"}},
      {"pixel_not_finite",
       "observations.csv",
       "\n0,global_0,box_m0,0,300.900386,",
       "\n0,global_0,box_m0,0,inf,",
       {"observations.csv:2", "column u_px", "finite"}},
      {"unknown_snapshot",
       "observations.csv",
       "\n0,global_0,box_m0,0,",
       "\n999,global_0,box_m0,0,",
       {"observations.csv:2", "column snapshot", "unknown snapshot 999"}},
      {"duplicate_observation",
       "observations.csv",
       "\n0,global_0,box_m0,1,",
       "\n0,global_0,box_m0,0,",
       {"observations.csv:3", "duplicate observation"}},
  };
  return cases;
}

// The valid base dataset, simulated once by the binary itself.
const std::string& BaseDataset() {
  static test::TempDir dir;
  static const std::string path = [] {
    const std::string p = dir / "paper_cell";
    const auto r = test::RunCellcal("simulate --scenario=paper_cell --seed=1 --out=" + p);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return p;
  }();
  return path;
}

int LineOf(const std::string& text, size_t offset) {
  int line = 1;
  for (size_t i = 0; i < offset; ++i) line += text[i] == '\n';
  return line;
}

class Malformed : public ::testing::TestWithParam<Case> {};

TEST(Malformed, BaseDatasetIsValid) {
  const auto r = test::RunCellcal("validate --dataset=" + BaseDataset());
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_P(Malformed, IsRefusedWithExitCode2AndANamedField) {
  const Case& c = GetParam();
  test::TempDir tmp;
  const std::string dir = tmp / "ds";
  fs::copy(BaseDataset(), dir, fs::copy_options::recursive);
  int expected_line = 0;
  if (c.file.empty()) {
    fs::remove_all(dir);
  } else if (c.to == "<delete>") {
    fs::remove(dir + "/" + c.file);
  } else {
    const std::string path = dir + "/" + c.file;
    std::string text = test::ReadFile(path);
    if (c.from.empty()) {
      text = c.to;
    } else {
      const size_t at = text.find(c.from);
      ASSERT_NE(at, std::string::npos)
          << "the base dataset changed: '" << c.from << "' not found in " << c.file;
      expected_line = LineOf(text, at + (c.from[0] == '\n' ? 1 : 0));
      text.replace(at, c.from.size(), c.to);
    }
    test::WriteFile(path, text);
  }
  const auto r = test::RunCellcal("validate --dataset=" + dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  for (const std::string& s : c.expect)
    EXPECT_NE(r.err.find(s), std::string::npos) << "expected '" << s << "' in: " << r.err;
  if (c.check_line) {
    const std::string where = c.file + ":" + std::to_string(expected_line) + ":";
    EXPECT_NE(r.err.find(where), std::string::npos) << "expected '" << where << "' in: " << r.err;
  }
  // Scripts get the same errors as JSON.
  const auto j = test::RunCellcal("validate --json --dataset=" + dir);
  EXPECT_EQ(j.exit_code, 2);
  const auto parsed = nlohmann::json::parse(j.out, nullptr, false);
  ASSERT_FALSE(parsed.is_discarded()) << j.out;
  EXPECT_EQ(parsed["valid"], false);
  EXPECT_FALSE(parsed["errors"].empty());
}

INSTANTIATE_TEST_SUITE_P(Corpus,
                         Malformed,
                         ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

TEST(Malformed, CorpusIsLargeEnough) { EXPECT_GE(Cases().size(), 20u); }

TEST(Malformed, SeveralErrorsAreReportedTogether) {
  test::TempDir tmp;
  const std::string dir = tmp / "ds";
  fs::copy(BaseDataset(), dir, fs::copy_options::recursive);
  std::string text = test::ReadFile(dir + "/cell.yaml");
  text.replace(text.find("fx_px: 525"), 10, "fx_px: -1");
  text.replace(text.find("side_m: 0.05"), 12, "side_m: 0");
  test::WriteFile(dir + "/cell.yaml", text);
  const auto r = test::RunCellcal("validate --dataset=" + dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cameras[0].intrinsics.fx_px"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("targets[0].side_m"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace cellcal
