// Implementation of the convention checks (see conventions.h).
#include "solver/conventions.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "problems/pose_values.h"
#include "solver/initialize.h"

namespace cellcal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double Median(std::vector<double> v) {
  if (v.empty()) return kInf;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// An even subsample of the snapshots (all of them when few), with their observations.
Dataset Subsample(const Dataset& d, int max_snapshots) {
  const int n = static_cast<int>(d.snapshots.size());
  if (n <= max_snapshots) return d;
  Dataset out;
  out.cell = d.cell;
  std::vector<int> new_index(n, -1);
  for (int i = 0; i < max_snapshots; ++i) {
    const int k = static_cast<int>(std::lround(static_cast<double>(i) * (n - 1) / (max_snapshots - 1)));
    if (new_index[k] >= 0) continue;
    new_index[k] = static_cast<int>(out.snapshots.size());
    out.snapshots.push_back(d.snapshots[k]);
  }
  for (Observation o : d.observations) {
    if (new_index[o.snapshot] < 0) continue;
    o.snapshot = new_index[o.snapshot];
    out.observations.push_back(o);
  }
  return out;
}

// Median reprojection error (px) of every observation at the initialisation from `given`; an observation
// whose chain has an undetermined frame counts as infinitely far. `kept`, if given, receives the
// initialisation.
double InitialFit(const CellProblem& cp,
                  const std::vector<PnpMeasurement>& ms,
                  const std::vector<std::optional<Pose>>& given,
                  const InitOptions& opt,
                  Initialization* kept = nullptr) {
  Initialization init = InitializeFrom(cp, ms, given, opt);
  std::vector<Pose> poses(cp.num_frames(), Pose::Identity());
  for (int i = 0; i < cp.num_frames(); ++i)
    if (init.poses[i]) poses[i] = *init.poses[i];
  auto known = [&](FrameId f) { return f.IsWorld() || init.poses[f.index()].has_value(); };
  const auto errors = ReprojectionErrors(cp, poses);
  std::vector<double> e;
  e.reserve(cp.num_observations());
  for (const TargetView& v : cp.views()) {
    const bool determined = known(v.camera_chain.mount) && known(v.camera_chain.frame) &&
                            known(v.target_chain.mount) && known(v.target_chain.frame);
    for (int i = v.first; i < v.end; ++i) {
      const double n = errors[i].norm();
      e.push_back(determined && std::isfinite(n) ? n : kInf);
    }
  }
  if (kept) *kept = std::move(init);
  return Median(e);
}

// Whether flange poses rotate about two axes at least (the second singular value of their rotations relative
// to the first, RMS over the snapshots, above min_deg): only such motion tells one reading of the rotations
// from another (under pure translations or turns about one axis every reading explains the pixels alike,
// and which initialisation happens to succeed means nothing).
bool RotatesAboutTwoAxes(const std::vector<Pose>& poses, double min_deg) {
  if (poses.size() < 3) return false;
  Eigen::MatrixXd w(poses.size() - 1, 3);
  for (size_t k = 1; k < poses.size(); ++k)
    w.row(k - 1) =
        RotationVectorFromQuaternion(poses[0].rotation.conjugate() * poses[k].rotation).transpose();
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixXd>(w).singularValues();
  return sv[1] / std::sqrt(static_cast<double>(w.rows())) > DegToRad(min_deg);
}

// Every reading of the reported values a user might have meant: the declared one first.
std::vector<Robot> Readings(const Robot& declared) {
  std::vector<RotationConvention> rotations = {declared.pose_rotation};
  const RotationType t = declared.pose_rotation.type;
  if (t == RotationType::kQuaternionWxyz || t == RotationType::kQuaternionXyzw) {
    RotationConvention c;
    c.type =
        t == RotationType::kQuaternionWxyz ? RotationType::kQuaternionXyzw : RotationType::kQuaternionWxyz;
    rotations.push_back(c);
  } else {
    // Three values: a rotation vector or Euler angles, in either unit, any sequence.
    for (RotationType type : {RotationType::kRotationVectorRad, RotationType::kRotationVectorDeg}) {
      RotationConvention c;
      c.type = type;
      if (type != t) rotations.push_back(c);
    }
    static const char* kSequences[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX",
                                       "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"};
    for (RotationType type : {RotationType::kEulerDeg, RotationType::kEulerRad})
      for (const char* s : kSequences)
        for (EulerFrame f : {EulerFrame::kIntrinsic, EulerFrame::kExtrinsic}) {
          RotationConvention c;
          c.type = type, c.euler_sequence = s, c.euler_frame = f;
          const RotationConvention& d = declared.pose_rotation;
          if (type == t && d.euler_sequence == s && d.euler_frame == f) continue;
          rotations.push_back(c);
        }
  }
  std::vector<Robot> out;
  for (LengthUnit unit :
       {declared.pose_length_unit,
        declared.pose_length_unit == LengthUnit::kMetre ? LengthUnit::kMillimetre : LengthUnit::kMetre})
    for (PoseDirection dir :
         {declared.pose_direction, declared.pose_direction == PoseDirection::kWorldFromFlange
                                       ? PoseDirection::kFlangeFromWorld
                                       : PoseDirection::kWorldFromFlange})
      for (const RotationConvention& r : rotations) {
        Robot robot = declared;
        robot.pose_length_unit = unit, robot.pose_direction = dir, robot.pose_rotation = r;
        out.push_back(robot);
      }
  return out;
}

bool IsEuler(RotationType t) { return t == RotationType::kEulerDeg || t == RotationType::kEulerRad; }

// The cell.yaml settings in which `reading` differs from `declared`, as "key: value".
std::vector<std::pair<std::string, std::string>> Differences(const Robot& declared, const Robot& reading) {
  std::vector<std::pair<std::string, std::string>> out;
  if (reading.pose_direction != declared.pose_direction)
    out.emplace_back("direction", reading.pose_direction == PoseDirection::kWorldFromFlange
                                      ? "world_from_flange"
                                      : "flange_from_world");
  if (reading.pose_length_unit != declared.pose_length_unit)
    out.emplace_back("length_unit", reading.pose_length_unit == LengthUnit::kMetre ? "m" : "mm");
  const RotationConvention &a = declared.pose_rotation, &b = reading.pose_rotation;
  if (a.type != b.type) out.emplace_back("rotation", RotationTypeName(b.type));
  if (IsEuler(b.type) && (!IsEuler(a.type) || a.euler_sequence != b.euler_sequence))
    out.emplace_back("euler_sequence", b.euler_sequence);
  if (IsEuler(b.type) && (!IsEuler(a.type) || a.euler_frame != b.euler_frame))
    out.emplace_back("euler_frame", b.euler_frame == EulerFrame::kIntrinsic ? "intrinsic" : "extrinsic");
  return out;
}

std::string Describe(const Robot& r) {
  std::string s =
      std::string("direction ") +
      (r.pose_direction == PoseDirection::kWorldFromFlange ? "world_from_flange" : "flange_from_world") +
      ", length_unit " + (r.pose_length_unit == LengthUnit::kMetre ? "m" : "mm") + ", rotation " +
      RotationTypeName(r.pose_rotation.type);
  if (IsEuler(r.pose_rotation.type))
    s += " " + r.pose_rotation.euler_sequence + " " +
         (r.pose_rotation.euler_frame == EulerFrame::kIntrinsic ? "intrinsic" : "extrinsic");
  return s;
}

// The numbers the controller wrote, per snapshot with a flange pose: as read from snapshots.csv, or written
// again from the poses of a dataset made in memory; `flange` gets each snapshot's flange frame (-1: none).
// False when no snapshot has one.
bool ReportedNumbers(const CellProblem& cp,
                     const Robot& declared,
                     std::vector<std::vector<double>>* values,
                     std::vector<int>* flange) {
  values->assign(cp.num_snapshots(), {});
  flange->assign(cp.num_snapshots(), -1);
  for (int k = 0; k < cp.num_snapshots(); ++k) {
    const Snapshot& s = cp.dataset().snapshots[k];
    const auto f = cp.FlangeFrame(k);
    if (!f || !s.measured_world_from_flange) continue;
    (*flange)[k] = f->index();
    (*values)[k] = s.reported_values.empty() ? ReportedValuesFromPose(declared, *s.measured_world_from_flange)
                                             : s.reported_values;
  }
  return !std::all_of(flange->begin(), flange->end(), [](int f) { return f < 0; });
}

// A reading of the robot's numbers scored by how well the initialisation from its flange poses explains the
// pixels.
struct ReadingFit {
  const CellProblem& cp;
  const ConventionCheckOptions& opt;
  std::vector<std::vector<double>> values;  // see ReportedNumbers
  std::vector<int> flange;
  std::vector<std::optional<Pose>> base;  // every frame's given pose
  std::vector<PnpMeasurement> ms;

