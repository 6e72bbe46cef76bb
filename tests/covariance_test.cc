// The covariance against ceres::Covariance (SPARSE_QR over the whole Jacobian, no Schur elimination) on small
// scenarios, to 1e-6 relative; the tangent conversion (rotation in radians); propagation against a direct
// linearisation; and the degenerate cases reported as unobservable with the right parameters named.
#include "solver/covariance.h"

#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <gtest/gtest.h>

#include "kept_covariance.h"
#include "problems/simulation/simulator.h"
#include "solver/initialize.h"
#include "solver/normal_equations.h"
#include "solver/problem_builder.h"
#include "test_util.h"

namespace cellcal {
namespace {

SolveOptions Quiet() {
  SolveOptions o;
  o.threads = 1;
  return o;
}

class AgainstCeres : public ::testing::TestWithParam<std::string> {};

TEST_P(AgainstCeres, StaticAndPerSnapshotBlocksAgreeWithCeresCovariance) {
  SimulationOverrides ov;
  ov.snapshots = 12;
  const Simulation sim = Simulate(GetParam(), 2, ov);
  const Dataset& d = sim.dataset;
  const SolveOptions sopt = Quiet();
  const SolveResult r = SolveBundleAdjustment(d, sopt);
  ASSERT_TRUE(r.usable);
  CovarianceOptions copt;
  copt.noise_known = true;
  const CovarianceReport rep = ComputeCovariance(r, copt);
  ASSERT_TRUE(rep.observable) << (rep.unobservable.empty() ? "" : rep.unobservable[0]);

  // The same problem, through ceres::Covariance.
  const CellProblem& cp = *r.problem;
  ParameterTable values = RegisterUnknowns(cp, sopt, r.poses, r.intrinsics);
  BuiltProblem bp = BuildProblem(cp, sopt, r.noise, &values, r.dropped);
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  std::vector<FrameId> frames;
  for (int i = 0; i < cp.num_frames(); ++i) {
    if (!bp.FrameInProblem(FrameId(i))) continue;
    pairs.emplace_back(values.pose(FrameId(i)), values.pose(FrameId(i)));
    frames.push_back(FrameId(i));
  }
  ASSERT_TRUE(cov.Compute(pairs, bp.problem.get()));
  Eigen::Matrix<double, 6, 1> t6;
  t6 << 2, 2, 2, 1, 1, 1;  // Ceres' quaternion tangent is half the rotation vector
  int compared = 0;
  for (FrameId f : frames) {
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> c;
    const double* b = values.pose(f);
    ASSERT_TRUE(cov.GetCovarianceBlockInTangentSpace(b, b, c.data()));
    const Matrix6d expected = t6.asDiagonal() * Matrix6d(c) * t6.asDiagonal();
    const BlockCovariance* got = rep.Find(f);
    ASSERT_NE(got, nullptr) << cp.frame(f).name;
    EXPECT_LT((got->covariance - expected).norm(), 1e-6 * expected.norm()) << cp.frame(f).name;
    ++compared;
  }
  EXPECT_GT(compared, 10);
}

INSTANTIATE_TEST_SUITE_P(Scenarios,
                         AgainstCeres,
                         ::testing::Values("eye_in_hand", "eye_to_hand", "paper_cell", "multi_camera"));

// The Helmert matrix against its definition, H_kl = sum over rows i of group k and j of group l of R_ij^2
// with R = I - J (J^T J)^-1 J^T from the dense Jacobian: static rows, rows of one snapshot in different
// groups, per-snapshot flanges (paper_cell) and boards (eye_to_hand, multi_camera).
// `hold_static`: every static block held, so that only per-snapshot columns are left.
void ExpectHelmertMatrixMatchesDefinition(const char* scenario, bool hold_static) {
  SimulationOverrides ov;
  ov.snapshots = 8;
  const Simulation sim = Simulate(scenario, 3, ov);
  const SolveOptions sopt = Quiet();
  const SolveResult r = SolveBundleAdjustment(sim.dataset, sopt);
  ASSERT_TRUE(r.usable);
  const CellProblem& cp = *r.problem;
  ParameterTable values = RegisterUnknowns(cp, sopt, r.poses, r.intrinsics);
  if (hold_static)
    for (int i = 0; i < values.size(); ++i)
      if (values.block(i).snapshot < 0) values.SetConstant(i, true);
  BuiltProblem bp = BuildProblem(cp, sopt, r.noise, &values, r.dropped);
  const NormalEquations normal(cp, &bp, &values, 1e-9);
  ASSERT_TRUE(normal.observable());
  if (hold_static)
    ASSERT_EQ(normal.static_columns(), 0);
  else
    ASSERT_GT(normal.static_columns(), 0);
  ASSERT_LT(normal.static_columns(), normal.jacobian().num_cols) << "some per-snapshot columns";
  const ceres::CRSMatrix& crs = normal.jacobian();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int i = 0; i < crs.num_rows; ++i)
    for (int k = crs.rows[i]; k < crs.rows[i + 1]; ++k) J(i, crs.cols[k]) = crs.values[k];
  const Eigen::MatrixXd R =
      Eigen::MatrixXd::Identity(J.rows(), J.rows()) - J * (J.transpose() * J).ldlt().solve(J.transpose());
  // Rows by index modulo 3 in three groups, every seventh row in none, and a fourth group left empty.
  constexpr int kGroups = 4;
  std::vector<int> group(crs.num_rows);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(crs.num_rows, kGroups);
  for (int i = 0; i < crs.num_rows; ++i) {
    group[i] = i % 7 == 6 ? -1 : i % 3;
    if (group[i] >= 0) G(i, group[i]) = 1.0;
  }
  const auto got = normal.HelmertMatrix(group, kGroups, 100000);
  ASSERT_TRUE(got.has_value());
  const Eigen::MatrixXd expected = G.transpose() * R.cwiseAbs2() * G;
  EXPECT_GT(expected(0, 0), 1.0);
  EXPECT_GT(std::abs(expected(0, 1)), 1e-6);  // rows of different groups do trade
  EXPECT_LT((*got - expected).norm(), 1e-8 * expected.norm()) << *got << "\n\n" << expected;
  EXPECT_FALSE(normal.HelmertMatrix(group, kGroups, crs.num_cols - 1).has_value());
}

class HelmertMatrix : public ::testing::TestWithParam<const char*> {};

TEST_P(HelmertMatrix, MatchesItsDefinition) { ExpectHelmertMatrixMatchesDefinition(GetParam(), false); }

// Every static block held (a fixed camera looking at free boards): the static part is empty.
TEST_P(HelmertMatrix, MatchesItsDefinitionWithoutStaticColumns) {
  ExpectHelmertMatrixMatchesDefinition(GetParam(), true);
}

INSTANTIATE_TEST_SUITE_P(Scenarios,
                         HelmertMatrix,
                         ::testing::Values("paper_cell", "eye_to_hand", "multi_camera", "eye_in_hand"));

TEST(Covariance, VarianceFactorScalesByS0Squared) {
  const Simulation sim = Simulate("eye_in_hand", 3, {});
  const SolveResult r = SolveBundleAdjustment(sim.dataset, Quiet());
  CovarianceOptions known;
  known.noise_known = true;
  const auto a = ComputeCovariance(r, known);
  const auto b = ComputeCovariance(r, CovarianceOptions());
  EXPECT_NEAR(b.variance_factor, r.sigma0 * r.sigma0, 1e-12);
  EXPECT_NEAR(b.Find("camera/arm")->covariance(3, 3) / a.Find("camera/arm")->covariance(3, 3),
              r.sigma0 * r.sigma0, 1e-9);
}

// The normal equations the solve built at its answer give the covariance built afresh from the result (the
// same Jacobian at the same values), every static and per-snapshot block; a robust solve keeps none (its
// observability check is not the covariance's problem).
TEST(Covariance, TheAnswersNormalEquationsGiveTheSameCovariance) {
  const Simulation sim = Simulate("paper_cell", 2, {});
  SolveResult r = SolveBundleAdjustment(sim.dataset, Quiet());
  test::ExpectKeptCovarianceIsFresh(&r, 1e-10);
  SolveOptions robust = Quiet();
  robust.loss = SolveOptions::Loss::kHuber;
  EXPECT_EQ(SolveBundleAdjustment(sim.dataset, robust).normal_equations, nullptr);
}

// Sigmas of a hand-eye's rotation (first) and translation along its principal axes, smallest first, and the
// axes (columns), in the flange frame.
struct Principal {
  Eigen::Vector3d sigma[2];
  Eigen::Matrix3d axes[2];
};
Principal HandEyePrincipal(const std::string& scenario) {
  const SolveResult r = SolveBundleAdjustment(Simulate(scenario, 1, {}).dataset, Quiet());
  const CovarianceReport rep = ComputeCovariance(r, CovarianceOptions());
  EXPECT_TRUE(rep.observable) << scenario;
  const BlockCovariance* he = rep.Find("camera/arm");
  EXPECT_NE(he, nullptr) << scenario;
  Principal p;
  for (int b = 0; b < 2; ++b) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(he->covariance.block<3, 3>(3 * b, 3 * b));
    p.sigma[b] = es.eigenvalues().cwiseSqrt();
    p.axes[b] = es.eigenvectors();
  }
  return p;
}

