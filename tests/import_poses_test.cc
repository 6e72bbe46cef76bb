// `cellcal import-poses`: robot poses from one file per snapshot, in each form controllers and tools write,
// read to the same pose; a bad number and a quaternion that is not a unit one refused naming the file; one
// counted file of many transforms, the direction in the header, the numbers as written.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "io/dataset_io.h"
#include "test_util.h"

namespace cellcal {
namespace {

using test::RunCellcal;
using test::TempDir;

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

// Real sets as they ship (issue 24): one counted file of 4x4 matrices (a count, then the matrices, row by
// row) becomes snapshots 0..N-1; only cell.yaml's robot section is read (a camera's intrinsics file may not
// exist yet); the header says the direction the values are in; and a value comes back as it was written.
TEST(ImportPoses, ACountedFileTheDirectionInTheHeaderAndTheNumbersAsWritten) {
  TempDir tmp;
  const std::string robot =
      "format: 1\nrobot:\n  noise: {translation_mm: 0.1, rotation_deg: 0.01}\n  poses: {length_unit: mm, "
      "rotation: quaternion_wxyz, direction: flange_from_world}\n";
  const std::string targets =
      "targets:\n  - {name: board, kind: chessboard, cols: 9, rows: 6, square_mm: 25, mount: world}\n";
  test::WriteFile(tmp / "cell.yaml", robot +
                                         "cameras:\n  - {name: arm, mount: flange, pixel_noise_px: 0.3, "
                                         "intrinsics_file: {path: arm.yml}}\n" +
                                         targets);
  // Three transforms: 90 deg about z at (100, 200, 300) mm; the identity; 180 deg about x at (-2.69624, 0,
  // 5).
  test::WriteFile(tmp / "RobotPoses.txt",
                  "3\n0 -1 0 100\n1 0 0 200\n0 0 1 300\n0 0 0 1\n"
                  "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"
                  "1 0 0 -2.69624\n0 -1 0 0\n0 0 -1 5\n0 0 0 1\n");
  const auto r = RunCellcal("import-poses --dataset=" + tmp.path() + " --pattern=RobotPoses.txt");
  ASSERT_EQ(r.exit_code, 0) << r.err << " (the intrinsics file does not exist yet: not needed here)";
  EXPECT_NE(r.out.find("imported 3 robot poses (snapshots 0..2)"), std::string::npos) << r.out;
  const std::string csv = test::ReadFile(tmp / "snapshots.csv");
  EXPECT_EQ(csv.rfind("# measured flange_from_world", 0), 0u) << csv;
  EXPECT_NE(csv.find(",-2.69624,"), std::string::npos) << "the number as written: " << csv;
  // Read back (now with a cell whose camera reads): each snapshot is the inverse of its flange_from_world.
  test::WriteFile(tmp / "cell.yaml",
                  robot +
                      "cameras:\n  - {name: arm, mount: flange, pixel_noise_px: 0.3,\n"
                      "     intrinsics: {width_px: 640, height_px: 480, fx_px: 600, fy_px: "
                      "600, cx_px: 320, cy_px: 240}}\n" +
                      targets);
  test::WriteFile(tmp / "observations.csv", "snapshot,camera,target,point,u_px,v_px\n");
  const Dataset d = ReadDataset(tmp.path());
  ASSERT_EQ(d.snapshots.size(), 3u);
  const Pose first(QuaternionFromRotationVector({0, 0, kPi / 2}), Eigen::Vector3d(0.1, 0.2, 0.3));
  test::ExpectPoseNear(*d.snapshots[0].measured_world_from_flange, first.Inverse(), 1e-12, "snapshot 0");
  EXPECT_EQ(d.snapshots[2].id, 2);
  // A count that does not fit the numbers, and a 3x3 part that is not a rotation, are refused naming the
  // file.
  test::WriteFile(tmp / "short.txt", "2\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  const auto bad = RunCellcal("import-poses --dataset=" + tmp.path() + " --pattern=short.txt");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("short.txt"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("the count is 2"), std::string::npos) << bad.err;
  test::WriteFile(tmp / "skew.txt", "1\n1 1 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  const auto skew = RunCellcal("import-poses --dataset=" + tmp.path() + " --pattern=skew.txt");
  EXPECT_EQ(skew.exit_code, 2);
  EXPECT_NE(skew.err.find("transform 0 of 1: the 3x3 part is not a rotation matrix"), std::string::npos)
      << skew.err;
  // Zero-padded names: {snapshot:03d} stands for p_001, p_010.
  test::WriteFile(tmp / "p_001.csv", "100, 200, 300, 1, 0, 0, 0\n");
  test::WriteFile(tmp / "p_010.csv", "100, 200, 300, 1, 0, 0, 0\n");
  const auto padded =
      RunCellcal("import-poses --dataset=" + tmp.path() + " '--pattern=p_{snapshot:03d}.csv'");
  ASSERT_EQ(padded.exit_code, 0) << padded.err;
  EXPECT_NE(padded.out.find("imported 2 robot poses (snapshots 1..10)"), std::string::npos) << padded.out;
  const auto none = RunCellcal("import-poses --dataset=" + tmp.path() + " --pattern=missing.txt");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("{snapshot}"), std::string::npos) << none.err;
}

// Joint angles from one ROS joint-state file per snapshot, found by the model's joint names (or NAME_joint),
// next to the pose files: written into the q_ columns in the model's joint unit and read back as given.
TEST(ImportPoses, JointStatesFillTheJointColumns) {
  TempDir sim, tmp;
  ASSERT_EQ(RunCellcal("simulate --scenario=kinematic_arm --seed=2 --out=" + sim.path()).exit_code, 0);
  const Dataset original = ReadDataset(sim.path());
  test::WriteFile(tmp / "cell.yaml", test::ReadFile(sim / "cell.yaml"));
  std::filesystem::create_directories(tmp / "joints");
  for (const Snapshot& s : original.snapshots) {
    const Pose& p = *s.measured_world_from_flange;
    const Eigen::Quaterniond& q = p.rotation;
    char pose[256];
    std::snprintf(pose, sizeof(pose), "%.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", p.translation.x(),
                  p.translation.y(), p.translation.z(), q.w(), q.x(), q.y(), q.z());
    test::WriteFile(tmp / ("pose_" + std::to_string(s.id) + ".txt"), pose);
    // ur_robot_driver's order and names, wrist_3 first: matched by name, not by position.
    const std::vector<double>& a = s.joint_angles_rad;
    char joints[512];
    std::snprintf(
        joints, sizeof(joints),
        "header: {seq: %d}\nname: [wrist_3_joint, shoulder_pan_joint, shoulder_lift_joint, elbow_joint, "
        "wrist_1_joint, wrist_2_joint]\nposition: [%.17g, %.17g, %.17g, %.17g, %.17g, %.17g]\nvelocity: "
        "[]\n",
        s.id, a[5], a[0], a[1], a[2], a[3], a[4]);
    test::WriteFile(tmp / ("joints/state_" + std::to_string(s.id) + ".yaml"), joints);
  }
  const auto r = RunCellcal("import-poses --dataset=" + tmp.path() +
                            " --pattern=pose_{snapshot}.txt --joint_states=joints/state_{snapshot}.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("with joint angles"), std::string::npos) << r.out;
  test::WriteFile(tmp / "observations.csv", "snapshot,camera,target,point,u_px,v_px\n");
  const Dataset d = ReadDataset(tmp.path());
  ASSERT_EQ(d.snapshots.size(), original.snapshots.size());
  for (size_t k = 0; k < d.snapshots.size(); ++k) {
    ASSERT_EQ(d.snapshots[k].joint_angles_rad.size(), 6u);
    for (int j = 0; j < 6; ++j)
      EXPECT_NEAR(d.snapshots[k].joint_angles_rad[j], original.snapshots[k].joint_angles_rad[j], 1e-12);
  }
  // A joint-state file without one of the model's joints names it; a pose without its joint-state file too.
  ASSERT_TRUE(test::EditFile(tmp / "joints/state_3.yaml", "elbow_joint", "elbow_jnt"));
  const auto bad = RunCellcal("import-poses --dataset=" + tmp.path() +
                              " --pattern=pose_{snapshot}.txt --joint_states=joints/state_{snapshot}.yaml");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("state_3.yaml"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("no joint named elbow or elbow_joint"), std::string::npos) << bad.err;
  std::filesystem::remove(tmp / "joints/state_3.yaml");
  const auto missing =
      RunCellcal("import-poses --dataset=" + tmp.path() +
                 " --pattern=pose_{snapshot}.txt --joint_states=joints/state_{snapshot}.yaml");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no joint-state file for snapshot 3"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace cellcal
