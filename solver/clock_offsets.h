// The cameras' clock offsets from a moving board: a camera whose clock runs dt behind the others saw each
// board pose where the board's motion took it dt later. The board's motion at a snapshot is its twist
// between the neighbouring snapshots (by their times: snapshots.csv's time_s, or the snapshot ids with
// SolveOptions::ClockOffsets::kOn); each camera but a reference gets one offset, estimated in the joint
// problem (the reprojection family moves its views' targets along the twist). Only relative offsets are
// observable: the board poses follow the reference camera's clock.
#pragma once

#include <optional>
#include <vector>

#include "problems/cell_problem.h"
#include "problems/reprojection_cost.h"
#include "solver/parameter_table.h"
#include "solver/solve_options.h"

namespace cellcal {

struct CovarianceReport;

struct ClockModel {
  int reference = -1;          // the camera whose clock the board poses are on
  std::vector<int> cameras;    // the cameras with an offset
  std::vector<double> time_s;  // per snapshot: its time (s; the snapshot id when paired by index)
  bool by_index = false;       // times are the snapshot ids (offsets in units of one id step)
  std::vector<char> view;      // per view: moved along the board's motion by its camera's offset
  // Per board: its snapshots in time order (those with a board frame).
  std::vector<std::vector<int>> board_snapshots;
};

// The clock model of a problem under its options: none when the options say off, or no board is seen by
// two cameras at once, or (kAuto) the snapshots carry no times.
std::optional<ClockModel> ClockModelOf(const CellProblem& problem, const SolveOptions& options);

// The motion of view `view`'s target at its snapshot from the board poses at up to two neighbouring
// snapshots on each side in time (each within 2.5 of the board's usual intervals of the last): the
// derivatives of the polynomial through them; none without a near neighbour.
std::optional<TargetMotion> TargetTwist(const CellProblem& problem,
                                        const ClockModel& model,
                                        const std::vector<Pose>& poses,
                                        int view);

// A camera's estimated offset and line time (s, or snapshot id steps when paired by index) with their
// 1-sigma (NaN without a covariance): positive when it saw the board later than the reference camera; the
// reference camera is listed first when its line time is modelled.
struct ClockOffsetEstimate {
  int camera = -1, reference = -1;
  double offset = 0, sigma = 0;               // the reference camera's: 0, sigma 0
  double line_time = 0, line_time_sigma = 0;  // per image row (0, sigma NaN or 0: not modelled)
  bool by_index = false;
  double interval = 0;  // the boards' median interval between snapshots, in the same unit
};
std::vector<ClockOffsetEstimate> ClockOffsetEstimates(const CellProblem& problem,
                                                      const ParameterTable& values,
                                                      const CovarianceReport* covariance);

}  // namespace cellcal