  // The median error (px); infinite where the numbers are no pose under `reading` or, for an alternative,
  // where its flanges do not rotate about two axes.
  double operator()(const Robot& reading,
                    const InitOptions& init,
                    bool alternative,
                    Initialization* kept = nullptr) const {
    std::vector<std::optional<Pose>> given = base;
    std::vector<Pose> flanges;
    for (int k = 0; k < cp.num_snapshots(); ++k) {
      if (flange[k] < 0) continue;
      std::string error;
      const auto pose = PoseFromReportedValues(reading, values[k], &error);
      if (!pose) return kInf;  // not a pose under this reading
      given[flange[k]] = *pose;
      flanges.push_back(*pose);
    }
    if (alternative && !RotatesAboutTwoAxes(flanges, opt.min_rotation_spread_deg)) return kInf;
    return InitialFit(cp, ms, given, init, kept);
  }
};

// The best of the other readings: its index in `readings` (0: none) and every reading's fit.
struct BestReading {
  size_t pick = 0;
  double best_fit = kInf;
  std::vector<double> fits;
};

// The other readings, those that change fewer settings first (a single slip is the common mistake): stops
// at the first number of changes whose best reading fits as a right one does. Among the readings that fit
// about as well as the best, picks the one with fewest changes, then the first.
BestReading BestAlternative(const ReadingFit& fit,
                            const Robot& declared,
                            const std::vector<Robot>& readings) {
  // A right reading agrees at RANSAC's first try (all snapshots) or soon after; a wrong one never does, so
  // the alternatives need few trials.
  InitOptions quick = fit.opt.init;
  quick.hand_eye_trials = std::min(quick.hand_eye_trials, fit.opt.alternative_hand_eye_trials);
  quick.hand_eye_trials_few = std::min(quick.hand_eye_trials_few, fit.opt.alternative_hand_eye_trials);
  std::vector<size_t> changes(readings.size());
  size_t most = 0;
  for (size_t i = 0; i < readings.size(); ++i)
    most = std::max(most, changes[i] = Differences(declared, readings[i]).size());
  BestReading best;
  best.fits.assign(readings.size(), kInf);
  for (size_t n = 1; n <= most && !(best.best_fit <= fit.opt.min_declared_error_px); ++n) {
    for (size_t i = 1; i < readings.size(); ++i)
      if (changes[i] == n)
        best.best_fit = std::min(best.best_fit, best.fits[i] = fit(readings[i], quick, true));
  }
  for (size_t i = 1; i < readings.size(); ++i)
    if (best.fits[i] <= 1.5 * best.best_fit && (best.pick == 0 || changes[i] < changes[best.pick]))
      best.pick = i;
  return best;
}

// The finding that the robot's poses are read with `reading`, not as declared.
ConventionFinding RobotFinding(const Robot& declared,
                               const Robot& reading,
                               double declared_fit,
                               double reading_fit) {
  const auto diff = Differences(declared, reading);
  std::string set;
  for (const auto& [k, v] : diff) set += (set.empty() ? "" : ", ") + k + ": " + v;
  ConventionFinding f;
  f.field = diff.size() == 1 ? "robot.poses." + diff[0].first : "robot.poses";
  const std::string what = diff.size() == 1 && diff[0].first == "direction" ? "the robot poses look inverted"
                                                                            : "the robot poses look misread";
  const std::string as_declared =
      std::isfinite(declared_fit)
          ? "the initialisation explains the pixels to a median of " + FormatPx(declared_fit)
          : std::string("the initialisation cannot locate the frames that most of the pixels need");
  f.message = what + ": read as declared (" + Describe(declared) + ") " + as_declared + "; read with " + set +
              " it explains them to a median of " + FormatPx(reading_fit) + ". Set robot.poses {" + set +
              "} in cell.yaml";
  return f;
}

std::vector<ConventionFinding> CheckRobot(const CellProblem& full,
                                          const ConventionCheckOptions& opt,
                                          Initialization* declared_init) {
  const Robot& declared = full.cell().robot;
  if (!declared.present) return {};
  const auto sub = CellProblem::Make(Subsample(full.dataset(), opt.max_snapshots));
  const CellProblem& cp = *sub;
  ReadingFit fit{cp, opt, {}, {}, {}, {}};
  if (!ReportedNumbers(cp, declared, &fit.values, &fit.flange)) return {};
  fit.base.resize(cp.num_frames());
  for (int i = 0; i < cp.num_frames(); ++i) fit.base[i] = cp.frame(FrameId(i)).given;
  fit.ms = MeasureImages(cp, {}, opt.init);
  // Without a subsample the declared reading's initialisation is the solve's own (the same PnP, the same
  // flange poses, the same options).
  const bool whole = full.num_snapshots() <= opt.max_snapshots;
  Initialization init;
  const double declared_fit = fit(declared, opt.init, false, whole && declared_init ? &init : nullptr);
  if (whole && declared_init) {
    init.measurements = fit.ms;
    *declared_init = std::move(init);
  }
  if (declared_fit <= opt.min_declared_error_px) return {};
  const std::vector<Robot> readings = Readings(declared);
  const BestReading best = BestAlternative(fit, declared, readings);
  double max_sigma_px = 0;
  for (const Camera& c : cp.cell().cameras) max_sigma_px = std::max(max_sigma_px, c.pixel_noise_px);
  if (best.pick == 0 || !(best.best_fit * opt.min_improvement < declared_fit) ||
      !(best.best_fit <= std::max(opt.max_alternative_error_px, 10.0 * max_sigma_px)))
    return {};
  return {RobotFinding(declared, readings[best.pick], declared_fit, best.fits[best.pick])};
}

}  // namespace

