// Implementation of the automatic initialisation (see initialize.h).
#include "solver/initialize.h"

#include <glog/logging.h>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "problems/parallel.h"

namespace cellcal {
namespace {

// One PnP measurement: a camera at a snapshot sees a group, either one target whose offset is unknown, or all
// targets of one mount whose offsets are known (CAD or fixed), solved together.
using Measurement = PnpMeasurement;

constexpr size_t kCheckPoints = 16;  // points per measurement kept to check poses against

}  // namespace

std::vector<PnpMeasurement> MeasureImages(const CellProblem& cp,
                                          const std::vector<char>& dropped,
                                          const InitOptions& opt) {
  const Cell& cell = cp.cell();
  // Each image's PnP alone, the images shared among the threads; the measurements in image order.
  std::vector<std::vector<Measurement>> per_image(cp.images().size());
  auto measure = [&](size_t index) {
    const Image& image = cp.images()[index];
    std::vector<Measurement>& out = per_image[index];
    // Groups of this image: (mount frame, target frame or -1) -> points and pixels per target.
    struct Group {
      std::vector<std::vector<Eigen::Vector3d>> points;
      std::vector<std::vector<Eigen::Vector2d>> pixels;
    };
    std::map<std::pair<int, int>, Group> groups;
    for (int v = image.first_view; v < image.end_view; ++v) {
      const TargetView& view = cp.views()[v];
      const Target& t = cell.targets[view.target];
      const bool known_offset = t.mount_from_target.has_value();
      Group& g =
          groups[{view.target_chain.mount.index(), known_offset ? -1 : view.target_chain.frame.index()}];
      std::vector<Eigen::Vector3d> points;
      std::vector<Eigen::Vector2d> pixels;
      for (int i = view.first; i < view.end; ++i) {
        if (!dropped.empty() && dropped[i]) continue;
        const Eigen::Vector3d& p = cp.PointInTarget(i);
        points.push_back(known_offset ? *t.mount_from_target * p : p);
        pixels.emplace_back(cp.observations()[i].u_px, cp.observations()[i].v_px);
      }
      if (points.empty()) continue;
      g.points.push_back(points);
      g.pixels.push_back(pixels);
    }
    const Camera& cam = cell.cameras[image.camera];
    for (const auto& [key, g] : groups) {
      if (g.points.empty()) continue;
      const double max_rms = std::max(opt.min_pnp_rms_px, opt.pnp_rms_sigmas * cam.pixel_noise_px);
      const auto solutions = SolveGroupPnp(cam.intrinsics, max_rms, g.points, g.pixels, opt);
      if (solutions.empty()) continue;
      Measurement m;
      m.snapshot = image.snapshot;
      m.camera = image.camera;
      m.camera_chain = cp.CameraChain(image.camera, image.snapshot);
      m.group_mount = FrameId(key.first);
      if (key.second >= 0) m.group_target = FrameId(key.second);
      for (const auto& s : solutions) m.camera_from_group.push_back(s.first);
      size_t n = 0;
      for (const auto& p : g.points) n += p.size();
      const size_t stride = std::max<size_t>(1, n / kCheckPoints);
      size_t k = 0;
      for (size_t t = 0; t < g.points.size(); ++t)
        for (size_t i = 0; i < g.points[t].size(); ++i, ++k)
          if (k % stride == 0)
            m.check_points.push_back(g.points[t][i]), m.check_pixels.push_back(g.pixels[t][i]);
      out.push_back(m);
    }
  };
  ParallelFor(per_image.size(), opt.threads, measure);
  std::vector<Measurement> out;
  for (std::vector<Measurement>& m : per_image) out.insert(out.end(), m.begin(), m.end());
  return out;
}

namespace {

// Pose of a frame that is known; the world is the identity. One frame may be supposed known for a moment
// (Supposing), to see what a measurement would then say of another.
class Known {
 public:
  explicit Known(std::vector<std::optional<Pose>>* poses) : poses_(poses) {}
  bool Has(FrameId f) const {
    if (f.IsWorld()) return true;
    for (const auto& s : supposed_)
      if (s.first == f) return true;
    return (*poses_)[f.index()].has_value();
  }
  Pose Get(FrameId f) const {
    if (f.IsWorld()) return Pose::Identity();
    for (const auto& s : supposed_)
      if (s.first == f) return s.second;
    CHECK((*poses_)[f.index()].has_value());
    return *(*poses_)[f.index()];
  }
  Pose GetOrIdentity(const std::optional<FrameId>& f) const { return f ? Get(*f) : Pose::Identity(); }
  void Set(FrameId f, const Pose& p) { (*poses_)[f.index()] = p; }
  Known Supposing(FrameId f, const Pose& p) const {
    Known k = *this;
    k.supposed_.emplace_back(f, p);
    return k;
  }

