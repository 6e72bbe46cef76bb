// How the covariance lays out its parameter blocks, and how an unobservable direction is put in words: which
// frames it moves, along which axis, and why (the robot's motions, a single image).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "problems/cell_problem.h"

namespace cellcal {

// One free parameter block of the covariance's layout: a block of the parameter table (parameter_table.h)
// that is an unknown of the problem.
struct CovarianceBlock {
  int block = -1;  // its index in the parameter table
  double* data = nullptr;
  std::string kind;  // the table's kind ("pose", "intrinsics", ...)
  int owner = -1;    // the table's owner
  bool pose = true;  // kind "pose"
  FrameId frame;     // pose blocks
  int camera = -1;   // intrinsics blocks
  int group = -1;    // per-snapshot blocks: the snapshot index; -1 for a static block
  int tangent = 0;
  int column = 0;  // static: column among the static columns; per-snapshot: column inside its group
  // Tangent to what is reported: [rotation rad; translation m] (6 rows) for a pose, the 18 entries for
  // intrinsics, the table's reported rows for other kinds.
  Eigen::MatrixXd to_report;
  std::string label;                   // "camera/arm", "intrinsics/cam_0"
  std::vector<std::string> row_names;  // of the reported rows: "rx" .. "tz", "fx", "fy", ...
  std::string RowName(int r) const { return row_names[r]; }
};

// A direction of the static tangent space that the data do not determine, in words; `statics` in column
// order.
std::string DescribeUnobservable(const CellProblem& problem,
                                 const std::vector<CovarianceBlock>& statics,
                                 const Eigen::VectorXd& direction);

}  // namespace cellcal
