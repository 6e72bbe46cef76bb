// Implementation of the automatic initialisation (see initialize.h).
#include "solver/initialize.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <set>
#include <sstream>

#include "solver/closed_form.h"

namespace cellcal {
namespace {

// One PnP measurement: camera c at snapshot k sees a group, either one target whose offset is unknown, or all
// targets of one mount whose offsets are known (CAD or fixed), solved together.
struct Measurement {
  int snapshot = 0;  // index
  int camera = 0;
  std::string camera_mount;  // "" (world) or flange@ID
  std::string camera_frame;  // camera/NAME
  std::string group_mount;   // "" (world), flange@ID, object/O@S, board/B@ID
  std::string group_target;  // target/NAME for a single target of unknown offset, "" for a mount group
  std::vector<Pose> camera_from_group;  // PnP solutions, best first
  double rms_px = 0;
};

double ReprojectionRms(const CameraIntrinsics& in,
                       const Pose& camera_from_group,
                       const std::vector<Eigen::Vector3d>& obj,
                       const std::vector<Eigen::Vector2d>& img) {
  double sum = 0;
  for (size_t i = 0; i < obj.size(); ++i) {
    Eigen::Vector2d uv;
    if (!Project(in, camera_from_group * obj[i], &uv)) return 1e9;
    sum += (uv - img[i]).squaredNorm();
  }
  return std::sqrt(sum / obj.size());
}

Pose FromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat r, t;
  rvec.convertTo(r, CV_64F);
  tvec.convertTo(t, CV_64F);
  return Pose(QuaternionFromRotationVector({r.at<double>(0), r.at<double>(1), r.at<double>(2)}),
              Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
}

}  // namespace

// PnP solutions (camera_from_group), best first; both IPPE solutions of a planar group when the second is
// plausible.
std::vector<std::pair<Pose, double>> SolvePnp(const CameraIntrinsics& in,
                                              const std::vector<Eigen::Vector3d>& obj,
                                              const std::vector<Eigen::Vector2d>& img) {
  std::vector<std::pair<Pose, double>> out;
  if (obj.size() < 4) return out;
  std::vector<cv::Point3d> op;
  std::vector<cv::Point2d> ip;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : obj) c += p;
  c /= obj.size();
  Eigen::MatrixXd centred(3, obj.size());
  for (size_t i = 0; i < obj.size(); ++i) {
    op.emplace_back(obj[i].x(), obj[i].y(), obj[i].z());
    ip.emplace_back(img[i].x(), img[i].y());
    centred.col(i) = obj[i] - c;
  }
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixXd>(centred).singularValues();
  const bool planar = sv[2] < 1e-4 * sv[0];
  const cv::Matx33d k(in.fx_px, 0, in.cx_px, 0, in.fy_px, in.cy_px, 0, 0, 1);
  const cv::Mat dist(in.distortion, true);
  // One method alone fails on some inputs (SQPnP on a few non-coplanar points under strong distortion, for
  // one): take the candidates of several and keep the best after refinement.
  std::vector<cv::Mat> rvecs, tvecs;
  const std::vector<int> methods =
      planar ? std::vector<int>{cv::SOLVEPNP_IPPE, cv::SOLVEPNP_ITERATIVE}
             : std::vector<int>{cv::SOLVEPNP_SQPNP, cv::SOLVEPNP_EPNP, cv::SOLVEPNP_ITERATIVE};
  for (int method : methods) {
    std::vector<cv::Mat> r, t;
    try {
      cv::solvePnPGeneric(op, ip, k, dist, r, t, false, static_cast<cv::SolvePnPMethod>(method));
      for (size_t i = 0; i < r.size(); ++i) cv::solvePnPRefineLM(op, ip, k, dist, r[i], t[i]);
    } catch (const cv::Exception&) {
      continue;
    }
    rvecs.insert(rvecs.end(), r.begin(), r.end());
    tvecs.insert(tvecs.end(), t.begin(), t.end());
  }
  for (size_t i = 0; i < rvecs.size(); ++i) {
    const Pose pose = FromRvecTvec(rvecs[i], tvecs[i]);
    bool in_front = true;
    for (const auto& p : obj) in_front = in_front && (pose * p).z() > 0;
    if (in_front) out.emplace_back(pose, ReprojectionRms(in, pose, obj, img));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  // The same minimum found by several methods counts once.
  std::vector<std::pair<Pose, double>> distinct;
  for (const auto& c : out) {
    bool dup = false;
    for (const auto& e : distinct)
      dup = dup || (RotationAngle(e.first.rotation.conjugate() * c.first.rotation) < DegToRad(0.5) &&
                    (e.first.translation - c.first.translation).norm() <
                        1e-3 * std::max(1.0, e.first.translation.norm()));
    if (!dup) distinct.push_back(c);
  }
  out.swap(distinct);
  // Keep the planar flip only while it explains the pixels nearly as well.
  if (out.size() > 1 && out[1].second > 3.0 * out[0].second + 1.0) out.resize(1);
  return out;
}

namespace {

// PnP of a group of targets with known offsets (points in the group frame, per target). All points together
// when they agree; otherwise (a swapped id, a bad corner) the largest consistent set of targets, found by
// trying each target's own solutions. Solutions whose RMS exceeds `max_rms_px` are refused.
std::vector<std::pair<Pose, double>> SolveGroupPnp(const CameraIntrinsics& in,
                                                   double max_rms_px,
                                                   const std::vector<std::vector<Eigen::Vector3d>>& obj,
                                                   const std::vector<std::vector<Eigen::Vector2d>>& img) {
  std::vector<Eigen::Vector3d> all_obj;
  std::vector<Eigen::Vector2d> all_img;
  for (size_t t = 0; t < obj.size(); ++t) {
    all_obj.insert(all_obj.end(), obj[t].begin(), obj[t].end());
    all_img.insert(all_img.end(), img[t].begin(), img[t].end());
  }
  auto good = [&](std::vector<std::pair<Pose, double>> s) {
    while (!s.empty() && s.back().second > max_rms_px) s.pop_back();
    return s;
  };
  auto sols = good(SolvePnp(in, all_obj, all_img));
  if (!sols.empty() || obj.size() < 2) return sols;
  size_t best_count = 0;
  std::vector<size_t> best_set;
  for (size_t t = 0; t < obj.size(); ++t)
    for (const auto& cand : SolvePnp(in, obj[t], img[t])) {
      std::vector<size_t> set;
      size_t count = 0;
      for (size_t u = 0; u < obj.size(); ++u)
        if (ReprojectionRms(in, cand.first, obj[u], img[u]) < max_rms_px)
          set.push_back(u), count += obj[u].size();
      if (count > best_count) best_count = count, best_set = set;
    }
  if (best_count < 4) return {};
  std::vector<Eigen::Vector3d> in_obj;
  std::vector<Eigen::Vector2d> in_img;
  for (size_t u : best_set) {
    in_obj.insert(in_obj.end(), obj[u].begin(), obj[u].end());
    in_img.insert(in_img.end(), img[u].begin(), img[u].end());
  }
  return good(SolvePnp(in, in_obj, in_img));
}

std::vector<Measurement> Measure(const Dataset& d, const std::vector<bool>& dropped) {
  const Cell& cell = d.cell;
  std::vector<std::map<int, Eigen::Vector3d>> points(cell.targets.size());
  for (size_t t = 0; t < cell.targets.size(); ++t)
    for (const auto& p : cell.targets[t].geometry.Points()) points[t][p.id] = p.position_m;
  struct Key {
    int snapshot, camera;
    std::string group;
    bool operator<(const Key& o) const {
      return std::tie(snapshot, camera, group) < std::tie(o.snapshot, o.camera, o.group);
    }
  };
  struct Group {
    std::map<int, std::vector<Eigen::Vector3d>> obj;  // per target
    std::map<int, std::vector<Eigen::Vector2d>> img;
    std::string mount, target;
  };
  std::map<Key, Group> groups;
  for (size_t i = 0; i < d.observations.size(); ++i) {
    if (!dropped.empty() && dropped[i]) continue;
    const Observation& o = d.observations[i];
    const Target& t = cell.targets[o.target];
    const bool known_offset = t.mount_from_target.has_value();
    const std::string mount = MountFrameName(t.mount, d, o.snapshot);
    Group& g =
        groups[{o.snapshot, o.camera, known_offset ? "mount:" + t.mount.ToString() : "target:" + t.name}];
    g.mount = mount;
    g.target = known_offset ? "" : TargetFrameName(t.name);
    const Eigen::Vector3d p = points[o.target].at(o.point);
    g.obj[o.target].push_back(known_offset ? *t.mount_from_target * p : p);
    g.img[o.target].emplace_back(o.u_px, o.v_px);
  }
  std::vector<Measurement> out;
  for (const auto& [key, g] : groups) {
    const Camera& cam = cell.cameras[key.camera];
    std::vector<std::vector<Eigen::Vector3d>> obj;
    std::vector<std::vector<Eigen::Vector2d>> img;
    for (const auto& [t, v] : g.obj) obj.push_back(v), img.push_back(g.img.at(t));
    // Initial poses need not be exact: accept what explains the pixels to a few pixels.
    const auto sols = SolveGroupPnp(cam.intrinsics, std::max(3.0, 6.0 * cam.pixel_noise_px), obj, img);
    if (sols.empty()) continue;
    Measurement m;
    m.snapshot = key.snapshot;
    m.camera = key.camera;
    m.camera_mount = MountFrameName(cam.mount, d, key.snapshot);
    m.camera_frame = CameraFrameName(cam.name);
    m.group_mount = g.mount;
    m.group_target = g.target;
    for (const auto& s : sols) m.camera_from_group.push_back(s.first);
    m.rms_px = sols[0].second;
    out.push_back(m);
  }
  return out;
}

}  // namespace

// One closed-form hand-eye solve: base_from_gripper[i] * X * cam_from_target[i] = const (OpenCV's methods;
// the one whose implied constant is most consistent wins). False when none gives a finite answer.
bool ClosedFormHandEye(const std::vector<Pose>& base_from_gripper,
                       const std::vector<Pose>& camera_from_target,
                       Pose* x) {
  std::vector<cv::Mat> rg, tg, rc, tc;
  // Some of OpenCV's methods use every pair of motions: an even subsample of 40 is plenty for a first value.
  const size_t stride = std::max<size_t>(1, base_from_gripper.size() / 40);
  for (size_t i = 0; i < base_from_gripper.size(); i += stride) {
    cv::Mat r(3, 3, CV_64F), t(3, 1, CV_64F), r2(3, 3, CV_64F), t2(3, 1, CV_64F);
    const Eigen::Matrix3d a = base_from_gripper[i].rotation.toRotationMatrix(),
                          b = camera_from_target[i].rotation.toRotationMatrix();
    for (int u = 0; u < 3; ++u) {
      for (int v = 0; v < 3; ++v) r.at<double>(u, v) = a(u, v), r2.at<double>(u, v) = b(u, v);
      t.at<double>(u) = base_from_gripper[i].translation[u];
      t2.at<double>(u) = camera_from_target[i].translation[u];
    }
    rg.push_back(r), tg.push_back(t), rc.push_back(r2), tc.push_back(t2);
  }
  double best_spread = 1e300;
  bool found = false;
  for (auto method : {cv::CALIB_HAND_EYE_PARK, cv::CALIB_HAND_EYE_DANIILIDIS, cv::CALIB_HAND_EYE_HORAUD,
                      cv::CALIB_HAND_EYE_TSAI}) {
    cv::Mat r, t;
    try {
      cv::calibrateHandEye(rg, tg, rc, tc, r, t, method);
    } catch (const cv::Exception&) {
      continue;
    }
    if (r.empty() || !cv::checkRange(r) || !cv::checkRange(t)) continue;
    Eigen::Matrix3d rm;
    for (int u = 0; u < 3; ++u)
      for (int v = 0; v < 3; ++v) rm(u, v) = r.at<double>(u, v);
    const Pose cand(rm, Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
    std::vector<Pose> implied;
    for (size_t i = 0; i < base_from_gripper.size(); i += stride)
      implied.push_back(base_from_gripper[i] * cand * camera_from_target[i]);
    const Pose mean = RobustAveragePose(implied);
    double spread = 0;
    for (const Pose& p : implied)
      spread += (p.translation - mean.translation).squaredNorm() +
                0.01 * std::pow(RotationAngle(p.rotation.conjugate() * mean.rotation), 2);
    if (spread < best_spread) best_spread = spread, *x = cand, found = true;
  }
  return found;
}

namespace {

// Hand-eye robust to outliers and planar flips: RANSAC over triples of snapshots (each with any of its PnP
// solutions), scored by how many snapshots the implied constant explains within 2 degrees and 1 cm, refitted
// on the inliers with each snapshot's most consistent solution. Deterministic (fixed seed).
bool SolveHandEye(const std::vector<Pose>& base_from_gripper,
                  const std::vector<std::vector<Pose>>& camera_from_target,
                  Pose* x) {
  const size_t n = base_from_gripper.size();
  if (n < 3) return false;
  auto inliers_of = [&](const Pose& cand, std::vector<Pose>* chosen) {
    // The implied constant of each snapshot's best solution, and the snapshots that agree with their median.
    std::vector<Pose> implied;
    for (size_t i = 0; i < n; ++i) implied.push_back(base_from_gripper[i] * cand * camera_from_target[i][0]);
    const Pose centre = RobustAveragePose(implied);
    std::vector<size_t> in;
    chosen->clear();
    for (size_t i = 0; i < n; ++i) {
      double best = 1e300;
      Pose pick;
      for (const Pose& m : camera_from_target[i]) {
        const Pose c = base_from_gripper[i] * cand * m;
        const double rot = RotationAngle(c.rotation.conjugate() * centre.rotation),
                     tr = (c.translation - centre.translation).norm();
        const double score = rot / DegToRad(2.0) + tr / 0.01;
        if (score < best) best = score, pick = m;
      }
      chosen->push_back(pick);
      if (best < 2.0) in.push_back(i);
    }
    return in;
  };
  uint64_t state = 0x2545F4914F6CDD1DULL;
  auto next = [&]() {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return state;
  };
  std::vector<size_t> best_in;
  std::vector<Pose> best_chosen;
  const int trials = n <= 8 ? 300 : 200;
  for (int trial = -1; trial < trials; ++trial) {
    std::vector<Pose> a, b;
    if (trial < 0) {
      for (size_t i = 0; i < n; ++i) a.push_back(base_from_gripper[i]), b.push_back(camera_from_target[i][0]);
    } else {
      std::set<size_t> pick;
      while (pick.size() < 3) pick.insert(next() % n);
      for (size_t i : pick)
        a.push_back(base_from_gripper[i]),
            b.push_back(camera_from_target[i][next() % camera_from_target[i].size()]);
    }
    Pose cand;
    if (!ClosedFormHandEye(a, b, &cand)) continue;
    std::vector<Pose> chosen;
    const auto in = inliers_of(cand, &chosen);
    if (in.size() > best_in.size()) best_in = in, best_chosen = chosen, *x = cand;
    if (best_in.size() == n) break;
  }
  if (best_in.size() < 3) return false;
  std::vector<Pose> a, b;
  for (size_t i : best_in) a.push_back(base_from_gripper[i]), b.push_back(best_chosen[i]);
  Pose refit;
  if (ClosedFormHandEye(a, b, &refit)) *x = refit;
  return true;
}

Pose Get(const std::map<std::string, Pose>& known, const std::string& name) {
  if (name.empty()) return Pose::Identity();
  return known.at(name);
}

}  // namespace

Pose RobustAveragePose(const std::vector<Pose>& samples) {
  if (samples.empty()) return Pose::Identity();
  if (samples.size() == 1) return samples[0];
  // Medoid of rotations (subsampled for large sets: the medoid of 200 is as good a centre).
  const size_t n = samples.size(), stride = std::max<size_t>(1, n / 200);
  size_t best = 0;
  double best_cost = 1e300;
  for (size_t i = 0; i < n; i += stride) {
    double cost = 0;
    for (size_t j = 0; j < n; j += stride)
      cost += RotationAngle(samples[i].rotation.conjugate() * samples[j].rotation);
    if (cost < best_cost) best_cost = cost, best = i;
  }
  const Eigen::Quaterniond centre = samples[best].rotation;
  std::vector<double> angles;
  for (const Pose& s : samples) angles.push_back(RotationAngle(centre.conjugate() * s.rotation));
  // Inlier scales from the closer quarter of the samples, so that up to about half may be outliers.
  std::vector<double> sorted = angles;
  std::nth_element(sorted.begin(), sorted.begin() + n / 4, sorted.end());
  const double rot_limit = std::max(4.0 * sorted[n / 4], DegToRad(2.0));
  std::vector<size_t> inliers;
  for (size_t i = 0; i < n; ++i)
    if (angles[i] <= rot_limit) inliers.push_back(i);
  // Translation: component-wise median of the rotation inliers, then the samples near it.
  Eigen::Vector3d median;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> v;
    for (size_t i : inliers) v.push_back(samples[i].translation[a]);
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    median[a] = v[v.size() / 2];
  }
  std::vector<double> dist;
  for (size_t i : inliers) dist.push_back((samples[i].translation - median).norm());
  std::vector<double> ds = dist;
  std::nth_element(ds.begin(), ds.begin() + ds.size() / 4, ds.end());
  const double t_limit = std::max(4.0 * ds[ds.size() / 4], 0.005);
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (size_t j = 0; j < inliers.size(); ++j) {
    if (dist[j] > t_limit) continue;
    Eigen::Quaterniond q = samples[inliers[j]].rotation;
    if (q.coeffs().dot(centre.coeffs()) < 0) q.coeffs() *= -1;
    q_sum += q.coeffs();
    t_sum += samples[inliers[j]].translation;
    ++count;
  }
  if (count == 0) return Pose(centre, median);
  Eigen::Quaterniond q;
  q.coeffs() = q_sum.normalized();
  return Pose(q, t_sum / count);
}

std::vector<FrameInfo> UnknownFrames(const Dataset& d) {
  const Cell& cell = d.cell;
  std::vector<FrameInfo> out;
  for (const Camera& c : cell.cameras)
    out.push_back({CameraFrameName(c.name),
                   c.mount.kind == MountKind::kFlange ? FrameKind::kHandEye : FrameKind::kCamera,
                   c.mount.ToString(), c.fixed, false});
  // A target nothing observes has nothing to estimate: it is left out (cellcal validate warns about it).
  std::vector<bool> observed(cell.targets.size(), false);
  for (const Observation& o : d.observations) observed[o.target] = true;
  for (size_t t = 0; t < cell.targets.size(); ++t)
    if (observed[t])
      out.push_back({TargetFrameName(cell.targets[t].name), FrameKind::kTarget,
                     cell.targets[t].mount.ToString(), cell.targets[t].prior == OffsetPrior::kFixed, false});
  std::set<std::string> objects, boards;
  std::set<int> flanges;
  for (const Observation& o : d.observations) {
    const Snapshot& s = d.snapshots[o.snapshot];
    for (const Mount& m : {cell.cameras[o.camera].mount, cell.targets[o.target].mount}) {
      if (m.kind == MountKind::kObject) objects.insert(ObjectFrameName(m.name, cell.sessions[s.session]));
      if (m.kind == MountKind::kBoard) boards.insert(BoardFrameName(m.name, s.id));
    }
  }
  for (const std::string& o : objects) out.push_back({o, FrameKind::kObject, "world", false, false});
  if (cell.robot.present) {
    const bool exact = cell.robot.noise_translation_m == 0 && cell.robot.noise_rotation_rad == 0;
    for (const Snapshot& s : d.snapshots)
      out.push_back({FlangeFrameName(s.id), FrameKind::kFlange, "world", exact, true});
  }
  for (const std::string& b : boards) out.push_back({b, FrameKind::kBoard, "world", false, true});
  return out;
}

Initialization Initialize(const Dataset& d, const std::vector<bool>& dropped) {
  const Cell& cell = d.cell;
  Initialization init;
  auto& known = init.poses;
  for (const Snapshot& s : d.snapshots)
    if (s.measured_world_from_flange) known[FlangeFrameName(s.id)] = *s.measured_world_from_flange;
  for (const Camera& c : cell.cameras)
    if (c.mount_from_camera) known[CameraFrameName(c.name)] = *c.mount_from_camera;
  for (const Target& t : cell.targets)
    if (t.mount_from_target) known[TargetFrameName(t.name)] = *t.mount_from_target;

  const std::vector<Measurement> ms = Measure(d, dropped);
  std::ostringstream log;
  for (int round = 0; round < 1000; ++round) {
    // Greedy step: every measurement with exactly one unknown frame votes for it.
    std::map<std::string, std::vector<Pose>> votes;
    for (const Measurement& m : ms) {
      std::vector<std::string> unknown;
      for (const std::string& f : {m.camera_frame, m.group_mount, m.group_target})
        if (!f.empty() && !known.count(f)) unknown.push_back(f);
      if (unknown.size() != 1) continue;
      const std::string& u = unknown[0];
      for (const Pose& mcg : m.camera_from_group) {
        const Pose lc = Get(known, m.camera_mount);
        if (u == m.camera_frame) {
          votes[u].push_back(lc.Inverse() * Get(known, m.group_mount) * Get(known, m.group_target) *
                             mcg.Inverse());
        } else if (u == m.group_mount) {
          votes[u].push_back(lc * Get(known, m.camera_frame) * mcg * Get(known, m.group_target).Inverse());
        } else {
          votes[u].push_back(Get(known, m.group_mount).Inverse() * lc * Get(known, m.camera_frame) * mcg);
        }
      }
    }
    if (!votes.empty()) {
      for (const auto& [name, v] : votes) {
        known[name] = RobustAveragePose(v);
        log << name << ": averaged " << v.size() << " PnP votes\n";
      }
      continue;
    }
    // Stalled: closed-form hand-eye for a camera whose frame and whose scene are both unknown; the camera
    // with the most snapshots of one scene goes first (the others then follow from it by PnP votes).
    bool progress = false;
    using Chain = std::pair<std::vector<Pose>, std::vector<std::vector<Pose>>>;
    std::string best_camera;
    Chain best_chain;
    for (size_t c = 0; c < cell.cameras.size(); ++c) {
      const Camera& cam = cell.cameras[c];
      const std::string cf = CameraFrameName(cam.name);
      if (known.count(cf)) continue;
      std::map<std::string, Chain> chains;
      for (const Measurement& m : ms) {
        if (m.camera != static_cast<int>(c)) continue;
        if (cam.mount.kind == MountKind::kFlange) {
          // Arm camera, static scene (world or an object in one session).
          if (m.group_mount.rfind("flange@", 0) == 0 || m.group_mount.rfind("board/", 0) == 0) continue;
          auto& ch = chains[m.group_mount + "|" + m.group_target];
          ch.first.push_back(known.at(m.camera_mount));
          ch.second.push_back(m.camera_from_group);
        } else if (m.group_mount.rfind("flange@", 0) == 0 && !m.group_target.empty()) {
          // Fixed camera, target on the flange: flange_from_world * world_from_camera * M =
          // flange_from_target.
          auto& ch = chains[m.group_target];
          ch.first.push_back(known.at(m.group_mount).Inverse());
          ch.second.push_back(m.camera_from_group);
        }
      }
      for (auto& [key, ch] : chains)
        if (ch.first.size() >= 3 && ch.first.size() > best_chain.first.size())
          best_chain = ch, best_camera = cf;
    }
    Pose x;
    if (!best_camera.empty() && SolveHandEye(best_chain.first, best_chain.second, &x)) {
      known[best_camera] = x;
      log << best_camera << ": closed-form hand-eye (RANSAC) from " << best_chain.first.size()
          << " snapshots\n";
      progress = true;
    }
    if (!progress) break;
  }
  init.log.push_back(log.str());

  // What is still unknown, and why.
  std::map<std::string, int> snapshots_seen;  // camera frame -> snapshots with measurements
  for (const Measurement& m : ms) snapshots_seen[m.camera_frame]++;
  for (const FrameInfo& f : UnknownFrames(d)) {
    if (known.count(f.name)) continue;
    std::string why;
    switch (f.kind) {
      case FrameKind::kHandEye:
        why = "the hand-eye transform of " + f.name +
              " is not determined: it needs a static target seen in at least 3 snapshots " +
              "with robot rotations about two non-parallel axes, or a target whose pose other cameras "
              "determine (it has " +
              std::to_string(snapshots_seen[f.name]) + " usable snapshot(s))";
        break;
      case FrameKind::kCamera:
        why = f.name +
              " is not connected to world: it sees no target whose pose is known or can be found (add views "
              "of a target " +
              "on the flange or one that another calibrated camera sees)";
        break;
      case FrameKind::kTarget:
        why = f.name + " (on " + f.parent + ") is not determined: no camera whose pose is known sees it";
        break;
      case FrameKind::kObject:
        why = f.name + " is not determined: no camera whose pose is known sees any of its targets";
        break;
      default:
        why = f.name + " is not determined: no camera whose pose is known sees it";
    }
    init.undetermined.push_back(why);
  }
  return init;
}

}  // namespace cellcal

