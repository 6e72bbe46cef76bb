// The noise learned from the data within a solve (see learn_noise.h): variance-component steps with
// re-solves between them until the estimates settle; groups whose estimate falls to zero held at their
// declared value; then the groups the data confirm held and the others estimated again.
#include "solver/learn_noise.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "solver/families/families.h"
#include "solver/normal_equations.h"
#include "solver/problem_builder.h"
#include "solver/variance_components.h"

namespace cellcal {
namespace {

// Which groups are held at their declared value, and what the data said of each when it was free.
struct HeldGroups {
  std::vector<char> held;
  std::map<int, NoiseGroupEstimate> when_free;
  void Hold(const NoiseGroupEstimate& free_estimate, int group) {
    held[group] = 1;
    when_free[group] = free_estimate;
  }
  bool AllHeld(const std::vector<NoiseGroupEstimate>& estimates) const {
    return std::all_of(estimates.begin(), estimates.end(),
                       [&](const NoiseGroupEstimate& g) { return held[g.group] != 0; });
  }
};

// A group whose estimate heads for zero (the likelihood's maximum on its boundary: the data cannot tell its
// noise from the others') loses its redundancy on the way; it keeps its declared value from then on, and
// reports its last estimate, instead of restarting from the declared value and falling again step after step.
// True when one was held.
bool HoldCollapsed(const std::vector<NoiseGroupEstimate>& previous,
                   const std::vector<NoiseGroupEstimate>& estimates,
                   HeldGroups* groups) {
  bool collapsed = false;
  for (const NoiseGroupEstimate& g : estimates) {
    if (groups->held[g.group] || g.estimable) continue;
    for (const NoiseGroupEstimate& p : previous)
      if (p.group == g.group && p.estimable && p.used < p.declared) {
        groups->Hold(p, g.group);
        collapsed = true;
        VLOG(1) << g.name << " lost its redundancy on the way down: held at its declared value";
      }
  }
  return collapsed;
}

void LogStep(const SolveState& s, const HeldGroups& groups) {
  if (!VLOG_IS_ON(1)) return;
  for (const NoiseGroupEstimate& g : s.result.noise_estimates)
    VLOG(1) << "variance step " << s.result.variance_iterations << " " << g.name << ": estimated "
            << g.estimated << " used " << g.used << " oblique " << g.oblique_px << " redundancy "
            << g.redundancy << (groups.held[g.group] ? " (held)" : "");
}

// A group whose estimate lies within one of its own sigmas of its declared value, and would still lie there
// where the iteration is heading, is held now rather than once every group has settled: on the paper cell the
// robot's translation creeps towards its fixed point at a ratio of about 0.93 per step, and is held at its
// declared value at the end either way (15 steps before, 7 now; every frame the same to 8e-6 of its sigma on
// the regression cases). Where it is heading: from its last three steps (log sigma), three times the
// geometric remainder of the last step at their ratio q, taken only where 0 < q < 0.8 (a steady approach).
// The held group reports its estimate at the step it was held.
class EarlyHolds {
 public:
  // Holds them, their noise set to the declared value for the solve that follows (the answer is solved under
  // the noise it reports as used). Returns whether any group was held.
  bool Step(const std::vector<NoiseGroupEstimate>& estimates,
            const BuiltProblem& built,
            const NoiseModel& declared,
            HeldGroups* groups,
            NoiseModel* noise) {
    bool held = false;
    for (const NoiseGroupEstimate& e : estimates) {
      std::vector<double>& x = history_[e.group];
      if (groups->held[e.group] || !e.estimable || !(e.estimated > 0)) {
        x.clear();
        continue;
      }
      x.push_back(std::log(e.estimated));
      if (x.size() < 3 || !Near(e.estimated, e)) continue;
      const double d1 = x[x.size() - 2] - x[x.size() - 3], d2 = x.back() - x[x.size() - 2];
      const double q = d1 != 0 ? d2 / d1 : -1.0;
      if (!(q > 0 && q < 0.8)) continue;
      NoiseGroupEstimate heading = e;
      heading.estimated = std::exp(x.back() + 3.0 * d2 * q / (1.0 - q));
      if (!Near(heading.estimated, e)) continue;
      VLOG(1) << e.name << ": confirms its declared value at " << e.estimated << " and where it is heading ("
              << heading.estimated << "): held";
      groups->Hold(e, e.group);
      SetDeclared(built.groups[e.group], declared, noise);
      held = true;
    }
    return held;
  }

