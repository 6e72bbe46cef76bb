// Implementation of the model check (see model_check.h).
#include "solver/model_check.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "problems/statistics.h"
#include "solver/families/families.h"
#include "solver/normal_equations.h"
#include "solver/problem_builder.h"

namespace cellcal {
namespace {

constexpr double kRelativeEigen = 1e-9;  // directions of the test the data do not determine

// The pseudo-inverse of a symmetric positive semi-definite matrix over the directions its unit-diagonal
// scaling determines, and their number.
Eigen::MatrixXd PseudoInverse(const Eigen::MatrixXd& v, int* rank) {
  const Eigen::VectorXd d = v.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(d.asDiagonal() * v * d.asDiagonal());
  const Eigen::VectorXd& l = es.eigenvalues();
  const double lmax = std::max(l.maxCoeff(), 1e-300);
  Eigen::VectorXd inverse = Eigen::VectorXd::Zero(l.size());
  *rank = 0;
  for (int i = 0; i < l.size(); ++i)
    if (l[i] > kRelativeEigen * lmax) inverse[i] = 1.0 / l[i], ++*rank;
  return d.asDiagonal() * es.eigenvectors() * inverse.asDiagonal() * es.eigenvectors().transpose() *
         d.asDiagonal();
}

// "fx -17.6 px, fy -17.5 px, cx +0.3 px, cy -0.2 px, k1 +0.0012": the pixel entries and the distortion
// coefficient that moves most in its own sigma (`sigma`, ambient), where that is beyond 3 (a poorly
// determined coefficient's shift says nothing).
std::string DescribeIntrinsicsShift(const CovarianceBlock& b,
                                    const Eigen::VectorXd& shift,
                                    const Eigen::VectorXd& sigma) {
  std::string out;
  char part[64];
  for (int i = 0; i < 4 && i < shift.size(); ++i) {
    if (shift[i] == 0) continue;
    std::snprintf(part, sizeof(part), "%s%s %+.1f px", out.empty() ? "" : ", ", b.RowName(i).c_str(),
                  shift[i]);
    out += part;
  }
  int largest = -1;
  double most = 3.0;
  for (int i = 4; i < shift.size(); ++i)
    if (shift[i] != 0 && sigma[i] > 0 && std::abs(shift[i]) / sigma[i] > most)
      largest = i, most = std::abs(shift[i]) / sigma[i];
  if (largest >= 0) {
    std::snprintf(part, sizeof(part), "%s%s %+.2g", out.empty() ? "" : ", ", b.RowName(largest).c_str(),
                  shift[largest]);
    out += part;
  }
  return out;
}

// The shift `step` (tangent, static columns) makes in every static pose, against its reported sigma.
std::vector<FrameShift> FrameShifts(const std::vector<CovarianceBlock>& statics,
                                    const Eigen::VectorXd& step,
                                    const CovarianceReport& covariance) {
  std::vector<FrameShift> out;
  for (const CovarianceBlock& b : statics) {
    if (!b.pose) continue;
    const BlockCovariance* reported = covariance.Find(b.frame);
    if (!reported) continue;
    const Vector6d d = b.to_report * step.segment(b.column, b.tangent);
    out.push_back(ShiftInSigmas(reported->name, d, reported->covariance));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const FrameShift& a, const FrameShift& b) { return a.sigmas > b.sigmas; });
  return out;
}

constexpr int kRational = 8;  // k1, k2, p1, p2, k3 and the rational terms k4, k5, k6
const std::vector<int> kRationalEntries = {9, 10, 11};  // k4-k6 in the 18-entry intrinsics block

// The dataset with every camera of fewer than 8 distortion coefficients extended to the rational model, the
// new coefficients 0 and declared exactly 0 (the model as solved is the null hypothesis).
Dataset WithRationalTerms(const Dataset& d) {
  Dataset out = d;
  for (Camera& c : out.cell.cameras) {
    const int n = static_cast<int>(c.intrinsics.distortion.size());
    if (n >= kRational) continue;
    c.intrinsics.distortion.resize(kRational, 0.0);
    if (c.intrinsics_sigma) c.intrinsics_sigma->distortion.resize(kRational, 0.0);
    if (c.intrinsics_covariance) {
      Eigen::MatrixXd padded = Eigen::MatrixXd::Zero(4 + kRational, 4 + kRational);
      padded.topLeftCorner(4 + n, 4 + n) = *c.intrinsics_covariance;
      c.intrinsics_covariance = padded;
    }
  }
  return out;
}

// The information of the intrinsics-refined problem at the solution (every lens model extended to the
// rational one), its static columns split into the solution's own (X) and the tested ones: with the
// intrinsics held, a camera's intrinsics at a time; with them refined, a camera's rational terms.
class Refined {
 public:
  Refined(const SolveResult& r, int threads) : refined_base_(r.options.refine_intrinsics) {
    problem_ = r.problem;
    for (int c = 0; c < r.problem->num_cameras(); ++c)
      refined_.push_back(RefinesIntrinsics(*r.problem, r.options, c));
    try {
      problem_ = CellProblem::Make(WithRationalTerms(r.problem->dataset()));
    } catch (const std::exception&) {
      // Kept as solved: only the models' own coefficients are tested.
    }
    for (const Camera& c : r.problem->cell().cameras)
      base_distortion_.push_back(static_cast<int>(c.intrinsics.distortion.size()));
    SolveOptions o = r.options;
    o.refine_intrinsics = true;
    o.refined_cameras.clear();
    // Held intrinsics: the data alone (the declared uncertainty enters the test); refined ones: as solved
    // (a camera held beside refined ones has no declared uncertainty, which would have refined it too).
    o.intrinsics_prior = refined_base_;
    if (!refined_base_) o.held_intrinsics.clear();
    o.held_intrinsics.erase(std::remove_if(o.held_intrinsics.begin(), o.held_intrinsics.end(),
                                           [](int h) { return h >= 9 && h <= 11; }),
                            o.held_intrinsics.end());
    o.threads = threads;
    values_ = RegisterUnknowns(*problem_, o, r.poses, r.intrinsics, &r.parameters);
    built_ = BuildProblem(*problem_, o, r.noise, &values_, r.dropped);
    normal_.emplace(*problem_, &built_, &values_, o.eigen_threshold, threads);
    const int ns = normal_->static_columns();
    for (const CovarianceBlock& b : normal_->statics())
      for (int k = 0; k < b.tangent; ++k)
        if (b.kind != kIntrinsicsKind || (refined_[b.camera] && !Moves(b, k, NewEntries(b.camera))))
          x_.push_back(b.column + k);
    // The gradient of the cost (whitened residuals) over the static columns; the solution's own columns
    // have none at convergence.
    const ceres::CRSMatrix& J = normal_->jacobian();
    const std::vector<double>& e = normal_->residuals();
    gradient_ = Eigen::VectorXd::Zero(ns);
    for (int row = 0; row < J.num_rows; ++row)
      for (int k = J.rows[row]; k < J.rows[row + 1]; ++k)
        if (J.cols[k] < ns) gradient_[J.cols[k]] += J.values[k] * e[row];
    Factor();
  }
  bool ok() const { return sxx_.info() == Eigen::Success && !x_.empty(); }
  // A block with something to test: held intrinsics, or refined ones without the rational terms.
  bool Testable(const CovarianceBlock& b) const {
    return b.kind == kIntrinsicsKind && b.tangent > 0 &&
           (!refined_[b.camera] || !NewEntries(b.camera).empty());
  }
  const std::vector<CovarianceBlock>& statics() const { return normal_->statics(); }