 private:
  std::vector<std::optional<Pose>>* poses_;
  std::vector<std::pair<FrameId, Pose>> supposed_;  // at most two
};

// The frames of a measurement that are not known yet.
std::vector<FrameId> UnknownFrames(const Measurement& m, const Known& known) {
  std::vector<FrameId> unknown;
  for (const std::optional<FrameId>& f :
       {std::optional<FrameId>(m.camera_chain.frame), std::optional<FrameId>(m.group_mount), m.group_target})
    if (f && !known.Has(*f)) unknown.push_back(*f);
  return unknown;
}

// What a measurement with exactly one unknown frame `u` says of it: one pose per PnP solution.
std::vector<Pose> VoteOf(const Measurement& m, FrameId u, const Known& known) {
  std::vector<Pose> alternatives;
  const Pose world_from_camera_mount = known.Get(m.camera_chain.mount);
  for (const Pose& camera_from_group : m.camera_from_group) {
    if (u == m.camera_chain.frame) {
      alternatives.push_back(world_from_camera_mount.Inverse() * known.Get(m.group_mount) *
                             known.GetOrIdentity(m.group_target) * camera_from_group.Inverse());
    } else if (u == m.group_mount) {
      alternatives.push_back(world_from_camera_mount * known.Get(m.camera_chain.frame) * camera_from_group *
                             known.GetOrIdentity(m.group_target).Inverse());
    } else {
      alternatives.push_back(known.Get(m.group_mount).Inverse() * world_from_camera_mount *
                             known.Get(m.camera_chain.frame) * camera_from_group);
    }
  }
  return alternatives;
}

// One measurement's vote for a frame: its alternatives (at most one of which is right: the planar PnP
// ambiguity), made through a frame `via` that is itself ambiguous when one is named (one alternative per
// alternative of `via`, several each).
struct VoteGroup {
  const Measurement* m = nullptr;
  std::optional<FrameId> via;
  std::vector<Pose> via_alternatives;
  std::vector<Pose> alternatives;
};
using Votes = std::map<FrameId, std::vector<VoteGroup>>;

// Every measurement with exactly one unknown frame votes for it.
Votes DirectVotes(const std::vector<Measurement>& ms, const Known& known) {
  Votes votes;
  for (const Measurement& m : ms)
    if (const auto unknown = UnknownFrames(m, known); unknown.size() == 1)
      votes[unknown[0]].push_back({&m, std::nullopt, {}, VoteOf(m, unknown[0], known)});
  return votes;
}

// A frame voted for by one measurement that offers several alternatives (a board seen by one camera, far
// away or under heavy noise) cannot be told right from flipped by its own votes.
bool Ambiguous(const std::vector<VoteGroup>& v) { return v.size() == 1 && v[0].alternatives.size() > 1; }

// Votes through an ambiguous frame: a measurement whose only other unknown is that frame votes, for each of
// the frame's alternatives, with its own; so a second camera seeing the same board is found by the
// consensus over many snapshots, where one snapshot could not choose the board's flip.
Votes TwoHopVotes(const std::vector<Measurement>& ms, const Known& known, const Votes& direct) {
  Votes votes;
  for (const Measurement& m : ms) {
    const auto unknown = UnknownFrames(m, known);
    if (unknown.size() != 2) continue;
    for (int k = 0; k < 2; ++k) {
      const FrameId via = unknown[k], target = unknown[1 - k];
      const auto d = direct.find(via);
      if (d == direct.end() || !Ambiguous(d->second)) continue;
      VoteGroup g{&m, via, d->second[0].alternatives, {}};
      for (const Pose& v : g.via_alternatives)
        for (const Pose& p : VoteOf(m, target, known.Supposing(via, v))) g.alternatives.push_back(p);
      votes[target].push_back(std::move(g));
    }
  }
  return votes;
}

// How well a measurement's pixels fit when every frame of its chains is known: truncated at 1 (MSAC), 1
// meaning no better than `limit_px` RMS.
double PixelCost(const CellProblem& cp, const Measurement& m, const Known& k, const InitOptions& opt) {
  const double sigma = cp.cell().cameras[m.camera].pixel_noise_px;
  const double limit = std::max(opt.min_pnp_rms_px, opt.pnp_rms_sigmas * sigma);
  const Pose camera_from_group = (k.Get(m.camera_chain.mount) * k.Get(m.camera_chain.frame)).Inverse() *
                                 k.Get(m.group_mount) * k.GetOrIdentity(m.group_target);
  const double rms = ReprojectionRms(cp.cell().cameras[m.camera].intrinsics, camera_from_group,
                                     m.check_points, m.check_pixels);
  return std::min(1.0, std::pow(rms / limit, 2));
}

// One pose per vote group: the alternative that agrees with the consensus. The consensus is the candidate
// (any alternative of any group) under which the groups' pixels fit best: each group's measurement
// reprojected with the candidate (and the best of its `via` frame's alternatives), its cost truncated
// (MSAC). A group with one alternative gives it unchanged.
std::vector<Pose> ConsensusChoice(const CellProblem& cp,
                                  FrameId frame,
                                  const std::vector<VoteGroup>& votes,
                                  const Known& known,
                                  const InitOptions& opt) {
  std::vector<const Pose*> candidates;
  for (const auto& g : votes)
    for (const Pose& p : g.alternatives) candidates.push_back(&p);
  const size_t stride = std::max<size_t>(1, candidates.size() / opt.medoid_max_samples);
  const size_t group_stride = std::max<size_t>(1, votes.size() / opt.medoid_max_samples);
  const Pose* centre = candidates[0];
  double best_cost = 1e300;
  for (size_t c = 0; c < candidates.size(); c += stride) {
    const Known with = known.Supposing(frame, *candidates[c]);
    double cost = 0;
    for (size_t i = 0; i < votes.size(); i += group_stride) {
      const VoteGroup& g = votes[i];
      double best = g.via ? 1.0 : PixelCost(cp, *g.m, with, opt);
      for (const Pose& v : g.via_alternatives)
        best = std::min(best, PixelCost(cp, *g.m, with.Supposing(*g.via, v), opt));
      cost += best;
    }
    if (cost < best_cost) best_cost = cost, centre = candidates[c];
  }
  std::vector<Pose> chosen;
  for (const auto& g : votes) {
    size_t best = 0;
    double angle = 1e300;
    for (size_t i = 0; i < g.alternatives.size(); ++i)
      if (const double a = RotationAngle(centre->rotation.conjugate() * g.alternatives[i].rotation);
          a < angle)
        angle = a, best = i;
    chosen.push_back(g.alternatives[best]);
  }
  return chosen;
}

// Stalled: closed-form hand-eye for a camera whose frame and whose scene are both unknown; the camera with
// the most snapshots of one scene goes first (the others then follow from it by PnP votes).
bool HandEyeStep(const CellProblem& cp,
                 const std::vector<Measurement>& ms,
                 const InitOptions& opt,
                 Known* known,
                 std::ostringstream* log,
                 std::map<int, std::string>* degenerate_motion) {
  using Chain = std::pair<std::vector<Pose>, std::vector<std::vector<Pose>>>;
  int best_camera = -1;
  Chain best_chain;
  for (int c = 0; c < cp.num_cameras(); ++c) {
    if (known->Has(cp.CameraFrame(c))) continue;
    const bool arm = cp.cell().cameras[c].mount.kind == MountKind::kFlange;
    std::map<std::pair<int, int>, Chain> chains;
    for (const Measurement& m : ms) {
      if (m.camera != c) continue;
      const bool on_flange = !m.group_mount.IsWorld() && cp.frame(m.group_mount).kind == FrameKind::kFlange;
      const bool on_board = !m.group_mount.IsWorld() && cp.frame(m.group_mount).kind == FrameKind::kBoard;
      const int target_key = m.group_target ? m.group_target->index() : -1;
      if (arm) {
        // Arm camera, static scene (world or an object in one session).
        if (on_flange || on_board) continue;
        Chain& ch = chains[{m.group_mount.index(), target_key}];
        ch.first.push_back(known->Get(m.camera_chain.mount));
        ch.second.push_back(m.camera_from_group);
      } else if (on_flange && m.group_target) {
        // Fixed camera, target on the flange: flange_from_world * world_from_camera * M = flange_from_target.
        Chain& ch = chains[{-1, target_key}];
        ch.first.push_back(known->Get(m.group_mount).Inverse());
        ch.second.push_back(m.camera_from_group);
      }
    }
    for (auto& [key, ch] : chains) {
      // Motions that cannot determine a hand-eye (pure translations, one axis): refused with the reason
      // rather than solved into a value that is free along a direction.
      const std::string degenerate = DegenerateMotion(ch.first);
      if (!degenerate.empty()) {
        degenerate_motion->emplace(c, degenerate);
        continue;
      }
      if (static_cast<int>(ch.first.size()) >= opt.min_hand_eye_snapshots &&
          ch.first.size() > best_chain.first.size())
        best_chain = ch, best_camera = c;
    }
  }
  Pose x;
  if (best_camera < 0 || !RansacHandEye(best_chain.first, best_chain.second, &x, opt)) return false;
  const FrameId frame = cp.CameraFrame(best_camera);
  known->Set(frame, x);
  *log << cp.frame(frame).name << ": closed-form hand-eye (RANSAC) from " << best_chain.first.size()
       << " snapshots\n";
  return true;
}

// Frames joined by views: a view ties together every frame of its two chains. A set of frames is connected to
// the world when one of them is known in the world (a flange pose, a fixed or guessed global camera, a world
// target's known offset); a frame outside every such set cannot be located, whatever the data.
class Connectivity {
 public:
  Connectivity(const CellProblem& cp, const std::vector<std::optional<Pose>>& given)
      : parent_(cp.num_frames()), anchored_(cp.num_frames(), false) {
    for (size_t i = 0; i < parent_.size(); ++i) parent_[i] = static_cast<int>(i);
    for (const TargetView& v : cp.views()) {
      const FrameId frames[4] = {v.camera_chain.mount, v.camera_chain.frame, v.target_chain.mount,
                                 v.target_chain.frame};
      for (const FrameId& f : frames)
        if (!f.IsWorld()) Join(f, v.camera_chain.frame);
    }
    for (int i = 0; i < cp.num_frames(); ++i) {
      const FrameInfo& f = cp.frame(FrameId(i));
      if (given[i] && (f.kind == FrameKind::kFlange || f.parent.kind == MountKind::kWorld))
        anchored_[Find(FrameId(i))] = true;
    }
  }
  bool ToWorld(FrameId f) { return f.IsWorld() || anchored_[Find(f)]; }

