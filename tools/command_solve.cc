// `cellcal solve --dataset=DIR --out=FILE`: the joint bundle adjustment from no initial guess. Writes the result
// only when Ceres reports a usable solution (else exit 4); an ill-posed problem is refused (exit 3) with reasons.
#include <cstdio>
#include <iostream>

#include "io/dataset_io.h"
#include "io/errors.h"
#include "io/result_io.h"
#include "solver/bundle_adjustment.h"
#include "solver/gauge.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {

int RunSolve() {
  if (FLAGS_dataset.empty() || FLAGS_out.empty()) {
    std::cerr << "error: " << (FLAGS_dataset.empty() ? "--dataset" : "--out") << ": missing (usage: cellcal solve --dataset=DIR --out=FILE)\n";
    return kExitBadInput;
  }
  SolveOptions opt;
  if (FLAGS_loss == "none") opt.loss = SolveOptions::Loss::kNone;
  else if (FLAGS_loss == "huber") opt.loss = SolveOptions::Loss::kHuber;
  else if (FLAGS_loss == "cauchy") opt.loss = SolveOptions::Loss::kCauchy;
  else {
    std::cerr << "error: --loss=" << FLAGS_loss << ": expected none, huber or cauchy\n";
    return kExitBadInput;
  }
  opt.loss_scale_px = FLAGS_loss_scale_px;
  opt.outlier_sigma = FLAGS_outlier_sigma;
  opt.max_iterations = FLAGS_max_iterations;
  opt.threads = FLAGS_threads;
  opt.progress = !FLAGS_quiet;
  opt.refine_intrinsics = FLAGS_refine_intrinsics;
  if (const std::string e = opt.Check(); !e.empty()) {
    std::cerr << "error: " << e << "\n";
    return kExitBadInput;
  }
  const Dataset d = ReadDataset(FLAGS_dataset);
  SolveResult r;
  try {
    r = SolveBundleAdjustment(d, opt);
  } catch (const UnsolvableError& e) {
    std::cerr << "cannot solve " << FLAGS_dataset << ":\n";
    for (const auto& reason : e.reasons()) std::cerr << "  - " << reason << "\n";
    return kExitUnsolvable;
  }
  if (!r.usable) {
    std::cerr << "error: no usable solution: " << r.termination << " (nothing written)\n";
    return kExitNotUsable;
  }
  WriteFileAtomically(FLAGS_out, ResultYamlText(r, FLAGS_dataset));
  int cameras = 0, hand_eye = 0, targets = 0, objects = 0;
  for (const Frame& f : r.frames.frames) {
    cameras += f.kind == FrameKind::kCamera;
    hand_eye += f.kind == FrameKind::kHandEye;
    targets += f.kind == FrameKind::kTarget;
    objects += f.kind == FrameKind::kObject;
  }
  std::printf("solved %s in %.2f s (%d rounds, %d iterations, %s): %ld residuals, %ld parameters\n", FLAGS_dataset.c_str(), r.seconds,
              r.rounds, r.iterations, r.linear_solver.c_str(), r.num_residuals, r.num_parameters);
  std::printf("estimated: %d global camera poses, %d hand-eye transforms, %d target offsets, %d object poses, %zu robot poses\n",
              cameras, hand_eye, targets, objects, r.robot_corrections.size());
  std::printf("reprojection RMS per axis: %.3f px overall", r.overall.rms_px);
  for (const auto& [name, s] : r.per_camera) std::printf(", %s %.3f px", name.c_str(), s.rms_px);
  std::printf("\na-posteriori sigma0 %.3f (1 = residuals as large as the declared noise)", r.sigma0);
  std::printf("\ndropped as outliers: %zu points; result written to %s\n", r.dropped.size(), FLAGS_out.c_str());
  return kExitOk;
}

}  // namespace cellcal