// eye_in_hand_planar (the flange tilted about axes within 3 deg of one plane, its x-y plane, never rolled
// about its z): the hand-eye translation is weak in that plane, more than twice as uncertain as along its
// normal, where eye_in_hand (rolled by up to 90 deg) keeps it within 2 times; in both the weakest rotation is
// the roll about the flange z (the optical axis), which trades with the board's yaw. Seed 1: planar 0.18,
// 0.22 mm in the plane against 0.077 mm along z (ratio 2.4); eye_in_hand 0.107, 0.120 against 0.071 mm (1.5).
TEST(Covariance, PlanarRotationsLeaveTheHandEyeTranslationWeakInTheirPlane) {
  const Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  const double within = std::cos(DegToRad(15));
  const Principal planar = HandEyePrincipal("eye_in_hand_planar");
  EXPECT_GT(std::abs(planar.axes[1].col(0).dot(normal)), within) << "smallest translation sigma not along z";
  EXPECT_GT(planar.sigma[1](1) / planar.sigma[1](0), 2.0);
  EXPECT_GT(std::abs(planar.axes[0].col(2).dot(normal)), within) << "largest rotation sigma not about z";
  EXPECT_GT(planar.sigma[0](2) / planar.sigma[0](1), 2.0);
  const Principal rolled = HandEyePrincipal("eye_in_hand");
  EXPECT_LT(rolled.sigma[1](1) / rolled.sigma[1](0), 2.0);
  EXPECT_GT(planar.sigma[1](2), 1.5 * rolled.sigma[1](2))
      << "the planar set's in-plane translation is weaker";
}

