// A residual family added from outside the engine, with an unknown of a kind of its own: a tape measure whose
// scale is unknown reads the distances between corners of the paper cell's box markers. The family (in this
// file only) registers its scale, its noise group and its residuals; the normal solve estimates the scale
// with the rest, learns the tape's noise, and the covariance reports the scale's sigma, which must be honest
// over replicas against the simulated truth.
#include "solver/residual_family.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "io/result_io.h"
#include "problems/pose_block.h"
#include "problems/random.h"
#include "problems/simulation/simulator.h"
#include "solver/bundle_adjustment.h"
#include "solver/covariance.h"

namespace cellcal {
namespace {

const ParameterKind kTapeScaleKind = "tape_scale";
const char kTapeGroup[] = "tape readings";
constexpr double kDeclaredTapeSigmaM = 0.2e-3;

// One reading: the distance between point `point_a` of target `a` and point `point_b` of target `b` (both on
// the same object), in the tape's units; true distance = scale * reading.
struct TapeReading {
  int a = 0, point_a = 0, b = 0, point_b = 0;
  double reading_m = 0;
};

// r = (scale * reading - |object_from_a * p_a - object_from_b * p_b|) / sigma.
struct TapeResidual {
  template <typename T>
  bool operator()(const T* object_from_a, const T* object_from_b, const T* scale, T* r) const {
    const T pa[3] = {T(point_a.x()), T(point_a.y()), T(point_a.z())};
    const T pb[3] = {T(point_b.x()), T(point_b.y()), T(point_b.z())};
    T qa[3], qb[3];
    TransformPoint(object_from_a, pa, qa);
    TransformPoint(object_from_b, pb, qb);
    const T d = sqrt((qa[0] - qb[0]) * (qa[0] - qb[0]) + (qa[1] - qb[1]) * (qa[1] - qb[1]) +
                     (qa[2] - qb[2]) * (qa[2] - qb[2]));
    r[0] = (scale[0] * T(reading_m) - d) / T(sigma_m);
    return true;
  }
  Eigen::Vector3d point_a, point_b;
  double reading_m = 0, sigma_m = 0;
};

class TapeFamily : public ResidualFamily {
 public:
  explicit TapeFamily(std::vector<TapeReading> readings) : readings_(std::move(readings)) {}
  const char* name() const override { return "tape"; }

  void RegisterUnknowns(const CellProblem&,
                        const SolveOptions&,
                        const std::vector<CameraIntrinsics>&,
                        ParameterTable* table) const override {
    ParameterBlock b;
    b.kind = kTapeScaleKind;
    b.owner = 0;
    b.label = "tape/scale";
    b.ambient = 1;
    b.row_names = {"scale"};
    table->Add(std::move(b), {1.0});
  }

  void RegisterNoiseGroups(const CellProblem&, const SolveOptions&, NoiseGroups* groups) const override {
    groups->Add(FactorGroup(kTapeGroup, "mm", kDeclaredTapeSigmaM * 1e3));
  }

  void AddResiduals(BuildContext* ctx) const override {
    const int group = *ctx->groups().Find(kTapeGroup);
    const double variance = kDeclaredTapeSigmaM * kDeclaredTapeSigmaM * ctx->noise.Factor(kTapeGroup);
    const int scale = *ctx->values.Find(kTapeScaleKind, 0);
    for (const TapeReading& t : readings_) {
      const auto a = ctx->problem.TargetFrame(t.a), b = ctx->problem.TargetFrame(t.b);
      if (!a || !b) continue;
      auto* cost = new ceres::AutoDiffCostFunction<TapeResidual, 1, kPoseBlockSize, kPoseBlockSize, 1>(
          new TapeResidual{Point(ctx->problem, t.a, t.point_a), Point(ctx->problem, t.b, t.point_b),
                           t.reading_m, std::sqrt(variance)});
      ctx->AddResidualBlock(cost, nullptr, {ctx->values.PoseIndex(*a), ctx->values.PoseIndex(*b), scale},
                            BlockRows::Uniform(1, group, 1.0));
    }
  }

