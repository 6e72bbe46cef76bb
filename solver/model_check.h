// The model checked against the alternative that matters most: for a cell solved with its intrinsics held,
// the same cell with one camera's intrinsics refined (its own model, then with the rational terms k4-k6 of
// an 8-coefficient lens); solved with them refined, the rational terms. A wrong focal length that a camera's
// pose absorbs leaves residuals that look like noise, and only this comparison sees it. For each camera, at
// the solution,
// the score test of refining its intrinsics (the gradient of the cost in its intrinsics, with the poses and
// the per-snapshot blocks re-estimated along, against what the pixel noise and the declared intrinsics'
// uncertainty give it: chi-square with as many degrees of freedom as the data determine), and the shift that
// refining them would cause in every static frame, from one Gauss-Newton step. Where the test rejects the
// held intrinsics, that shift is a model term of the frame's uncertainty (reported apart from the noise
// term); beyond kModelShiftSigmas of the frame's reported sigma the verdict says "not trustworthy".
// docs/uncertainty.md §1.4.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "solver/covariance.h"
#include "solver/solve_result.h"

namespace cellcal {

struct ModelCheckOptions {
  // Cells with more snapshots are not checked unless `always` (one more pass over the normal equations).
  int max_snapshots = 500;
  bool always = false;
  int threads = 0;
};

// A shift of one static frame, in its parent frame.
struct FrameShift {
  std::string frame;                             // "camera/cam_2"
  Eigen::Vector3d rotation_deg, translation_mm;  // per axis
  double sigmas = 0;                             // largest axis, in that axis' reported sigma
  std::string axis;                              // which: "tz", "rx", ...
};

// Refining one camera's intrinsics (held), or adding the rational terms (refined).
struct IntrinsicsCandidate {
  std::string camera;
  std::string model;               // what is refined: "focal length", ..., "the rational terms k4-k6"
  bool rational = false;           // coefficients the camera's model lacks are among it (up to k6)
  int declared_coefficients = 0;   // of the camera's distortion model as solved
  bool refined = false;            // the solution refined this camera's intrinsics
  int dof = 0;                     // intrinsics directions the data determine
  double statistic = 0;            // the score test's chi-square
  double threshold = 0;            // its 99.9 % quantile (per camera)
  bool rejected = false;           // the held intrinsics do not fit the data
  std::string intrinsics_shift;    // the largest entries' shift, in words: "fx -17.6 px, fy -17.5 px"
  std::vector<FrameShift> frames;  // every static frame, largest shift first
  double max_sigmas() const { return frames.empty() ? 0.0 : frames.front().sigmas; }
};

struct ModelCheck {
  bool run = false;
  std::string note;                 // why not run, or empty
  bool note_for_user = false;       // not run for a reason the summary and the verdict name (size, clocks)
  bool intrinsics_refined = false;  // the solution refined some: theirs are tested for the rational terms
  std::vector<IntrinsicsCandidate> intrinsics;
  // A frame's model term: the largest shift over the rejected candidates, per axis (zero where none).
  FrameShift ModelTerm(const std::string& frame) const;
};

// A frame's shift `d` ([rotation rad, translation m], parent frame) in its covariance's per-axis sigmas.
FrameShift ShiftInSigmas(const std::string& frame,
                         const Eigen::Matrix<double, 6, 1>& d,
                         const Eigen::Matrix<double, 6, 6>& covariance);

// A shift beyond this many of the reported sigmas, from a rejected model, makes the result not trustworthy.
constexpr double kModelShiftSigmas = 3.0;

ModelCheck CheckModel(const SolveResult& result,
                      const CovarianceReport& covariance,
                      const ModelCheckOptions& options);

}  // namespace cellcal
