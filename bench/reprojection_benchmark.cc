// Micro-benchmarks of one reprojection residual block (a view of 16 points, residuals and Jacobians), per
// variant: the solver's analytic ReprojectionCost against the automatic differentiation of the templated
// ReprojectionResidual, with and without a per-point loss. Run: build/bench/cellcal_microbench.
#include <benchmark/benchmark.h>
#include <ceres/loss_function.h>

#include <memory>
#include <random>
#include <vector>

#include "problems/pose_block.h"
#include "problems/reprojection_cost.h"
#include "problems/residuals.h"

namespace cellcal {
namespace {

constexpr int kPoints = 16;

struct View {
  std::vector<std::vector<double>> blocks;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<double> sigmas;
  CameraIntrinsics camera;
};

View MakeView(int camera_blocks, int target_blocks, bool intrinsics) {
  View v;
  v.camera.width_px = 1280, v.camera.height_px = 1024, v.camera.fx_px = 1100, v.camera.fy_px = 1100;
  v.camera.cx_px = 640, v.camera.cy_px = 512, v.camera.distortion = {-0.08, 0.03, 0, 0, 0};
  const Pose camera_from_target(QuaternionFromRotationVector({2.9, 0.1, -0.2}),
                                Eigen::Vector3d(0.01, 0.02, 0.6));
  const Pose mount(QuaternionFromRotationVector({0.3, -0.2, 0.1}), Eigen::Vector3d(0.4, 0.1, 0.9));
  std::vector<Pose> chain;
  if (camera_blocks == 2)
    chain.push_back(mount), chain.push_back(Pose::Identity());
  else
    chain.push_back(mount);
  const Pose world_from_target = mount * camera_from_target;
  if (target_blocks == 2)
    chain.push_back(mount), chain.push_back(mount.Inverse() * world_from_target);
  else
    chain.push_back(world_from_target);
  for (const Pose& p : chain) {
    const PoseBlock b = ToBlock(p);
    v.blocks.emplace_back(b.begin(), b.end());
  }
  if (intrinsics) {
    std::vector<double> in(kIntrinsicsBlockSize, 0.0);
    in[0] = in[1] = 1100, in[2] = 640, in[3] = 512, in[4] = -0.08, in[5] = 0.03;
    v.blocks.push_back(in);
  }
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  for (int k = 0; k < kPoints; ++k) {
    const double x = u(rng), y = u(rng);
    v.points.emplace_back(x, y, 0.0);
    Eigen::Vector2d q;
    Project(v.camera, camera_from_target * v.points.back(), &q);
    v.pixels.push_back(q + Eigen::Vector2d(0.3, -0.2));
    v.sigmas.push_back(0.5);
  }
  return v;
}

void Run(benchmark::State& state, const ceres::CostFunction& cost, const View& v) {
  std::vector<const double*> params;
  for (const auto& b : v.blocks) params.push_back(b.data());
  std::vector<double> residuals(cost.num_residuals());
  std::vector<std::vector<double>> storage;
  std::vector<double*> jacobians;
  for (const auto& b : v.blocks) storage.emplace_back(b.size() * cost.num_residuals());
  for (auto& s : storage) jacobians.push_back(s.data());
  for (auto _ : state) {
    cost.Evaluate(params.data(), residuals.data(), jacobians.data());
    benchmark::DoNotOptimize(residuals.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);  // corners
}

// Arguments: camera blocks, target blocks, intrinsics refined (0/1).
void Analytic(benchmark::State& state) {
  const View v = MakeView(state.range(0), state.range(1), state.range(2));
  const ReprojectionCost cost(state.range(0), state.range(1), state.range(2), v.camera, v.sigmas, v.points,
                              v.pixels);
  Run(state, cost, v);
}
void AnalyticRobust(benchmark::State& state) {
  const View v = MakeView(state.range(0), state.range(1), state.range(2));
  const ReprojectionCost cost(state.range(0), state.range(1), state.range(2), v.camera, v.sigmas, v.points,
                              v.pixels, std::make_shared<ceres::CauchyLoss>(2.0));
  Run(state, cost, v);
}
void AutomaticDifferentiation(benchmark::State& state) {
  const View v = MakeView(state.range(0), state.range(1), state.range(2));
  std::unique_ptr<ceres::CostFunction> cost(CreateReprojectionCost(
      state.range(0), state.range(1), state.range(2), v.camera, v.sigmas, v.points, v.pixels));
  Run(state, *cost, v);
}
// The reference formulation: one automatically differentiated block per corner.
void AutomaticDifferentiationPerCorner(benchmark::State& state) {
  const View v = MakeView(state.range(0), state.range(1), state.range(2));
  std::unique_ptr<ceres::CostFunction> cost(CreateReprojectionCost(
      state.range(0), state.range(1), state.range(2), v.camera, {v.sigmas[0]}, {v.points[0]}, {v.pixels[0]}));
  View one = v;
  one.points.resize(1);
  std::vector<const double*> params;
  for (const auto& b : v.blocks) params.push_back(b.data());
  std::vector<double> residuals(2);
  std::vector<std::vector<double>> storage;
  std::vector<double*> jacobians;
  for (const auto& b : v.blocks) storage.emplace_back(b.size() * 2);
  for (auto& s : storage) jacobians.push_back(s.data());
  for (auto _ : state) {
    for (int k = 0; k < kPoints; ++k) cost->Evaluate(params.data(), residuals.data(), jacobians.data());
    benchmark::DoNotOptimize(residuals.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

#define CELLCAL_VARIANTS                                     \
  ArgNames({"camera_blocks", "target_blocks", "intrinsics"}) \
      ->Args({1, 1, 0})                                      \
      ->Args({1, 2, 0})                                      \
      ->Args({2, 1, 0})                                      \
      ->Args({2, 2, 0})                                      \
      ->Args({2, 2, 1})
BENCHMARK(Analytic)->CELLCAL_VARIANTS;
BENCHMARK(AnalyticRobust)->CELLCAL_VARIANTS;
BENCHMARK(AutomaticDifferentiation)->CELLCAL_VARIANTS;
BENCHMARK(AutomaticDifferentiationPerCorner)->CELLCAL_VARIANTS;

}  // namespace
}  // namespace cellcal

BENCHMARK_MAIN();