  // With the intrinsics held: refining a camera's focal length, then with the principal point, then every
  // coefficient of its model, then with the rational terms; with them refined, the rational terms. The
  // nested test that rejects most clearly (each at the level 0.001 / their number), else the widest; with
  // the tangent columns (absolute) it frees.
  std::pair<IntrinsicsCandidate, std::vector<int>> Test(const CovarianceBlock& b,
                                                        const CovarianceReport& covariance) const {
    std::vector<int> own;
    for (int i = 0; i < 4 + base_distortion_[b.camera]; ++i) own.push_back(i);
    std::vector<std::pair<std::string, std::vector<int>>> subsets;
    const int had = base_distortion_[b.camera];
    const std::string added = had >= 5   ? "the rational terms k4-k6"
                              : had == 4 ? "k3 and the rational terms k4-k6"
                                         : "the distortion k1-k6";
    if (refined_[b.camera]) {
      if (!NewEntries(b.camera).empty()) subsets = {{added, NewEntries(b.camera)}};
    } else {
      subsets = {{"focal length", {0, 1}}, {"focal length and principal point", {0, 1, 2, 3}}};
      subsets.push_back({"intrinsics", own});
      if (!NewEntries(b.camera).empty()) subsets.push_back({"intrinsics and " + added, {}});
    }
    std::pair<IntrinsicsCandidate, std::vector<int>> best;
    double best_ratio = -1;
    for (const auto& [model, entries] : subsets) {
      std::vector<int> columns;
      for (int t = 0; t < b.tangent; ++t)
        if (Within(b, t, entries)) columns.push_back(t);
      if (columns.empty()) continue;
      IntrinsicsCandidate c = TestColumns(b, columns, covariance);
      c.model = model;
      c.rational = model.find(added) != std::string::npos;
      c.declared_coefficients = had;
      c.refined = refined_[b.camera];
      c.threshold = c.dof > 0 ? ChiSquareQuantile(1.0 - 0.001 / subsets.size(), c.dof) : 0.0;
      c.rejected = c.dof > 0 && c.statistic > c.threshold;
      const double ratio = c.threshold > 0 ? c.statistic / c.threshold : 0.0;
      // The widest is kept unless a narrower one rejects more clearly.
      if ((c.rejected && ratio > best_ratio) || (!best.first.rejected && !c.rejected)) {
        best.first = c, best_ratio = ratio;
        best.second.clear();
        for (int t : columns) best.second.push_back(b.column + t);
      }
    }
    return best;
  }

