// Implementation of the chessboard relabelling (see chessboard_order.h).
#include "solver/chessboard_order.h"

#include <algorithm>

#include "problems/cell_problem.h"
#include "solver/initialize.h"

namespace cellcal {

int HarmonizeChessboardOrder(Dataset* d) {
  const CellProblem problem(*d);
  const Initialization init = Initialize(problem);
  if (!init.undetermined.empty()) return 0;
  const std::vector<Pose> poses = init.Poses();
  Dataset out = problem.dataset();
  int relabelled = 0;
  for (const TargetView& v : problem.views()) {
    const TargetGeometry& g = problem.cell().targets[v.target].geometry;
    if (g.kind != TargetKind::kChessboard) continue;
    const int camera = problem.images()[v.image].camera;
    const std::vector<TargetPoint>& pts = problem.TargetPoints(v.target);
    const int count = static_cast<int>(pts.size());
    const Pose camera_from_target =
        WorldFrom(v.camera_chain, poses).Inverse() * WorldFrom(v.target_chain, poses);
    const CameraIntrinsics& in = problem.cell().cameras[camera].intrinsics;
    double as_is = 0, reversed = 0;
    for (int i = v.first; i < v.end; ++i) {
      const Observation& o = out.observations[i];
      Eigen::Vector2d a, b;
      const Eigen::Vector2d uv(o.u_px, o.v_px);
      as_is += Project(in, camera_from_target * pts[o.point].position_m, &a) ? (a - uv).squaredNorm() : 1e12;
      reversed += Project(in, camera_from_target * pts[count - 1 - o.point].position_m, &b)
                      ? (b - uv).squaredNorm()
                      : 1e12;
    }
    // Clearly better reversed (a wrong numbering is off by the board's size, noise by a pixel).
    if (reversed * 9 < as_is) {
      for (int i = v.first; i < v.end; ++i) out.observations[i].point = count - 1 - out.observations[i].point;
      std::sort(out.observations.begin() + v.first, out.observations.begin() + v.end,
                [](const Observation& a, const Observation& b) { return a.point < b.point; });
      ++relabelled;
    }
  }
  *d = out;
  return relabelled;
}

}  // namespace cellcal
