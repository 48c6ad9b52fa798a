#pragma once
// The loop's model selection (private to loop/src), independent of what the model is: a set of
// candidate effects with one parameter each, and a function giving every condition's weighted
// residuals for a subset of them at given parameters.
//
//   fit        all parameters of a set jointly: cyclic coordinate descent (Bertsekas 1999, Nonlinear
//              Programming, sec. 2.7), each coordinate by a scan and golden-section refinement.
//   held out   leave one unit out: each unit predicted with the set fitted to the others (a unit: a
//              condition, or an SHPB test alone; stats::held_out_units).
//   interval   profile likelihood (Venzon & Moolgavkar 1988, Appl. Stat. 37, 87): the range where
//              chi2 <= chi2_min + 1 with the other parameters of the set refitted, its edges found by
//              doubling steps from the minimum and bisection until each crossing is resolved to 1e-3 of
//              its distance from the minimum. A chi2 flat at its minimum over more than 1 % of that interval (piecewise
//              constant: the fit would return a step edge) is reported as not identifiable, with the
//              range where it is flat.
//   stepwise   forward selection (Efroymson 1960; Burnham & Anderson 2002, ch. 2): from the base model,
//              rank the candidates by the share of the current residual their signature explains, fit the
//              leading ones jointly with the adopted set, adopt the best while it lowers the held-out chi2
//              by more than the significance threshold (cross-validated evidence that it predicts); stop
//              when no candidate counts (no gate on the omnibus chi2: a second effect is tried after a fit
//              within the noise, since the noise model may be wide — loop_null.cpp calibrates it); where
//              none counts, a targeted test may still adopt one (Decision::targeted).
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace crushlab::loop::select {

// Weighted residuals sqrt(w) z per held-out unit: their squares sum to the unit's chi2.
using Residuals = std::vector<std::vector<double>>;

struct Param {
  std::string name;
  double lo = 0.0, hi = 0.0;     // the fitted range (0 = off inside)
  std::vector<double> knots;     // points the scan must hold (a simulated effect's grid)
  double probe = 0.0;            // the parameter of the signature (a finite difference from 0)
  bool simulated = false;        // at most one simulated effect in a set (a second one needs joint runs)
};

struct Space {
  std::vector<Param> params;
  int conditions = 0;  // the held-out units ("conditions" of the selection)
  // Residuals of the base model with the parameters `set` (indices into params) at theta.
  std::function<Residuals(const std::vector<int>& set, const std::vector<double>& theta)> residuals;
};

// chi2 per condition, memoised by set and parameters (fits and held-out fits revisit points).
class Objective {
 public:
  explicit Objective(const Space& s) : s_(s) {}
  const std::vector<double>& per_condition(const std::vector<int>& set, const std::vector<double>& theta);
  double chi2(const std::vector<int>& set, const std::vector<double>& theta, const std::vector<int>& conds);
  const Space& space() const { return s_; }
  int evaluations() const { return evaluations_; }

 private:
  const Space& s_;
  std::map<std::string, std::vector<double>> memo_;
  int evaluations_ = 0;
};

struct Interval {
  double lo = 0.0, hi = 0.0;            // chi2 <= chi2_min + 1
  bool lo_at_limit = false, hi_at_limit = false;  // the range ends first
  bool identifiable = true;
  bool step = false;                    // chi2 jumps across a crossing: piecewise constant
  double flat_lo = 0.0, flat_hi = 0.0;  // where chi2 equals its minimum
};

// The chi2 + 1 interval of a one-dimensional function around its minimum (x0, f0) in [lo, hi].
Interval interval_1d(const std::function<double(double)>& f, double x0, double f0, double lo, double hi);

struct SetFit {
  std::vector<int> set;
  std::vector<double> theta;
  double chi2 = 0.0, chi2_held_out = 0.0, score = 0.0;
  std::vector<std::vector<double>> theta_held_out;  // per unit left out (Space::conditions)
  std::vector<Interval> intervals;                  // per parameter: profile likelihood
};

// Fits the set jointly on all conditions (start: the first guess), and held out; no intervals.
SetFit fit_set(Objective& o, const std::vector<int>& set, const std::vector<double>& start, double penalty_per_parameter);

// The in-sample fit alone (no held-out fits): theta refitted from its value by the same descent; the chi2.
double fit_in_sample(Objective& o, const std::vector<int>& set, std::vector<double>& theta);

// Profile-likelihood interval of parameter j of a fitted set.
Interval profile_interval(Objective& o, const SetFit& fit, size_t j);

struct Decision {
  double alpha = 0.01, min_improvement = 8.6, penalty_per_parameter = 2.0;
  int fit_leading = 4, max_effects = 3;
  // A targeted test beside the held-out chi2 drop (empty: none): true where the current set's residual
  // fails it and the candidate's fit passes it. Where no candidate's drop counts, the best-predicting
  // candidate that passes it and lowers the held-out chi2 by more than penalty_per_parameter (it predicts
  // better out of sample than its parameter costs: AIC) is adopted — at the first step only, where the
  // loop's null sets measure its false finds. The loop's test: a coherent shift of a group
  // (loop_verdict.cpp), which chi2 has little power against.
  std::function<bool(const SetFit& current, const SetFit& candidate)> targeted;
};

struct Try {
  int cand = 0;
  double share = 0.0;                   // share of the current chi2 a linearised fit removes
  bool fitted = false, adoptable = false;
  std::string note;                     // why not fitted or not adoptable
  SetFit fit;                           // the set with this candidate added
  Interval own;                         // this candidate's interval, the others held
};

struct Step {
  SetFit fit;                           // the adopted set after this step (step 0: the base model)
  int added = -1;
  bool by_targeted_test = false;        // adopted by Decision::targeted, its drop below min_improvement
  double p = 1.0;                       // goodness of fit: the in-sample chi2 on N - (parameters) degrees of freedom
  double p_held_out = 1.0;              // the held-out chi2 on N
  std::vector<Try> tries;               // the candidates tried at this step (step 0: none)
};

// Forward stepwise selection from the base model; dof: the informative numbers.
std::vector<Step> stepwise(Objective& o, const Decision& d, int dof);

// The largest squared change of the residuals over the given parameter values of a candidate, from the
// base model: below the significance threshold the measured conditions cannot reveal it.
double largest_signature(Objective& o, int cand, const std::vector<double>& points);

// "Not unique" (loop_verdict.cpp): at the step an effect was adopted, each other candidate that fits the
// data as well in sample — its chi2 within `margin` of the adopted one's, nearer it than the step before's,
// not fitted at 0, and not adopted itself at a later step (then both are in the answer). Pairs of
// (adopted try, alternative try), pointing into `steps`.
std::vector<std::pair<const Try*, const Try*>> as_good_alternatives(const std::vector<Step>& steps, double margin);

}  // namespace crushlab::loop::select