  // Columns freed from now on (a camera whose intrinsics were rejected): the next tests are conditional on
  // them.
  void Free(const std::vector<int>& columns) {
    x_.insert(x_.end(), columns.begin(), columns.end());
    Factor();
  }

 private:
  void Factor() {
    const Eigen::MatrixXd& S = normal_->StaticInformation();
    Eigen::MatrixXd sxx(x_.size(), x_.size());
    for (size_t i = 0; i < x_.size(); ++i)
      for (size_t j = 0; j < x_.size(); ++j) sxx(i, j) = S(x_[i], x_[j]);
    sxx_.compute(sxx);
    gx_.resize(x_.size());
    for (size_t i = 0; i < x_.size(); ++i) gx_[i] = gradient_[x_[i]];
  }

  // Whether tangent column t of block b moves only `entries` of what it reports (any, when empty), or any of
  // them.
  static bool Within(const CovarianceBlock& b, int t, const std::vector<int>& entries) {
    for (int row = 0; row < b.to_report.rows(); ++row)
      if (b.to_report(row, t) != 0 && !entries.empty() &&
          std::find(entries.begin(), entries.end(), row) == entries.end())
        return false;
    return true;
  }
  static bool Moves(const CovarianceBlock& b, int t, const std::vector<int>& entries) {
    for (int row : entries)
      if (row < b.to_report.rows() && b.to_report(row, t) != 0) return true;
    return false;
  }
  // The entries the extension to the rational model added to a camera (none when it had them).
  std::vector<int> NewEntries(int camera) const {
    const int had = base_distortion_[camera];
    const int has = static_cast<int>(problem_->cell().cameras[camera].intrinsics.distortion.size());
    std::vector<int> out;
    for (int i = had; i < has; ++i) out.push_back(4 + i);
    return out;
  }

