// The dataset format: every scenario writes, reads back and compares equal (structure exactly, numbers to
// 1e-12); truth.yaml round-trips; every rotation convention and unit a file may declare reads to the same
// pose; the writer never half-writes nor replaces a directory that is not a dataset.
#include "io/dataset_io.h"

#include <gtest/gtest.h>

#include "io/yaml_field.h"
#include "problems/errors.h"
#include "problems/simulation/simulator.h"
#include "test_util.h"

namespace cellcal {
namespace {

using test::ExpectPoseNear;
using test::TempDir;

void ExpectSameDataset(const Dataset& a, const Dataset& b) {
  const Cell &ca = a.cell, &cb = b.cell;
  EXPECT_EQ(ca.sessions, cb.sessions);
  EXPECT_EQ(ca.objects, cb.objects);
  EXPECT_EQ(ca.boards, cb.boards);
  ASSERT_EQ(ca.cameras.size(), cb.cameras.size());
  for (size_t i = 0; i < ca.cameras.size(); ++i) {
    const Camera &x = ca.cameras[i], &y = cb.cameras[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.mount, y.mount);
    EXPECT_TRUE(x.intrinsics == y.intrinsics) << x.name;
    EXPECT_EQ(x.pixel_noise_px, y.pixel_noise_px);
    EXPECT_EQ(x.fixed, y.fixed);
    ASSERT_EQ(x.mount_from_camera.has_value(), y.mount_from_camera.has_value());
    if (x.mount_from_camera) ExpectPoseNear(*x.mount_from_camera, *y.mount_from_camera, 1e-12, x.name);
  }
  ASSERT_EQ(ca.targets.size(), cb.targets.size());
  for (size_t i = 0; i < ca.targets.size(); ++i) {
    const Target &x = ca.targets[i], &y = cb.targets[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.mount, y.mount);
    EXPECT_EQ(x.geometry.kind, y.geometry.kind);
    EXPECT_EQ(x.geometry.dictionary, y.geometry.dictionary);
    EXPECT_EQ(x.geometry.marker_id, y.geometry.marker_id);
    EXPECT_EQ(x.geometry.cols, y.geometry.cols);
    EXPECT_EQ(x.geometry.rows, y.geometry.rows);
    EXPECT_DOUBLE_EQ(x.geometry.marker_side_m, y.geometry.marker_side_m);
    EXPECT_DOUBLE_EQ(x.geometry.square_m, y.geometry.square_m);
    EXPECT_DOUBLE_EQ(x.geometry.separation_m, y.geometry.separation_m);
    const auto px = x.geometry.Points(), py = y.geometry.Points();
    ASSERT_EQ(px.size(), py.size());
    for (size_t k = 0; k < px.size(); ++k) {
      EXPECT_EQ(px[k].id, py[k].id);
      EXPECT_LT((px[k].position_m - py[k].position_m).norm(), 1e-12);
    }
    EXPECT_EQ(x.prior, y.prior);
    EXPECT_NEAR(x.prior_sigma_translation_m, y.prior_sigma_translation_m, 1e-15);
    EXPECT_NEAR(x.prior_sigma_rotation_rad, y.prior_sigma_rotation_rad, 1e-15);
    ASSERT_EQ(x.mount_from_target.has_value(), y.mount_from_target.has_value());
    if (x.mount_from_target) ExpectPoseNear(*x.mount_from_target, *y.mount_from_target, 1e-12, x.name);
  }
  EXPECT_EQ(ca.robot.present, cb.robot.present);
  EXPECT_NEAR(ca.robot.noise_translation_m, cb.robot.noise_translation_m, 1e-15);
  EXPECT_NEAR(ca.robot.noise_rotation_rad, cb.robot.noise_rotation_rad, 1e-15);
  EXPECT_EQ(ca.robot.pose_length_unit, cb.robot.pose_length_unit);
  EXPECT_EQ(ca.robot.pose_rotation.type, cb.robot.pose_rotation.type);
  ASSERT_EQ(a.snapshots.size(), b.snapshots.size());
  for (size_t i = 0; i < a.snapshots.size(); ++i) {
    EXPECT_EQ(a.snapshots[i].id, b.snapshots[i].id);
    EXPECT_EQ(a.snapshots[i].session, b.snapshots[i].session);
    ASSERT_EQ(a.snapshots[i].measured_world_from_flange.has_value(),
              b.snapshots[i].measured_world_from_flange.has_value());
    if (a.snapshots[i].measured_world_from_flange)
      ExpectPoseNear(*a.snapshots[i].measured_world_from_flange, *b.snapshots[i].measured_world_from_flange,
                     1e-12, "snapshot");
  }
  ASSERT_EQ(a.observations.size(), b.observations.size());
  for (size_t i = 0; i < a.observations.size(); ++i) {
    const Observation &x = a.observations[i], &y = b.observations[i];
    ASSERT_TRUE(x.snapshot == y.snapshot && x.camera == y.camera && x.target == y.target &&
                x.point == y.point && x.u_px == y.u_px && x.v_px == y.v_px)
        << "observation " << i;
  }
}

class RoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(RoundTrip, EveryScenarioWritesReadsBackAndComparesEqual) {
  SimulationOverrides ov;
  ov.outliers = 0.05;  // swapped ids and wrong pixels must survive the trip too
  const Simulation sim = Simulate(GetParam(), 21, ov);
  TempDir tmp;
  const std::string dir = tmp / "ds";
  WriteDataset(dir, sim.dataset, &sim.truth);
  const Dataset back = ReadDataset(dir);
  ExpectSameDataset(sim.dataset, back);
  const Truth truth = ReadTruth(dir + "/truth.yaml");
  ASSERT_EQ(truth.frames.frames.size(), sim.truth.frames.frames.size());
  for (size_t i = 0; i < truth.frames.frames.size(); ++i) {
    const Frame &x = truth.frames.frames[i], &y = sim.truth.frames.frames[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.parent, y.parent);
    ExpectPoseNear(x.parent_from_frame, y.parent_from_frame, 1e-15, x.name);
  }
  ASSERT_EQ(truth.outliers.size(), sim.truth.outliers.size());
  for (size_t i = 0; i < truth.outliers.size(); ++i) {
    EXPECT_EQ(truth.outliers[i].snapshot_id, sim.truth.outliers[i].snapshot_id);
    EXPECT_EQ(truth.outliers[i].target, sim.truth.outliers[i].target);
    EXPECT_EQ(truth.outliers[i].kind, sim.truth.outliers[i].kind);
  }
  EXPECT_EQ(truth.pixel_noise_px, sim.truth.pixel_noise_px);
  EXPECT_EQ(truth.provenance, sim.truth.provenance);
  // Writing what was read gives the same bytes: the format is stable.
  EXPECT_EQ(ObservationsCsvText(back), ObservationsCsvText(sim.dataset));
  EXPECT_EQ(CellYamlText(back), CellYamlText(sim.dataset));
}

INSTANTIATE_TEST_SUITE_P(Scenarios,
                         RoundTrip,
                         ::testing::Values("paper_cell",
                                           "eye_in_hand",
                                           "eye_to_hand",
                                           "multi_camera",
                                           "multi_object",
                                           "large_cell"));

TEST(RoundTrip, IntrinsicsSigma) {
  Simulation sim = Simulate("eye_in_hand", 3, {});
  sim.dataset.cell.cameras[0].intrinsics_sigma =
      Camera::IntrinsicsSigma{2.5, 4.0, {0.01, 0.02, 0.001, 0.001, 0.005}};
  TempDir tmp;
  WriteDataset(tmp / "ds", sim.dataset, nullptr);
  const Dataset back = ReadDataset(tmp / "ds");
  ASSERT_TRUE(back.cell.cameras[0].intrinsics_sigma.has_value());
  EXPECT_EQ(back.cell.cameras[0].intrinsics_sigma->focal_px, 2.5);
  EXPECT_EQ(back.cell.cameras[0].intrinsics_sigma->center_px, 4.0);
  EXPECT_EQ(back.cell.cameras[0].intrinsics_sigma->distortion,
            sim.dataset.cell.cameras[0].intrinsics_sigma->distortion);
  // One sigma per distortion coefficient, no fewer.
  std::string text = test::ReadFile(tmp / "ds/cell.yaml");
  text.replace(text.find("distortion: [0.01, 0.02, 0.001, 0.001, 0.005]"), 45, "distortion: [0.01, 0.02]");
  test::WriteFile(tmp / "ds/cell.yaml", text);
  try {
    ReadDataset(tmp / "ds");
    FAIL() << "two sigmas for five coefficients accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cameras[0].intrinsics_sigma.distortion"), std::string::npos)
        << e.what();
  }
}