namespace cellcal {

Pose MeanPose(const std::vector<Pose>& samples) {
  if (samples.empty()) return Pose::Identity();
  Eigen::Vector4d q = Eigen::Vector4d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const Pose& s : samples) {
    Eigen::Vector4d c = s.rotation.coeffs();
    if (c.dot(samples[0].rotation.coeffs()) < 0) c = -c;
    q += c;
    t += s.translation;
  }
  Eigen::Quaterniond mean;
  mean.coeffs() = q.normalized();
  return Pose(mean, t / static_cast<double>(samples.size()));
}

}  // namespace cellcal

#include "solver/frame_poses.h"

namespace cellcal {

int HarmonizeChessboardOrder(Dataset* d) {
  const Initialization init = Initialize(*d);
  if (!init.undetermined.empty()) return 0;
  FrameSet frames;
  for (const FrameInfo& f : UnknownFrames(*d)) {
    auto it = init.poses.find(f.name);
    if (it == init.poses.end()) return 0;
    frames.frames.push_back({f.name, f.kind, f.parent, it->second, std::nullopt});
  }
  const FramePoses poses(*d, frames);
  int relabelled = 0;
  const size_t n = d->observations.size();
  for (size_t i = 0; i < n;) {
    size_t j = i;
    const Observation& first = d->observations[i];
    while (j < n && d->observations[j].snapshot == first.snapshot &&
           d->observations[j].camera == first.camera && d->observations[j].target == first.target)
      ++j;
    const TargetGeometry& g = d->cell.targets[first.target].geometry;
    if (g.kind == TargetKind::kChessboard) {
      const auto pts = g.Points();
      const int count = static_cast<int>(pts.size());
      const Pose camera_from_target = poses.WorldFromCamera(first.camera, first.snapshot).Inverse() *
                                      poses.WorldFromTarget(first.target, first.snapshot);
      const CameraIntrinsics& in = d->cell.cameras[first.camera].intrinsics;
      double as_is = 0, reversed = 0;
      for (size_t k = i; k < j; ++k) {
        const Observation& o = d->observations[k];
        Eigen::Vector2d a, b;
        const Eigen::Vector2d uv(o.u_px, o.v_px);
        as_is +=
            Project(in, camera_from_target * pts[o.point].position_m, &a) ? (a - uv).squaredNorm() : 1e12;
        reversed += Project(in, camera_from_target * pts[count - 1 - o.point].position_m, &b)
                        ? (b - uv).squaredNorm()
                        : 1e12;
      }
      if (reversed * 9 < as_is) {
        for (size_t k = i; k < j; ++k) d->observations[k].point = count - 1 - d->observations[k].point;
        std::sort(d->observations.begin() + i, d->observations.begin() + j,
                  [](const Observation& a, const Observation& b) { return a.point < b.point; });
        ++relabelled;
      }
    }
    i = j;
  }
  return relabelled;
}

}  // namespace cellcal
