// Implementation of the clock model (see clock_offsets.h): which views move with their camera's offset, the
// boards' snapshots in time order, and a target's twist from its neighbours.
#include "solver/clock_offsets.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <set>

#include "solver/covariance.h"
#include "solver/residual_structure.h"

namespace cellcal {

std::optional<ClockModel> ClockModelOf(const CellProblem& cp, const SolveOptions& opt) {
  if (opt.clock_offsets == SolveOptions::ClockOffsets::kOff ||
      opt.formulation == SolveOptions::Formulation::kReference)
    return std::nullopt;
  const auto& snapshots = cp.dataset().snapshots;
  const bool timed =
      !snapshots.empty() &&
      std::all_of(snapshots.begin(), snapshots.end(), [](const Snapshot& s) { return s.time_s.has_value(); });
  if (!timed && opt.clock_offsets == SolveOptions::ClockOffsets::kAuto) return std::nullopt;
  ClockModel m;
  m.by_index = !timed;
  for (const Snapshot& s : snapshots) m.time_s.push_back(timed ? *s.time_s : s.id);
  m.view.assign(cp.views().size(), 0);
  std::set<int> cameras;
  for (int v : SharedErrorViews(cp)) {
    const TargetView& view = cp.views()[v];
    if (cp.cell().targets[view.target].mount.kind != MountKind::kBoard) continue;
    m.view[v] = 1;
    cameras.insert(cp.images()[view.image].camera);
  }
  if (cameras.size() < 2) return std::nullopt;
  m.reference = *cameras.begin();
  m.cameras.assign(std::next(cameras.begin()), cameras.end());
  m.board_snapshots.resize(cp.cell().boards.size());
  for (size_t b = 0; b < cp.cell().boards.size(); ++b) {
    for (int k = 0; k < cp.num_snapshots(); ++k)
      if (cp.BoardFrame(static_cast<int>(b), k)) m.board_snapshots[b].push_back(k);
    std::stable_sort(m.board_snapshots[b].begin(), m.board_snapshots[b].end(),
                     [&](int a, int c) { return m.time_s[a] < m.time_s[c]; });
  }
  return m;
}

std::optional<TargetMotion> TargetTwist(const CellProblem& cp,
                                        const ClockModel& m,
                                        const std::vector<Pose>& poses,
                                        int v) {
  const TargetView& view = cp.views()[v];
  const int k = cp.images()[view.image].snapshot;
  const int board = cp.MountIndex(cp.cell().targets[view.target].mount);
  if (board < 0) return std::nullopt;
  const std::vector<int>& order = m.board_snapshots[board];
  const auto at = std::find(order.begin(), order.end(), k);
  if (at == order.end() || order.size() < 2) return std::nullopt;
  // The board's usual interval: the median gap of its sequence.
  std::vector<double> gaps;
  for (size_t i = 1; i < order.size(); ++i) gaps.push_back(m.time_s[order[i]] - m.time_s[order[i - 1]]);
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  const double usual = gaps[gaps.size() / 2];
  if (!(usual > 0)) return std::nullopt;
  // Up to two neighbours on each side, each within 2.5 usual intervals of the last: the polynomial through
  // them and the view's own pose (the origin of the target frame at its snapshot) gives the twist and its
  // rate (a finite difference of two neighbours alone is 2 % slow for a board turning 0.34 rad per interval).
  const Pose here_inverse = WorldFrom(view.target_chain, poses).Inverse();
  std::vector<double> tau = {0.0};
  std::vector<Vector6d> y = {Vector6d::Zero()};
  auto take = [&](auto begin, auto end, int step) {
    double last = 0;
    for (auto it = begin; it != end && std::abs(it - begin) < 2; it += step) {
      const double t = (m.time_s[*it] - m.time_s[k]) / usual;
      if (!(std::abs(t - last) > 0) || std::abs(t - last) > 2.5) break;
      tau.push_back(t),
          y.push_back(LogPose(here_inverse * WorldFrom(cp.TargetChain(view.target, *it), poses)));
      last = t;
    }
  };
  if (at != order.begin()) take(std::make_reverse_iterator(at), order.rend(), 1);
  take(std::next(at), order.end(), 1);
  const int n = static_cast<int>(tau.size());
  if (n < 2) return std::nullopt;
  Eigen::MatrixXd vandermonde(n, n), values(n, 6);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) vandermonde(r, c) = std::pow(tau[r], c);
    values.row(r) = y[r].transpose();
  }
  const Eigen::MatrixXd coefficients = vandermonde.colPivHouseholderQr().solve(values);
  TargetMotion out;
  out.twist = coefficients.row(1).transpose() / usual;
  if (n >= 3) out.rate = 2.0 * coefficients.row(2).transpose() / (usual * usual);
  return out;
}

std::vector<ClockOffsetEstimate> ClockOffsetEstimates(const CellProblem& cp,
                                                      const ParameterTable& values,
                                                      const CovarianceReport* cov) {
  SolveOptions on;
  on.clock_offsets = SolveOptions::ClockOffsets::kOn;
  const auto model = ClockModelOf(cp, on);
  std::vector<ClockOffsetEstimate> out;
  if (!model) return out;
  std::vector<double> gaps;
  for (const std::vector<int>& order : model->board_snapshots)
    for (size_t i = 1; i < order.size(); ++i)
      gaps.push_back(model->time_s[order[i]] - model->time_s[order[i - 1]]);
  std::sort(gaps.begin(), gaps.end());
  std::vector<int> cameras = {model->reference};
  cameras.insert(cameras.end(), model->cameras.begin(), model->cameras.end());
  for (int c : cameras) {
    const auto block = values.Find(kClockOffsetKind, c);
    if (!block) continue;
    ClockOffsetEstimate e;
    e.camera = c, e.reference = model->reference, e.by_index = model->by_index;
    e.offset = values.data(*block)[0];
    e.line_time = values.data(*block)[1];
    e.sigma = e.line_time_sigma = std::numeric_limits<double>::quiet_NaN();
    if (const ParameterCovariance* p = cov ? cov->Find(kClockOffsetKind, c) : nullptr) {
      e.sigma = std::sqrt(std::max(0.0, p->covariance(0, 0)));
      e.line_time_sigma = std::sqrt(std::max(0.0, p->covariance(1, 1)));
    }
    e.interval = gaps.empty() ? 0.0 : gaps[gaps.size() / 2];
    out.push_back(e);
  }
  return out;
}

}  // namespace cellcal