TEST(RoundTrip, RobotPosesInEveryDeclaredConvention) {
  Simulation sim = Simulate("eye_to_hand", 3, {});
  const std::vector<RotationConvention> conventions = {
      {RotationType::kQuaternionXyzw, "", EulerFrame::kIntrinsic},
      {RotationType::kRotationVectorDeg, "", EulerFrame::kIntrinsic},
      {RotationType::kEulerDeg, "XYZ", EulerFrame::kExtrinsic},
      {RotationType::kEulerRad, "ZYZ", EulerFrame::kIntrinsic},
      {RotationType::kEulerDeg, "YXZ", EulerFrame::kIntrinsic},
      {RotationType::kEulerDeg, "XZX", EulerFrame::kExtrinsic}};
  for (const RotationConvention& c : conventions) {
    for (LengthUnit unit : {LengthUnit::kMetre, LengthUnit::kMillimetre}) {
      sim.dataset.cell.robot.pose_rotation = c;
      sim.dataset.cell.robot.pose_length_unit = unit;
      TempDir tmp;
      WriteDataset(tmp / "ds", sim.dataset, nullptr);
      const Dataset back = ReadDataset(tmp / "ds");
      EXPECT_EQ(back.cell.robot.pose_rotation.euler_sequence, c.euler_sequence);
      for (size_t i = 0; i < back.snapshots.size(); ++i)
        ExpectPoseNear(*back.snapshots[i].measured_world_from_flange,
                       *sim.dataset.snapshots[i].measured_world_from_flange, 1e-12,
                       std::string(RotationTypeName(c.type)) + " " + c.euler_sequence);
    }
  }
}