 private:
  int Find(FrameId f) {
    int x = f.index();
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void Join(FrameId a, FrameId b) { parent_[Find(a)] = Find(b); }
  std::vector<int> parent_;
  std::vector<char> anchored_;  // per set root
};

std::string WhyUndetermined(
    const FrameInfo& f, int seen_snapshots, int usable_snapshots, int min_snapshots, bool connected) {
  if (!connected && f.kind == FrameKind::kCamera)
    return f.name +
           " is not connected to world: it sees no target whose pose is known or can be found (add views of "
           "a "
           "target on the flange or one that another calibrated camera sees)";
  if (connected && f.kind == FrameKind::kCamera && seen_snapshots < min_snapshots)
    return f.name + " is not determined: it has " + std::to_string(seen_snapshots) +
           " snapshot(s); a fixed camera whose targets' poses are unknown needs a target on the flange "
           "seen in at least " +
           std::to_string(min_snapshots) + " snapshots with robot rotations about two non-parallel axes";
  if (connected && f.kind == FrameKind::kCamera && usable_snapshots < min_snapshots)
    return f.name + " could not be located: its points fit a target pose (PnP) in only " +
           std::to_string(usable_snapshots) + " of its " + std::to_string(seen_snapshots) +
           " snapshots (check the targets' layouts and the camera's intrinsics)";
  if (connected && f.kind == FrameKind::kCamera)
    return f.name +
           " could not be located: its views connect it to the world, but too few of them agree on one pose "
           "(" +
           std::to_string(usable_snapshots) +
           " usable snapshot(s); check the robot's pose conventions in cell.yaml robot.poses, the targets' "
           "layouts and the camera's intrinsics)";
  switch (f.kind) {
    case FrameKind::kHandEye:
      return "the hand-eye transform of " + f.name +
             " is not determined: it needs a static target seen in at least 3 snapshots with robot rotations "
             "about two non-parallel axes, or a target whose pose other cameras determine (it has " +
             std::to_string(usable_snapshots) + " usable snapshot(s))";
    case FrameKind::kTarget:
      return f.name + " (on " + f.parent.ToString() +
             ") is not determined: no camera whose pose is known sees it";
    case FrameKind::kObject:
      return f.name + " is not determined: no camera whose pose is known sees any of its targets";
    default:
      return f.name + " is not determined: no camera whose pose is known sees it";
  }
}

}  // namespace

std::vector<Pose> Initialization::Poses() const {
  std::vector<Pose> out;
  for (const auto& p : poses) {
    CHECK(p.has_value()) << "an undetermined frame";
    out.push_back(*p);
  }
  return out;
}

Initialization Initialize(const CellProblem& cp, const std::vector<char>& dropped, const InitOptions& opt) {
  std::vector<std::optional<Pose>> given(cp.num_frames());
  for (int i = 0; i < cp.num_frames(); ++i) given[i] = cp.frame(FrameId(i)).given;
  std::vector<PnpMeasurement> measurements = MeasureImages(cp, dropped, opt);
  Initialization init = InitializeFrom(cp, measurements, std::move(given), opt);
  init.measurements = std::move(measurements);
  return init;
}

Initialization InitializeFrom(const CellProblem& cp,
                              const std::vector<PnpMeasurement>& ms,
                              std::vector<std::optional<Pose>> given,
                              const InitOptions& opt) {
  Initialization init;
  Connectivity connectivity(cp, given);
  init.poses = std::move(given);
  Known known(&init.poses);
  std::ostringstream log;
  std::map<int, std::string> degenerate_motion;  // per camera: why its robot motions determine no hand-eye
  auto set_from = [&](const Votes& votes, const char* how) {
    for (const auto& [frame, v] : votes) {
      known.Set(frame, RobustAveragePose(ConsensusChoice(cp, frame, v, known, opt), opt));
      log << cp.frame(frame).name << ": averaged " << v.size() << how << "\n";
    }
  };
  for (int round = 0; round < 1000; ++round) {
    Votes direct = DirectVotes(ms, known);
    if (direct.empty()) {
      if (!HandEyeStep(cp, ms, opt, &known, &log, &degenerate_motion)) break;
      continue;
    }
    // Frames the votes determine go first. Where only ambiguous ones are left, a frame seen through them by
    // at least two measurements is found by their consensus before any of them is guessed.
    Votes determined;
    for (auto& [frame, v] : direct)
      if (!Ambiguous(v)) determined[frame] = std::move(v);
    if (!determined.empty()) {
      set_from(determined, " PnP votes");
      continue;
    }
    // One at a time, the best supported first: its views then determine the frames it shares with the
    // known ones, and the next frame has more to go on.
    const Votes through = TwoHopVotes(ms, known, direct);
    auto most = through.end();
    for (auto it = through.begin(); it != through.end(); ++it)
      if (it->second.size() >= 2 && (most == through.end() || it->second.size() > most->second.size()))
        most = it;
    if (most != through.end()) {
      set_from(Votes{*most}, " PnP votes through ambiguous frames");
      continue;
    }
    set_from(direct, " PnP votes (one view, the best solution)");
  }
  init.log = log.str();
  // What is still unknown, and why.
  std::vector<int> snapshots_seen(cp.num_cameras(), 0);
  for (const Measurement& m : ms) ++snapshots_seen[m.camera];
  std::vector<std::set<int>> snapshots_imaged(cp.num_cameras());
  for (const Image& image : cp.images()) snapshots_imaged[image.camera].insert(image.snapshot);
  for (int i = 0; i < cp.num_frames(); ++i) {
    const FrameInfo& f = cp.frame(FrameId(i));
    if (!init.poses[i] && f.camera >= 0 && degenerate_motion.count(f.camera) &&
        (f.kind == FrameKind::kHandEye || f.kind == FrameKind::kCamera))
      init.undetermined.push_back((f.kind == FrameKind::kHandEye ? "the hand-eye transform of " : "") +
                                  f.name + " is not determined: " + degenerate_motion.at(f.camera));
    else if (!init.poses[i])
      init.undetermined.push_back(
          WhyUndetermined(f, f.camera >= 0 ? static_cast<int>(snapshots_imaged[f.camera].size()) : 0,
                          f.camera >= 0 ? snapshots_seen[f.camera] : 0, opt.min_hand_eye_snapshots,
                          connectivity.ToWorld(FrameId(i))));
  }
  return init;
}

}  // namespace cellcal