std::string FormatPx(double px) {
  if (!std::isfinite(px)) return "no fit";
  char b[32];
  std::snprintf(b, sizeof(b), px < 10 ? "%.2f px" : "%.0f px", px);
  return b;
}

std::pair<std::string, std::string> LayoutKeys(TargetKind kind) {
  switch (kind) {
    case TargetKind::kCharuco:
      return {"squares_x", "squares_y"};
    case TargetKind::kArucoGrid:
      return {"markers_x", "markers_y"};
    default:
      return {};
  }
}

TargetGeometry SwappedLayout(const TargetGeometry& g) {
  TargetGeometry s = g;
  std::swap(s.cols, s.rows);
  return s;
}

LayoutFit FitBoardLayout(const CellProblem& cp, int target, int max_views) {
  LayoutFit out;
  const TargetGeometry& g = cp.cell().targets[target].geometry;
  std::vector<const TargetView*> views;
  for (const TargetView& v : cp.views())
    if (v.target == target && v.size() >= 6) views.push_back(&v);
  if (views.empty()) return out;
  std::map<int, Eigen::Vector3d> swapped;
  for (const TargetPoint& p : SwappedLayout(g).Points()) swapped[p.id] = p.position_m;
  const size_t step = std::max<size_t>(1, views.size() / static_cast<size_t>(std::max(1, max_views)));
  std::vector<double> declared_rms, swapped_rms;
  for (size_t j = 0; j < views.size(); j += step) {
    const TargetView& v = *views[j];
    const CameraIntrinsics& in = cp.cell().cameras[cp.images()[v.image].camera].intrinsics;
    std::vector<Eigen::Vector3d> a, b;
    std::vector<Eigen::Vector2d> px;
    for (int i = v.first; i < v.end; ++i) {
      const Observation& o = cp.observations()[i];
      const auto it = swapped.find(o.point);
      if (it == swapped.end()) continue;
      a.push_back(cp.PointInTarget(i)), b.push_back(it->second), px.emplace_back(o.u_px, o.v_px);
    }
    if (px.size() < 6) continue;
    const auto sa = SolvePnp(in, a, px), sb = SolvePnp(in, b, px);
    declared_rms.push_back(sa.empty() ? kInf : sa.front().second);
    swapped_rms.push_back(sb.empty() ? kInf : sb.front().second);
  }
  out.views = static_cast<int>(declared_rms.size());
  out.declared_px = Median(declared_rms);
  out.swapped_px = Median(swapped_rms);
  return out;
}