// A minimal valid dataset whose one target offset is written as `pose_yaml`.
std::string CellWithOffset(const std::string& pose_yaml) {
  return "format: 1\n"
         "objects: [part]\n"
         "cameras:\n"
         "  - {name: cam, mount: world, pixel_noise_px: 0.5,\n"
         "     intrinsics: {width_px: 640, height_px: 480, fx_px: 500, fy_px: 500, cx_px: 320, cy_px: 240}}\n"
         "targets:\n"
         "  - {name: m, kind: marker, dictionary: DICT_4X4_50, id: 3, side_mm: 40, mount: object/part,\n"
         "     offset: " +
         pose_yaml + ", offset_prior: fixed}\n";
}

TEST(PoseConventions, EveryDeclaredConventionReadsToTheSamePose) {
  // The pose: translation (0.1, -0.2, 0.3) m; rotation R = Rz(30 deg) Ry(-20 deg) Rx(10 deg).
  const Eigen::Quaterniond q =
      QuaternionFromEuler("ZYX", EulerFrame::kIntrinsic, {DegToRad(30), DegToRad(-20), DegToRad(10)});
  const Pose expected(q, Eigen::Vector3d(0.1, -0.2, 0.3));
  const Eigen::Vector3d rv = RotationVectorFromQuaternion(q);
  const Eigen::Matrix3d r = q.toRotationMatrix();
  auto v3 = [](const Eigen::Vector3d& v) {
    std::ostringstream o;
    o.precision(17);
    o << "[" << v[0] << ", " << v[1] << ", " << v[2] << "]";
    return o.str();
  };
  std::ostringstream quat_wxyz, quat_xyzw, mat;
  quat_wxyz.precision(17), quat_xyzw.precision(17), mat.precision(17);
  quat_wxyz << "[" << q.w() << ", " << q.x() << ", " << q.y() << ", " << q.z() << "]";
  quat_xyzw << "[" << q.x() << ", " << q.y() << ", " << q.z() << ", " << q.w() << "]";
  mat << "[" << r(0, 0) << ", " << r(0, 1) << ", " << r(0, 2) << ", " << r(1, 0) << ", " << r(1, 1) << ", "
      << r(1, 2) << ", " << r(2, 0) << ", " << r(2, 1) << ", " << r(2, 2) << "]";
  const std::vector<std::string> forms = {
      "{translation_m: [0.1, -0.2, 0.3], quaternion_wxyz: " + quat_wxyz.str() + "}",
      "{translation_mm: [100, -200, 300], quaternion_xyzw: " + quat_xyzw.str() + "}",
      "{translation_m: [0.1, -0.2, 0.3], rotation_vector_rad: " + v3(rv) + "}",
      "{translation_m: [0.1, -0.2, 0.3], rotation_vector_deg: " + v3(rv * 180 / kPi) + "}",
      // KUKA A, B, C
      "{translation_mm: [100, -200, 300], euler_deg: [30, -20, 10], euler_sequence: ZYX, euler_frame: "
      "intrinsic}",
      // the same rotation about fixed axes X, then Y, then Z
      "{translation_mm: [100, -200, 300], euler_deg: [10, -20, 30], euler_sequence: XYZ, euler_frame: "
      "extrinsic}",
      "{translation_m: [0.1, -0.2, 0.3], euler_rad: " +
          v3(Eigen::Vector3d(DegToRad(30), DegToRad(-20), DegToRad(10))) +
          ", euler_sequence: ZYX, euler_frame: intrinsic}",
      "{translation_m: [0.1, -0.2, 0.3], matrix: " + mat.str() + "}",
  };
  for (const std::string& form : forms) {
    TempDir tmp;
    test::WriteFile(tmp / "cell.yaml", CellWithOffset(form));
    test::WriteFile(tmp / "snapshots.csv", "snapshot,session\n0,default\n");
    test::WriteFile(tmp / "observations.csv",
                    "snapshot,camera,target,point,u_px,v_px\n0,cam,m,2,100.5,200.25\n");
    const Dataset d = ReadDataset(tmp.path());
    ASSERT_EQ(d.cell.targets.size(), 1u);
    ExpectPoseNear(*d.cell.targets[0].mount_from_target, expected, 1e-12, form);
    EXPECT_DOUBLE_EQ(d.cell.targets[0].geometry.marker_side_m, 0.04);
    EXPECT_EQ(d.observations[0].point, 2);
  }
}