 private:
  static Eigen::Vector3d Point(const CellProblem& cp, int target, int id) {
    for (const TargetPoint& p : cp.TargetPoints(target))
      if (p.id == id) return p.position_m;
    ADD_FAILURE() << "no point " << id;
    return Eigen::Vector3d::Zero();
  }
  std::vector<TapeReading> readings_;
};

// Readings between opposite corners (0 and 2, 1 and 3, ...) of every pair of the box's markers, by a tape of
// scale `scale` with `sigma_m` of reading noise.
std::vector<TapeReading> ReadTape(const Simulation& sim, double scale, double sigma_m, Rng* rng) {
  const Cell& cell = sim.dataset.cell;
  std::vector<int> markers;
  for (size_t t = 0; t < cell.targets.size(); ++t)
    if (cell.targets[t].mount.kind == MountKind::kObject) markers.push_back(static_cast<int>(t));
  auto world = [&](int t, int id) {
    const Pose object_from_target =
        sim.truth.frames.Find(TargetFrameName(cell.targets[t].name))->parent_from_frame;
    for (const TargetPoint& p : cell.targets[t].geometry.Points())
      if (p.id == id) return Eigen::Vector3d(object_from_target * p.position_m);
    return Eigen::Vector3d(Eigen::Vector3d::Zero());
  };
  std::vector<TapeReading> out;
  for (size_t i = 0; i < markers.size(); ++i)
    for (size_t j = i + 1; j < markers.size(); ++j)
      for (const auto& [corner_a, corner_b] : {std::pair{0, 2}, {1, 3}, {2, 0}, {3, 1}}) {
        const double d = (world(markers[i], corner_a) - world(markers[j], corner_b)).norm();
        out.push_back({markers[i], corner_a, markers[j], corner_b, (d + sigma_m * rng->Normal()) / scale});
      }
  return out;
}

TEST(ResidualFamily, AFamilysOwnUnknownGetsItsEstimateCovarianceAndNoiseGroupThroughTheNormalSolve) {
  constexpr double kTrueScale = 1.003;
  constexpr double kTrueSigmaM = 2 * kDeclaredTapeSigmaM;  // the tape is twice as noisy as declared
  constexpr int kTrials = 20;
  double nees = 0, sigma_estimates = 0;
  int solved = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Simulation sim = Simulate("paper_cell", 100 + trial, {});
    Rng rng(500 + trial);
    SolveOptions options;
    options.threads = 1;
    options.families.push_back(std::make_shared<TapeFamily>(ReadTape(sim, kTrueScale, kTrueSigmaM, &rng)));
    const SolveResult r = SolveBundleAdjustment(sim.dataset, options);
    ASSERT_TRUE(r.usable) << r.termination;
    // The estimate, in the result's table of unknowns.
    const auto block = r.parameters.Find(kTapeScaleKind, 0);
    ASSERT_TRUE(block.has_value());
    const double scale = r.parameters.data(*block)[0];
    // Its covariance, by kind and owner.
    const CovarianceReport cov = ComputeCovariance(r, CovarianceOptions());
    ASSERT_TRUE(cov.observable);
    const ParameterCovariance* c = cov.Find(kTapeScaleKind, 0);
    ASSERT_NE(c, nullptr);
    ASSERT_EQ(c->covariance.rows(), 1);
    ASSERT_GT(c->covariance(0, 0), 0);
    nees += (scale - kTrueScale) * (scale - kTrueScale) / c->covariance(0, 0);
    // And in the result file, with its sigma.
    if (trial == 0) {
      ResultExtras extras;
      extras.covariance = &cov;
      const std::string text = ResultYamlText(r, "simulated", extras);
      EXPECT_NE(text.find("{label: \"tape/scale\", kind: \"tape_scale\", owner: 0, values: ["),
                std::string::npos);
      EXPECT_NE(text.find("rows: [scale], sigma: ["), std::string::npos);
    }
    // Its noise group, learned from its readings.
    bool found = false;
    for (const NoiseGroupEstimate& g : r.noise_estimates)
      if (g.name == kTapeGroup) {
        found = true;
        EXPECT_EQ(g.residuals, 60);
        EXPECT_TRUE(g.estimable);
        sigma_estimates += g.estimated;
      }
    EXPECT_TRUE(found) << "no noise group " << kTapeGroup;
    ++solved;
  }
  ASSERT_EQ(solved, kTrials);
  std::printf(
      "tape scale over %d replicas: mean NEES %.3f; tape noise learned %.3f mm (true %.3f, declared %.3f)\n",
      kTrials, nees / kTrials, sigma_estimates / kTrials, kTrueSigmaM * 1e3, kDeclaredTapeSigmaM * 1e3);
  // The scale's sigma is honest: its mean NEES over the replicas within the 99 % band of chi-square(20) / 20.
  EXPECT_GT(nees / kTrials, 0.37);
  EXPECT_LT(nees / kTrials, 2.0);
  // The tape's noise is learned, not taken as declared: the mean estimate near the true 0.4 mm.
  EXPECT_NEAR(sigma_estimates / kTrials, kTrueSigmaM * 1e3, 0.25 * kTrueSigmaM * 1e3);
}

// A tape read only a few times: its noise, learned from a handful of readings, is itself uncertain. The part
// of the covariance that the tape's rows give is widened by nu / (nu - 2) (covariance.h).
struct FewReadings {
  double scale = 0, variance = 0, narrow_variance = 0;
  LearnedNoiseWidening widening;
  bool widened = false;
};

FewReadings SolveWithFewReadings(int seed, int readings) {
  constexpr double kTrueSigmaM = 3 * kDeclaredTapeSigmaM;
  const Simulation sim = Simulate("paper_cell", seed, {});
  Rng rng(900 + seed);
  std::vector<TapeReading> tape = ReadTape(sim, 1.003, kTrueSigmaM, &rng);
  tape.resize(readings);
  SolveOptions options;
  options.threads = 1;
  options.families.push_back(std::make_shared<TapeFamily>(tape));
  const SolveResult r = SolveBundleAdjustment(sim.dataset, options);
  EXPECT_TRUE(r.usable) << r.termination;
  FewReadings out;
  out.scale = r.parameters.data(*r.parameters.Find(kTapeScaleKind, 0))[0];
  const CovarianceReport wide = ComputeCovariance(r, CovarianceOptions());
  CovarianceOptions narrow;
  narrow.learned_noise_uncertainty = false;
  out.variance = wide.Find(kTapeScaleKind, 0)->covariance(0, 0);
  out.narrow_variance = ComputeCovariance(r, narrow).Find(kTapeScaleKind, 0)->covariance(0, 0);
  for (const LearnedNoiseWidening& w : wide.learned_noise)
    if (w.group == kTapeGroup) out.widening = w, out.widened = true;
  return out;
}

TEST(LearnedNoise, AFewReadingsWidenTheirPartOfTheCovarianceByNuOverNuMinusTwo) {
  const FewReadings f = SolveWithFewReadings(7, 10);
  ASSERT_TRUE(f.widened) << "the tape's noise, three times the declared one, was not learned and used";
  EXPECT_GT(f.widening.dof, 2.0);
  EXPECT_LT(f.widening.dof, 10.0);  // no more than its readings less the scale
  EXPECT_NEAR(f.widening.factor, std::min(f.widening.dof / (f.widening.dof - 2), kMaxLearnedNoiseFactor),
              1e-9);
  // The scale's variance comes mostly from the tape's readings (the rest from the markers' separations seen
  // in the images): it grows by most of the factor, never by more.
  const double ratio = f.variance / f.narrow_variance;
  EXPECT_GT(ratio, 1 + 0.75 * (f.widening.factor - 1));
  EXPECT_LT(ratio, f.widening.factor * 1.001);
}

// Over replicas the widened sigma is honest where the narrow one is not (docs/uncertainty.md §1.2).
TEST(SlowLearnedNoise, TheWidenedSigmaOfAFewReadingsIsHonestOverReplicas) {
  constexpr int kTrials = 100;
  double nees = 0, narrow_nees = 0;
  int widened = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const FewReadings f = SolveWithFewReadings(300 + trial, 10);
    const double e2 = (f.scale - 1.003) * (f.scale - 1.003);
    nees += e2 / f.variance;
    narrow_nees += e2 / f.narrow_variance;
    widened += f.widened;
  }
  std::printf("tape of 10 readings over %d replicas (%d widened): mean NEES %.3f widened, %.3f narrow\n",
              kTrials, widened, nees / kTrials, narrow_nees / kTrials);
  // 99 % band of chi-square(100) / 100.
  EXPECT_GT(nees / kTrials, 0.70);
  EXPECT_LT(nees / kTrials, 1.36);
}

}  // namespace
}  // namespace cellcal
