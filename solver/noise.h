// The noise model of a solve and its estimation from the data. Every residual belongs to one noise group:
// a camera's pixels, the robot's reported rotations or translations, the CAD placement of markers (rotation,
// translation). A camera's detection error has a persistent part (the detector's error on one corner of one
// static scene, the same in every frame) and a per-frame part; the mean of n detections of a static corner
// has variance persistent^2 + frame^2 / n (MODEL.md: repeated views count once). The per-frame part is
// measured directly from the scatter of repeated detections; every group's remaining variance is estimated by
// variance-component estimation with redundancy numbers (Foerstner 1979): theta' = theta * sum(e^2 / v^2) /
// sum(r / v), iterated until every estimable group's factor is 1.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "problems/cell_problem.h"
#include "problems/statistics.h"

namespace cellcal {

// A camera's noise. The variance of a point seen at view angle a (between the line of sight and the target's
// normal) grows with the foreshortening, w = 1 / cos^2 a: variance = base^2 + oblique^2 (w - 1), so that an
// oblique part of 0 is a constant noise. Static scenes have their own persistent part, plus frame^2 / n for
// the mean of n views.
struct CameraNoise {
  double image_px = 1.0;    // views of their own: 1-sigma per axis at normal incidence
  double oblique_px = 0.0;  // and the oblique part
  double frame_px = 0.0;    // the per-frame part, measured from repeated views (0: not measured)
  // Static scenes' persistent part (and its oblique part), once estimated; until then image^2 - frame^2.
  std::optional<double> static_persistent_px;
  double static_oblique_px = 0.0;
  bool undeclared = false;  // the camera declares no noise (pixel_noise_px: learn): image_px is a start only
  double persistent_px() const;
  // Variance (px^2) of one detection in a view of its own, and of the mean of n detections of a static
  // corner, with w the foreshortening factor 1 / cos^2 of the view angle (1 for a target seen head-on, or
  // always 1 when the model has no obliquity).
  double ViewVariance(double w) const;
  double MeanVariance(int n, double w = 1.0) const;
  bool operator==(const CameraNoise& o) const;
};

struct NoiseModel {
  std::vector<CameraNoise> cameras;
  Matrix6d robot_covariance = Matrix6d::Zero();  // [rotation rad, translation m], flange frame
  double cad_rotation_scale = 1.0;               // factors on every target's declared CAD tolerance
  double cad_translation_scale = 1.0;
  // The variance factors of the groups residual families add (noise_groups.h FactorGroup), by group name; a
  // group absent is as declared (1).
  std::map<std::string, double> factors;
  double Factor(const std::string& group) const;
  // A planar target seen obliquely is foreshortened and its points are found less precisely (on rendered
  // images: 0.16 px / cos(view angle) within 10 % from 15 to 85 degrees, docs/solver.md). With `obliquity`
  // the oblique parts are variance components of their own; the declared model has none.
  bool obliquity = false;
  // w = 1 / cos^2 of the view angle, the cosine floored at kMinObliquityCosine; 1 without `obliquity`.
  double Foreshortening(double cos_view_angle) const;
  // The dataset's declared noise.
  static NoiseModel Declared(const Cell& cell);
  Matrix6d CadCovariance(const Target& target) const;
  bool operator==(const NoiseModel& o) const;
  bool operator!=(const NoiseModel& o) const { return !(*this == o); }
};

// The noise groups of a problem.
// A camera's pixels in views of its own (moving camera or moving target) and in static scenes (the mean of a
// fixed camera's repeated views of a static target) are two groups: their errors differ in kind.
enum class NoiseGroupKind {
  kCameraPixels,
  kCameraStaticScenes,
  kRobotRotation,
  kRobotTranslation,
  kRobot,
  kCadRotation,
  kCadTranslation,
  kFactor  // a residual family's own group: a factor on its declared variances
};

struct NoiseGroupEstimate {
  NoiseGroupKind kind = NoiseGroupKind::kCameraPixels;
  int camera = -1;       // camera groups
  int group = -1;        // its index in the noise groups of the problem (noise_groups.h)
  std::string name;      // "camera/arm pixels", "robot rotation", ...
  std::string unit;      // "px", "deg", "mm", "" (a factor on the declared covariance)
  double declared = 0;   // 1-sigma as declared, in `unit` (1 for a factor)
  double estimated = 0;  // 1-sigma as estimated (the declared value when not estimable)
  // The value the solve used: the estimate where the data contradict the declared value (further from it
  // than the 95 % interval of what the declared value would give), else the declared value, which the data
  // then confirm.
  double used = 0;
  bool agrees_with_declared = false;
  bool undeclared = false;     // a camera that declares no noise: `declared` is where learning started
  double estimated_sigma = 0;  // 1-sigma of the estimate itself
  double redundancy = 0;       // sum of the redundancy numbers of its residuals
  long residuals = 0;
  bool estimable = false;  // enough redundancy (>= kMinRedundancy) to estimate it
  double frame_px = 0;     // static scenes: the per-frame part, measured from repeated views (0: none)
  double oblique_px = 0;  // camera groups: the oblique part (sigma grows as sqrt(base^2 + oblique^2 (w - 1)))
  long repeat_dof = 0;    // kCameraPixels: degrees of freedom of that measurement
};

constexpr double kMinObliquityCosine = 0.2;  // 78 degrees: beyond it a point counts as seen at 78 degrees

// A group with less redundancy keeps its declared value.
constexpr double kMinRedundancy = 3.0;
// ... except that a robot or CAD group with at least this much whose residuals are still significantly too
// large is loosened (variance_components.cc): a group declared far too precise has almost no redundancy.
constexpr double kMinRedundancyToLoosen = 0.05;

// How foreshortened a view's target is under `poses`: 1 / cos^2 of the view angle (1 without the obliquity
// model).
double ViewForeshortening(const CellProblem& problem,
                          const TargetView& view,
                          const std::vector<Pose>& poses,
                          const NoiseModel& noise);

// The per-frame part of every camera's noise from the scatter of its repeated detections of static corners
// (pooled sample variance, observations marked in `dropped` left out). Returns the degrees of freedom per
// camera.
std::vector<long> MeasureFrameNoise(const CellProblem& problem,
                                    const std::vector<char>& dropped,
                                    NoiseModel* noise);

}  // namespace cellcal