TEST(RobotPoses, ControllerConventionsReadAsDeclared) {
  // One flange pose, written the way three controllers report it.
  const Eigen::Quaterniond q =
      QuaternionFromEuler("ZYX", EulerFrame::kIntrinsic, {DegToRad(-45), DegToRad(60), DegToRad(170)});
  const Pose expected(q, Eigen::Vector3d(0.5, 0.25, 0.75));
  const Eigen::Vector3d rv = RotationVectorFromQuaternion(q);
  struct Form {
    std::string poses_yaml, header, row;
  };
  std::ostringstream abb, ur;
  abb.precision(17), ur.precision(17);
  abb << "0,default,500,250,750," << q.w() << "," << q.x() << "," << q.y() << "," << q.z();
  ur << "0,default,0.5,0.25,0.75," << rv[0] << "," << rv[1] << "," << rv[2];
  const std::vector<Form> forms = {
      {"{length_unit: mm, rotation: quaternion_wxyz}", "snapshot,session,tx,ty,tz,r1,r2,r3,r4",
       abb.str()},  // ABB
      {"{length_unit: mm, rotation: euler_deg, euler_sequence: ZYX, euler_frame: intrinsic}",
       "snapshot,session,tx,ty,tz,r1,r2,r3", "0,default,500,250,750,-45,60,170"},  // KUKA
      {"{length_unit: m, rotation: rotation_vector_rad}", "snapshot,session,tx,ty,tz,r1,r2,r3",
       ur.str()},  // UR
  };
  for (const Form& f : forms) {
    TempDir tmp;
    test::WriteFile(
        tmp / "cell.yaml",
        "format: 1\nrobot:\n  noise: {translation_mm: 0.1, rotation_deg: 0.01}\n  poses: " + f.poses_yaml +
            "\ncameras:\n  - {name: arm, mount: flange, pixel_noise_px: 0.3,\n"
            "     intrinsics: {width_px: 640, height_px: 480, fx_px: 500, fy_px: 500, cx_px: 320, cy_px: "
            "240}}\n"
            "targets:\n  - {name: board, kind: chessboard, cols: 9, rows: 6, square_mm: 25, mount: world}\n");
    test::WriteFile(tmp / "snapshots.csv", f.header + "\n" + f.row + "\n");
    test::WriteFile(tmp / "observations.csv",
                    "snapshot,camera,target,point,u_px,v_px\n0,arm,board,53,10,20\n");
    const Dataset d = ReadDataset(tmp.path());
    ExpectPoseNear(*d.snapshots[0].measured_world_from_flange, expected, 1e-12, f.poses_yaml);
  }
}

TEST(Writer, RefusesToReplaceADirectoryThatIsNotADataset) {
  const Simulation sim = Simulate("eye_in_hand", 1, {});
  TempDir tmp;
  const std::string dir = tmp / "precious";
  std::filesystem::create_directories(dir);
  test::WriteFile(dir + "/notes.txt", "keep me");
  EXPECT_THROW(WriteDataset(dir, sim.dataset, &sim.truth), InputError);
  EXPECT_EQ(test::ReadFile(dir + "/notes.txt"), "keep me");
  EXPECT_FALSE(std::filesystem::exists(dir + "/cell.yaml"));
  // Nor a dataset folder someone added their own files to.
  const std::string own = tmp / "own";
  WriteDataset(own, sim.dataset, &sim.truth);
  test::WriteFile(own + "/camera.yml", "mine");
  EXPECT_THROW(WriteDataset(own, sim.dataset, &sim.truth), InputError);
  EXPECT_EQ(test::ReadFile(own + "/camera.yml"), "mine");
  // A previous dataset is replaced whole, and no partial directory is left behind.
  const std::string ds = tmp / "ds";
  WriteDataset(ds, sim.dataset, &sim.truth);
  WriteDataset(ds, Simulate("eye_in_hand", 2, {}).dataset, nullptr);
  EXPECT_FALSE(std::filesystem::exists(ds + "/truth.yaml"));
  for (const auto& e : std::filesystem::directory_iterator(tmp.path()))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace cellcal