  // The score test of freeing `columns` (of the block's tangent), the camera's other entries held.
  IntrinsicsCandidate TestColumns(const CovarianceBlock& b,
                                  const std::vector<int>& columns,
                                  const CovarianceReport& covariance) const {
    const Eigen::MatrixXd& S = normal_->StaticInformation();
    const int m = static_cast<int>(columns.size());
    Eigen::MatrixXd B(x_.size(), m), Skk(m, m);
    Eigen::VectorXd g(m);
    for (int j = 0; j < m; ++j) {
      const int col = b.column + columns[j];
      for (size_t i = 0; i < x_.size(); ++i) B(i, j) = S(x_[i], col);
      for (int i = 0; i < m; ++i) Skk(i, j) = S(b.column + columns[i], col);
      g[j] = gradient_[col];
    }
    const Eigen::MatrixXd Y = sxx_.solve(B);  // d x / d k, the poses re-estimated along
    g -= Y.transpose() * gx_;                 // (the freed columns' gradient is not zero)
    // The data's information on the intrinsics with the poses and snapshots re-estimated.
    const Eigen::MatrixXd M = Skk - B.transpose() * Y;
    const Camera& camera = problem_->cell().cameras[b.camera];
    const auto declared = IntrinsicsCovariance(camera);
    IntrinsicsCandidate c;
    c.camera = camera.name;
    Eigen::MatrixXd V = M;  // the gradient's covariance if the held intrinsics are right
    Eigen::MatrixXd prior = Eigen::MatrixXd::Zero(m, m);  // the declared value's information
    if (declared) {
      // Held at a declared value with covariance Ck: the gradient also carries that value's error, and
      // refining under the prior moves them by -(M + Ck^+)^+ g (a direction declared exactly, like a
      // rational term the model did not have, is free).
      const Eigen::MatrixXd full = TangentCovariance(b, *declared);
      Eigen::MatrixXd Ck(m, m);
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) Ck(i, j) = full(columns[i], columns[j]);
      V = M + M * Ck * M;
      int rank = 0;
      if (!refined_[b.camera]) prior = PseudoInverse(Ck, &rank);
    }
    const Eigen::MatrixXd Vinv = PseudoInverse(V, &c.dof);
    int rank = 0;
    const Eigen::MatrixXd refined = PseudoInverse(M + prior, &rank);  // the refined intrinsics' covariance
    const Eigen::VectorXd dk = -refined * g;
    c.statistic = g.dot(Vinv * g);
    Eigen::VectorXd tangent = Eigen::VectorXd::Zero(b.tangent);
    Eigen::MatrixXd P = Eigen::MatrixXd::Zero(b.to_report.rows(), m);  // d ambient / d tested columns
    for (int j = 0; j < m; ++j) tangent[columns[j]] = dk[j], P.col(j) = b.to_report.col(columns[j]);
    const Eigen::VectorXd sigma = (P * refined * P.transpose()).diagonal().cwiseMax(0.0).cwiseSqrt();
    c.intrinsics_shift = DescribeIntrinsicsShift(b, b.to_report * tangent, sigma);
    const Eigen::VectorXd dx = -Y * dk;
    Eigen::VectorXd step = Eigen::VectorXd::Zero(normal_->static_columns());
    for (size_t i = 0; i < x_.size(); ++i) step[x_[i]] = dx[i];
    c.frames = FrameShifts(normal_->statics(), step, covariance);
    return c;
  }

  const bool refined_base_;
  std::vector<char> refined_;                   // per camera: refined by the solution
  std::shared_ptr<const CellProblem> problem_;  // the solution's, its lens models extended
  std::vector<int> base_distortion_;            // per camera: the coefficients as solved
  ParameterTable values_;
  BuiltProblem built_;
  std::optional<NormalEquations> normal_;
  std::vector<int> x_;  // the solution's own static columns, then those freed
  Eigen::LDLT<Eigen::MatrixXd> sxx_;
  Eigen::VectorXd gradient_, gx_;  // over the static columns; over x_
};

}  // namespace