std::vector<ConventionFinding> CheckConventions(const CellProblem& cp,
                                                const ConventionCheckOptions& opt,
                                                Initialization* declared_init) {
  std::vector<ConventionFinding> out;
  for (int t = 0; t < cp.num_targets(); ++t) {
    const Target& target = cp.cell().targets[t];
    const auto keys = LayoutKeys(target.geometry.kind);
    if (keys.first.empty() || target.geometry.cols == target.geometry.rows) continue;
    const LayoutFit fit = FitBoardLayout(cp, t, opt.max_board_views);
    if (fit.views == 0 || !(fit.declared_px > opt.min_declared_error_px) ||
        !(fit.swapped_px * opt.min_improvement < fit.declared_px))
      continue;
    const TargetGeometry s = SwappedLayout(target.geometry);
    out.push_back({"targets[" + target.name + "]." + keys.first,
                   "the board's layout looks swapped: its points fit " + keys.first + ": " +
                       std::to_string(s.cols) + ", " + keys.second + ": " + std::to_string(s.rows) +
                       " (median PnP RMS " + FormatPx(fit.swapped_px) + " over " + std::to_string(fit.views) +
                       " views) far better than the declared " + std::to_string(target.geometry.cols) +
                       " x " + std::to_string(target.geometry.rows) + " (" + FormatPx(fit.declared_px) +
                       "). Swap " + keys.first + " and " + keys.second + " in cell.yaml"});
  }
  // A wrong layout spoils every reading of the robot alike: name it alone.
  if (!out.empty()) return out;
  return CheckRobot(cp, opt, declared_init);
}

}  // namespace cellcal
