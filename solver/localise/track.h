// A ball followed by fixed calibrated cameras (`cellcal track`, docs/localisation.md): each camera's
// sequence of ball centres, its frames at k / fps plus the camera's clock offset; the instants are the first
// camera's frames, every other camera's ball interpolated linearly between its two frames around each
// instant; optionally every camera's clock offset against the first estimated from the ball's views
// (solver/localise/time_offset.h); each instant triangulated (solver/localise/triangulation.h) and the
// trajectory optionally smoothed (solver/localise/trajectory_smoother.h). Messages name the track command's
// flags (--fps, --time_offset).
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <vector>

#include "solver/localise/time_offset.h"
#include "solver/localise/trajectory_smoother.h"
#include "solver/localise/triangulation.h"

namespace cellcal {

// One camera's frames and the ball's centre in each (none where it was not found).
struct BallSequence {
  int camera = 0;  // index into the calibration
  std::vector<std::optional<Eigen::Vector2d>> centres_px;
};

struct TrackOptions {
  double fps = 30;                       // of every camera
  std::map<int, double> time_offsets_s;  // per camera, added to its frame times (the start of estimation)
  // Every camera's offset against the first camera's estimated, within +-1 s of its given one.
  bool estimate_time_offsets = false;
  LocalisationOptions localisation;
  std::optional<SmootherOptions> smoothing;  // none: not smoothed
};

struct TimeOffsetFound {
  int camera = 0;
  TimeOffsetEstimate estimate;
};

struct BallTrack {
  std::vector<TimeOffsetFound> offsets;  // the estimated ones, in camera order
  std::vector<Detection> detections;     // at the first camera's instants, the others' interpolated
  std::vector<LocalisedPoint> points;
  std::vector<SmoothedPoint> smoothed;  // with TrackOptions::smoothing
  long instants = 0;                    // the first camera's frames
  long paired = 0;                      // instants seen by two cameras or more
  long triangulated = 0;                // points of status kPoint
};

// `sequences`: two or more, the first the reference. Throws InputError when no instant of the first camera
// overlaps in time with another camera's frames (unless offsets are estimated), or when an offset cannot be
// estimated.
BallTrack TrackBall(const Calibration& calibration,
                    const std::vector<BallSequence>& sequences,
                    const TrackOptions& options);

// The RMS of the triangulated points' reprojection errors in sigmas per degree of freedom (points seen by
// three or more views; NaN without any): 1 when the assumed pixel noise is right.
double NoiseFactor(const std::vector<LocalisedPoint>& points);

}  // namespace cellcal
