// Implementation of the weight of dropped sets (see drop_influence.h).
#include "solver/drop_influence.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "solver/normal_equations.h"
#include "solver/problem_builder.h"

namespace cellcal {
namespace {

struct Shift {
  double sigmas = 0;
  std::string moved;
};

// Every dropped point evaluated once at the solution: each set's shift is then one Gauss-Newton step with
// the gradient of its rows alone and the information of the points kept (the answer's normal equations, which
// the solve built; to first order the same as with the set's own information added, which changes the step
// at second order).
class TakenBack {
 public:
  TakenBack(const SolveResult& r, int threads, std::shared_ptr<NormalEquations> at_answer)
      : problem_(*r.problem), normal_(std::move(at_answer)) {
    SolveOptions plain = r.options;
    plain.loss = SolveOptions::Loss::kNone;
    plain.threads = threads;
    values_ = RegisterUnknowns(problem_, plain, r.poses, r.intrinsics, &r.parameters);
    if (normal_ && r.options.loss == SolveOptions::Loss::kNone) {
      normal_->Rebind(&values_);
    } else {
      BuiltProblem kept = BuildProblem(problem_, plain, r.noise, &values_, r.dropped);
      normal_ = std::make_shared<NormalEquations>(problem_, &kept, &values_, plain.eigen_threshold, threads);
    }
    std::vector<char> only_dropped(r.dropped.size());
    for (size_t i = 0; i < only_dropped.size(); ++i) only_dropped[i] = r.dropped[i] ? 0 : 1;
    built_ = BuildProblem(problem_, plain, r.noise, &values_, only_dropped);
    dropped_ = normal_->RowsOf(&built_);
  }
  bool observable() const { return normal_->observable(); }

  // The static estimates' largest shift, in their sigmas, when the observations marked in `back` are taken
  // back under a Cauchy loss of scale `scale` (in sigmas of the whitened residual).
  Shift ShiftOf(const std::vector<char>& back, double scale) const {
    const ceres::CRSMatrix& J = dropped_.jacobian;
    const std::vector<double>& e = dropped_.residuals;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(J.num_cols);
    for (size_t b = 0; b < built_.rows.size(); ++b) {
      const BlockRows& rows = built_.rows[b];
      for (size_t p = 0; p < rows.points.size(); ++p) {
        if (std::none_of(rows.points[p].begin(), rows.points[p].end(), [&](int o) { return back[o] != 0; }))
          continue;
        const int first = dropped_.block_rows[b] + 2 * static_cast<int>(p);
        // Cauchy's IRLS weight 1 / (1 + s / c^2) on the point's two rows.
        const double w = 1.0 / (1.0 + (e[first] * e[first] + e[first + 1] * e[first + 1]) / (scale * scale));
        for (int row = first; row < first + 2; ++row)
          for (int k = J.rows[row]; k < J.rows[row + 1]; ++k) g[J.cols[k]] += w * J.values[k] * e[row];
      }
    }
    const Eigen::VectorXd step = normal_->StaticStep(g);
    const Eigen::MatrixXd& sigma = normal_->StaticCovariance();
    Shift out;
    for (const CovarianceBlock& b : normal_->statics()) {
      const Eigen::VectorXd d = b.to_report * step.segment(b.column, b.tangent);
      const Eigen::MatrixXd c =
          b.to_report * sigma.block(b.column, b.column, b.tangent, b.tangent) * b.to_report.transpose();
      for (int i = 0; i < d.size(); ++i) {
        if (!(c(i, i) > 0)) continue;
        const double k = std::abs(d[i]) / std::sqrt(c(i, i));
        if (k > out.sigmas) out.sigmas = k, out.moved = b.label + "." + b.RowName(i);
      }
    }
    return out;
  }

 private:
  const CellProblem& problem_;
  std::shared_ptr<NormalEquations> normal_;  // the information of the kept points
  ParameterTable values_;
  BuiltProblem built_;  // the dropped points
  NormalEquations::Rows dropped_;
};

// Mean distance of the observations from the image centre, as a fraction of the half diagonal.
double MeanEdgeRadius(const CellProblem& cp, const std::vector<int>& observations) {
  double sum = 0;
  for (int i : observations) {
    const Observation& o = cp.observations()[i];
    const CameraIntrinsics& k = cp.cell().cameras[o.camera].intrinsics;
    const double hx = 0.5 * k.width_px, hy = 0.5 * k.height_px;
    sum += std::hypot(o.u_px - hx, o.v_px - hy) / std::hypot(hx, hy);
  }
  return observations.empty() ? 0.0 : sum / observations.size();
}

}  // namespace

std::string DropInfluenceOptions::Check() const {
  if (!(misfit_shift_sigmas > 0)) return "misfit_shift_sigmas must be > 0";
  if (max_sets < 0) return "max_sets must be >= 0";
  return "";
}

int DropInfluence::misfits() const {
  return static_cast<int>(
      std::count_if(sets.begin(), sets.end(), [](const DroppedSet& s) { return s.misfit; }));
}

DropInfluence WeighDrops(const SolveResult& r,
                         const DropInfluenceOptions& opt,
                         std::shared_ptr<NormalEquations> at_answer) {
  DropInfluence out;
  if (!r.problem || std::none_of(r.dropped.begin(), r.dropped.end(), [](char d) { return d != 0; }))
    return out;
  const CellProblem& cp = *r.problem;
  const double scale = r.options.outlier_sigma > 0 ? r.options.outlier_sigma : 5.0;
  const TakenBack taken_back(r, opt.threads, std::move(at_answer));
  if (!taken_back.observable()) {
    out.note = "not weighed: the problem without the dropped points is not observable";
    return out;
  }
  out.weighed = true;
  const Shift all = taken_back.ShiftOf(r.dropped, scale);
  out.all_shift_sigmas = all.sigmas, out.all_moved = all.moved;
  // One image at a time, the largest sets first.
  std::map<std::pair<int, int>, std::vector<int>> by_image;  // (snapshot, camera) -> observations
  for (int i = 0; i < cp.num_observations(); ++i)
    if (r.dropped[i]) by_image[{cp.observations()[i].snapshot, cp.observations()[i].camera}].push_back(i);
  std::map<std::pair<int, int>, int> seen;  // every observation of the image
  for (const Observation& o : cp.observations()) ++seen[{o.snapshot, o.camera}];
  std::vector<std::pair<std::pair<int, int>, std::vector<int>>> sets(by_image.begin(), by_image.end());
  std::stable_sort(sets.begin(), sets.end(),
                   [](const auto& a, const auto& b) { return a.second.size() > b.second.size(); });
  for (size_t k = 0; k < sets.size(); ++k) {
    if (static_cast<int>(k) >= opt.max_sets) {
      out.sets_not_weighed = static_cast<int>(sets.size() - k);
      break;
    }
    std::vector<char> back(cp.num_observations(), 0);
    for (int o : sets[k].second) back[o] = 1;
    const Shift s = taken_back.ShiftOf(back, scale);
    DroppedSet d;
    d.snapshot_id = cp.dataset().snapshots[sets[k].first.first].id;
    d.camera = cp.cell().cameras[sets[k].first.second].name;
    d.points = static_cast<int>(sets[k].second.size());
    d.shift_sigmas = s.sigmas, d.moved = s.moved;
    d.misfit = s.sigmas > opt.misfit_shift_sigmas;
    d.whole_image = static_cast<int>(sets[k].second.size()) == seen[sets[k].first];
    d.at_edge = MeanEdgeRadius(cp, sets[k].second) > kEdgeRadius;
    out.sets.push_back(d);
  }
  return out;
}

}  // namespace cellcal