TEST(Propagation, ObjectPointMatchesDirectLinearisation) {
  const Simulation sim = Simulate("paper_cell", 3, {});
  const SolveResult r = SolveBundleAdjustment(sim.dataset, Quiet());
  const auto rep = ComputeCovariance(r, CovarianceOptions());
  ASSERT_TRUE(rep.observable);
  const Eigen::Vector3d weld(0.1, -0.05, 0.2);
  const auto points = PropagateToPoints(*r.problem, r.poses, rep, {weld});
  const PointUncertainty* p = nullptr;
  for (const auto& q : points)
    if (q.name == "object/box@session_0:point 0") p = &q;
  ASSERT_NE(p, nullptr);
  // Direct: sample the object pose from its covariance and push the point through.
  const BlockCovariance* obj = rep.Find("object/box@session_0");
  const Pose w = r.frames.Find("object/box@session_0")->parent_from_frame;
  Eigen::Matrix<double, 3, 6> j;
  for (int k = 0; k < 6; ++k) {
    Vector6d e = Vector6d::Zero();
    const double h = 1e-7;
    e[k] = h;
    const Pose plus(QuaternionFromRotationVector(e.head<3>()) * w.rotation, w.translation + e.tail<3>());
    e[k] = -h;
    const Pose minus(QuaternionFromRotationVector(e.head<3>()) * w.rotation, w.translation + e.tail<3>());
    j.col(k) = (plus * weld - minus * weld) / (2 * h);
  }
  const Eigen::Matrix3d direct = j * obj->covariance * j.transpose();
  EXPECT_LT((p->covariance - direct).norm(), 1e-6 * direct.norm());
  EXPECT_LT((p->position_m - w * weld).norm(), 1e-12);
  // Sub-millimetre, and the 95 % ellipsoid is 2.8 sigma of its principal axes.
  EXPECT_LT(p->sigma_mm().maxCoeff(), 1.0);
  const Eigen::Vector3d axes = p->ellipsoid95_semi_axes_mm();
  EXPECT_GE(axes[0], axes[1]);
  EXPECT_NEAR(
      axes[0],
      std::sqrt(7.814727903251178) *
          std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(p->covariance).eigenvalues().maxCoeff()) *
          1e3,
      1e-6);
}

// ----- degenerate cases -----

std::string Unobservable(const Dataset& d) {
  SolveResult r;
  try {
    r = SolveBundleAdjustment(d, Quiet());
  } catch (const std::exception& e) {
    return std::string("solve refused: ") + e.what();
  }
  const auto rep = ComputeCovariance(r, CovarianceOptions());
  std::string all;
  for (const auto& u : rep.unobservable) all += u + "\n";
  return all;
}

// The analysis in words, at the true values of a degenerate cell (the solve refuses it before, see
// guards_test).
std::string UnobservableAtTruth(const std::string& motion) {
  FrameSet truth;
  const auto problem = CellProblem::Make(test::EyeInHandWithMotions(motion, 0.0, &truth));
  const auto rep = CovarianceAtPoses(*problem, problem->PosesFrom(truth), Quiet(), nullptr);
  std::string all;
  for (const auto& u : rep.unobservable) all += u + "\n";
  return all;
}

TEST(Observability, HandEyeFromPureTranslations) {
  const std::string why = UnobservableAtTruth("translation");
  EXPECT_NE(why.find("camera/arm: translation"), std::string::npos) << why;
  EXPECT_NE(why.find("only translated"), std::string::npos) << why;
  EXPECT_EQ(why.find("flange@"), std::string::npos) << why;
}

TEST(Observability, HandEyeFromRotationsAboutOneAxis) {
  const std::string why = UnobservableAtTruth("one_axis");
  EXPECT_NE(why.find("camera/arm: translation"), std::string::npos) << why;
  EXPECT_NE(why.find("about one axis"), std::string::npos) << why;
  EXPECT_EQ(why.find("flange@"), std::string::npos) << why;
}

TEST(Observability, WellPosedProblemHasNoUnobservableDirection) {
  const std::string why = Unobservable(Simulate("eye_in_hand", 5, {}).dataset);
  EXPECT_TRUE(why.empty()) << why;
}

}  // namespace
}  // namespace cellcal