 private:
  // As a held group's step sets it: a factor of 1, or a camera's declared sigma without an oblique part.
  static void SetDeclared(const NoiseGroup& g, const NoiseModel& declared, NoiseModel* noise) {
    if (g.model == NoiseGroup::Model::kFactor) {
      g.apply(1.0, declared, noise);
      return;
    }
    CameraNoise& n = noise->cameras[g.camera];
    const double sigma = g.declared_sigma(declared);
    if (g.kind == NoiseGroupKind::kCameraStaticScenes)
      n.static_persistent_px = sigma, n.static_oblique_px = 0.0;
    else
      n.image_px = sigma, n.oblique_px = 0.0;
  }
  // Within one of the estimate's own sigmas of the declared value: far inside the confirming band.
  static bool Near(double sigma, const NoiseGroupEstimate& e) {
    return e.estimated_sigma > 0 && std::abs(sigma - e.declared) <= e.estimated_sigma && ConfirmsDeclared(e);
  }
  std::map<int, std::vector<double>> history_;  // per group: log of its estimate after each step
};

// Every group not held estimated until the estimates settle (or the step cap), a re-solve after each step.
// `warm`: the noise is already near its estimate (learned on a subset), so the first step may find it
// settled.
void VarianceIterations(SolveState* s, HeldGroups* groups, bool warm) {
  const VarianceOptions& opt = s->options.variance;
  EarlyHolds early;
  SolveOptions between = s->plain;
  if (opt.iterations_between_steps > 0) between.max_iterations = opt.iterations_between_steps;
  bool partial = false;  // the last re-solve stopped before convergence
  s->kept_normal.reset();
  for (int it = 0; it < opt.max_steps && s->usable(); ++it) {
    // The analysis problem and its normal equations are freed before the solve builds its own.
    auto built =
        std::make_unique<BuiltProblem>(BuildProblem(s->problem, s->plain, s->noise, &s->values, s->dropped));
    auto normal = std::make_shared<NormalEquations>(s->problem, built.get(), &s->values,
                                                    s->options.eigen_threshold, s->options.threads);
    if (!normal->observable()) break;  // refused by Finish, with the reason
    const std::vector<NoiseGroupEstimate> previous = s->result.noise_estimates;
    const NoiseModel before = s->noise;
    VarianceStep step = EstimateVarianceComponents(*built, *normal, s->declared, opt,
                                                   {groups->held, false, s->without_oblique}, &s->noise);
    s->without_oblique.insert(step.oblique_dropped.begin(), step.oblique_dropped.end());
    // Settled: the step is a small fraction of the estimates' own uncertainty, or of the variance.
    const bool settled = (it > 0 || warm) && (step.max_change < opt.settle_relative ||
                                              step.max_change_in_sigmas < opt.settle_sigmas);
    s->result.noise_estimates = std::move(step.estimates);
    // The last step's estimates carry their sigmas from the Helmert matrix (the same step again).
    if (settled || it == opt.max_steps - 1) {
      s->noise = before;
      s->result.noise_estimates =
          EstimateVarianceComponents(*built, *normal, s->declared, opt,
                                     {groups->held, true, s->without_oblique}, &s->noise)
              .estimates;
    }
    const bool collapsed = it > 0 && HoldCollapsed(previous, s->result.noise_estimates, groups);
    ++s->result.variance_iterations;
    LogStep(*s, *groups);
    if (settled && !collapsed) {
      if (!partial)
        s->kept_normal = SolveState::KeptNormal{normal, built->in_problem, s->values, before, s->dropped};
      break;
    }
    if (!settled && opt.early_holds)
      early.Step(s->result.noise_estimates, *built, s->declared, groups, &s->noise);
    normal.reset();
    built.reset();
    s->Solve(between, s->noise, "plain", "variance components");
    partial = opt.iterations_between_steps > 0;
    // Every group held at its declared value: that solve is the answer, nothing is left to estimate.
    if (groups->AllHeld(s->result.noise_estimates)) break;
  }
  if (partial && s->usable()) s->Solve(s->plain, s->noise, "plain", "variance components");
}

// Every group not held estimated until the estimates settle; then the groups whose declared value the data
// confirm go back to it, and the others are estimated again with those held, until no more is confirmed (the
// held set only grows, but for `retest`: groups held by an earlier decision on fewer data, tested again on
// these, released once where these refute their declared value). A held group reports what the data said of
// it when free.
void Learn(SolveState* s, HeldGroups* groups, bool warm, std::vector<char> retest) {
  for (bool more = true; more && s->usable();) {
    VarianceIterations(s, groups, warm);
    more = false;
    for (const NoiseGroupEstimate& g : s->result.noise_estimates) {
      const bool again = g.group < static_cast<int>(retest.size()) && retest[g.group];
      if (again) {
        retest[g.group] = 0;
        if (ConfirmsDeclared(g)) {
          groups->Hold(g, g.group);  // what these data say of it
        } else {
          VLOG(1) << g.name
                  << ": every observation refutes the declared value the subset confirmed: released";
          groups->held[g.group] = 0;
          groups->when_free.erase(g.group);
          more = true;
        }
        continue;
      }
      if (groups->held[g.group] || !ConfirmsDeclared(g)) continue;
      groups->Hold(g, g.group);
      more = true;
    }
  }
  for (NoiseGroupEstimate& g : s->result.noise_estimates) {
    const auto f = groups->when_free.find(g.group);
    if (f == groups->when_free.end()) continue;
    g.estimated = f->second.estimated, g.estimated_sigma = f->second.estimated_sigma;
    g.redundancy = f->second.redundancy;
  }
}

}  // namespace

void LearnNoise(SolveState* s) {
  MeasureFrameNoise(s->problem, s->dropped, &s->noise);
  HeldGroups groups;
  groups.held.assign(RegisterNoiseGroups(s->problem, s->plain).size(), 0);
  Learn(s, &groups, false, {});
}

// The subset's held groups start held and are tested again on every observation (one normal-equation pass
// where every group was held).
void RefineNoise(SolveState* s) {
  MeasureFrameNoise(s->problem, s->dropped, &s->noise);
  HeldGroups groups;
  groups.held.assign(RegisterNoiseGroups(s->problem, s->plain).size(), 0);
  for (const NoiseGroupEstimate& g : s->result.noise_estimates)
    if (g.agrees_with_declared) groups.Hold(g, g.group);
  Learn(s, &groups, true, groups.held);
}

}  // namespace cellcal
