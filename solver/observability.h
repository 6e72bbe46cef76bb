// How the covariance lays out its parameter blocks, and how an unobservable direction is put in words: which
// frames it moves, along which axis, and why (the robot's motions, a single image).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "problems/cell_problem.h"

namespace cellcal {

// One free parameter block of the covariance's layout.
struct CovarianceBlock {
  double* data = nullptr;
  bool pose = true;
  FrameId frame;    // pose blocks
  int camera = -1;  // intrinsics blocks
  int group = -1;   // per-snapshot blocks: the snapshot index; -1 for a static block
  int tangent = 0;
  int column = 0;  // static: column among the static columns; per-snapshot: column inside its group
  // Tangent to what is reported: [rotation rad; translation m] (6 rows) for a pose, the 18 entries for
  // intrinsics.
  Eigen::MatrixXd to_report;
  std::string label;  // "camera/arm", "intrinsics/cam_0"
  // Name of row r of the report: "rx" .. "tz", or "fx", "fy", "cx", "cy", "k1", ...
  std::string RowName(int r) const;
};

// A direction of the static tangent space that the data do not determine, in words; `statics` in column
// order.
std::string DescribeUnobservable(const CellProblem& problem,
                                 const std::vector<CovarianceBlock>& statics,
                                 const Eigen::VectorXd& direction);

}  // namespace cellcal