FrameShift ShiftInSigmas(const std::string& frame, const Vector6d& d, const Matrix6d& covariance) {
  static const char* kAxes[] = {"rx", "ry", "rz", "tx", "ty", "tz"};
  FrameShift f;
  f.frame = frame;
  f.rotation_deg = d.head<3>() * RadToDeg(1.0);
  f.translation_mm = d.tail<3>() * 1e3;
  for (int i = 0; i < 6; ++i) {
    const double var = covariance(i, i);
    if (!(var > 0)) continue;
    const double k = std::abs(d[i]) / std::sqrt(var);
    if (k > f.sigmas) f.sigmas = k, f.axis = kAxes[i];
  }
  return f;
}

FrameShift ModelCheck::ModelTerm(const std::string& frame) const {
  FrameShift out;
  out.frame = frame;
  out.rotation_deg.setZero();
  out.translation_mm.setZero();
  for (const IntrinsicsCandidate& c : intrinsics) {
    if (!c.rejected) continue;
    for (const FrameShift& f : c.frames) {
      if (f.frame != frame) continue;
      out.rotation_deg = out.rotation_deg.cwiseMax(f.rotation_deg.cwiseAbs());
      out.translation_mm = out.translation_mm.cwiseMax(f.translation_mm.cwiseAbs());
      if (f.sigmas > out.sigmas) out.sigmas = f.sigmas, out.axis = f.axis;
    }
  }
  return out;
}

ModelCheck CheckModel(const SolveResult& r,
                      const CovarianceReport& covariance,
                      const ModelCheckOptions& opt) {
  ModelCheck out;
  if (!r.problem || !r.usable || !covariance.observable) {
    out.note = "not checked: no solution with a covariance";
    return out;
  }
  if (r.options.formulation == SolveOptions::Formulation::kReference) {
    out.note = "not checked: the reference formulation";
    return out;
  }
  for (int c = 0; c < r.problem->num_cameras(); ++c)
    if (r.parameters.Find(kClockOffsetKind, c)) {
      // The board's motion between snapshots enters those residuals as a twist fixed per build, so the
      // gradient is not that of the solved cost: on multi_camera_unsync the reference camera's exact
      // intrinsics were rejected in 5 of 6 seeds.
      out.note = "not checked: the cameras' clock offsets are modelled (solver.md §7.9)";
      out.note_for_user = true;
      return out;
    }
  const int snapshots = r.problem->num_snapshots();
  if (!opt.always && snapshots > opt.max_snapshots) {
    out.note = "not checked: " + std::to_string(snapshots) + " snapshots (more than " +
               std::to_string(opt.max_snapshots) + "; --model_check=on checks them)";
    out.note_for_user = true;
    return out;
  }
  Refined refined(r, opt.threads);
  if (!refined.ok()) {
    out.note = "not checked: the solution's information is singular";
    return out;
  }
  out.run = true;
  out.intrinsics_refined = r.options.refine_intrinsics;
  // The most clearly rejected camera first, the others tested again with its intrinsics free: one
  // camera's wrong intrinsics bend the shared boards and through them every other camera's fit.
  std::vector<const CovarianceBlock*> open;
  for (const CovarianceBlock& b : refined.statics())
    if (refined.Testable(b)) open.push_back(&b);
  while (!open.empty()) {
    std::vector<std::pair<IntrinsicsCandidate, std::vector<int>>> tests;
    for (const CovarianceBlock* b : open) tests.push_back(refined.Test(*b, covariance));
    size_t worst = tests.size();
    for (size_t i = 0; i < tests.size(); ++i)
      if (tests[i].first.rejected &&
          (worst == tests.size() || tests[i].first.statistic / tests[i].first.threshold >
                                        tests[worst].first.statistic / tests[worst].first.threshold))
        worst = i;
    if (worst == tests.size()) {
      for (auto& t : tests) out.intrinsics.push_back(std::move(t.first));
      break;
    }
    out.intrinsics.push_back(tests[worst].first);
    refined.Free(tests[worst].second);
    open.erase(open.begin() + worst);
  }
  return out;
}

}  // namespace cellcal
