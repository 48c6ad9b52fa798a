#include "loop_select.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "loop_stats.hpp"

namespace crushlab::loop::select {

namespace {

std::vector<int> all_conditions(const Space& s) {
  std::vector<int> a(s.conditions);
  std::iota(a.begin(), a.end(), 0);
  return a;
}

double span(const Param& p) { return p.hi - p.lo; }

// Coordinate descent over the parameters of `set` except `fixed` (-1: none), from theta.
double descend(Objective& o, const std::vector<int>& set, std::vector<double>& theta, const std::vector<int>& conds, int fixed) {
  const Space& s = o.space();
  double best = o.chi2(set, theta, conds);
  int free = 0;
  for (size_t j = 0; j < set.size(); ++j) free += static_cast<int>(j) != fixed;
  const int sweeps = free <= 1 ? 1 : 20;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    double moved = 0.0;
    const std::vector<double> before = theta;
    for (size_t j = 0; j < set.size(); ++j) {
      if (static_cast<int>(j) == fixed) continue;
      const Param& p = s.params[set[j]];
      std::vector<double> extra = p.knots;
      extra.push_back(theta[j]);
      std::vector<double> th = theta;
      const auto [t, v] = stats::minimise([&](double x) { th[j] = x; return o.chi2(set, th, conds); }, p.lo, p.hi, extra);
      if (v < best) {
        moved = std::max(moved, std::abs(t - theta[j]) / span(p));
        theta[j] = t;
        best = v;
      }
    }
    if (moved < 1e-6) break;
    // Pattern move (Hooke & Jeeves 1961, J. ACM 8, 212): a line search along the sweep's displacement,
    // which coordinate steps alone cross only slowly where parameters are correlated.
    if (free > 1) {
      double amax = 8.0;
      for (size_t j = 0; j < set.size(); ++j) {
        const double d = theta[j] - before[j];
        const Param& p = s.params[set[j]];
        if (d > 0.0) amax = std::min(amax, (p.hi - theta[j]) / d);
        if (d < 0.0) amax = std::min(amax, (p.lo - theta[j]) / d);
      }
      if (amax > 0.0) {
        std::vector<double> th = theta;
        const auto at = [&](double a) {
          for (size_t j = 0; j < set.size(); ++j) th[j] = theta[j] + a * (theta[j] - before[j]);
          return o.chi2(set, th, conds);
        };
        const auto [a, v] = stats::minimise(at, 0.0, amax, {});
        if (v < best) {
          for (size_t j = 0; j < set.size(); ++j) theta[j] += a * (theta[j] - before[j]);
          best = v;
        }
      }
    }
  }
  return best;
}

}  // namespace

const std::vector<double>& Objective::per_condition(const std::vector<int>& set, const std::vector<double>& theta) {
  std::string key;
  for (size_t j = 0; j < set.size(); ++j) key += fmt::format("{}:{:.17g};", set[j], theta[j]);
  auto it = memo_.find(key);
  if (it != memo_.end()) return it->second;
  ++evaluations_;
  const Residuals r = s_.residuals(set, theta);
  std::vector<double> c(r.size(), 0.0);
  for (size_t k = 0; k < r.size(); ++k)
    for (double z : r[k]) c[k] += z * z;
  return memo_.emplace(key, std::move(c)).first->second;
}

double Objective::chi2(const std::vector<int>& set, const std::vector<double>& theta, const std::vector<int>& conds) {
  const std::vector<double>& c = per_condition(set, theta);
  double sum = 0.0;
  for (int k : conds) sum += c[k];
  return sum;
}

Interval interval_1d(const std::function<double(double)>& f, double x0, double f0, double lo, double hi) {
  // Flat: within 1e-6 (chi2 units, against the +1 of the interval) plus rounding of chi2_min itself.
  const double range = hi - lo, tiny = 1e-6 + 1e-12 * std::abs(f0);
  // The edge on one side of the region where `inside` holds: doubling steps out of x0, then bisection
  // until the crossing is resolved to 1e-3 of its distance from x0. Returns the last inside point;
  // `jump` the change of f across the final bracket.
  auto edge = [&](int side, const std::function<bool(double)>& inside, bool& at_limit, double& jump) {
    double in = x0, out = x0, step = 1e-3 * range;
    for (;;) {
      double t = x0 + side * step;
      const bool last = side < 0 ? t <= lo : t >= hi;
      if (last) t = side < 0 ? lo : hi;
      if (!inside(f(t))) {
        out = t;
        break;
      }
      in = t;
      if (last) {
        at_limit = true;
        jump = 0.0;
        return in;
      }
      step *= 2.0;
    }
    for (int it = 0; it < 80 && std::abs(out - in) > std::max(1e-3 * std::abs(in - x0), 1e-10 * range); ++it) {
      const double m = 0.5 * (in + out);
      (inside(f(m)) ? in : out) = m;
    }
    jump = std::abs(f(out) - f(in));
    return in;
  };
  Interval iv;
  double jump_lo = 0.0, jump_hi = 0.0, flat_jump = 0.0;
  bool flat_limit = false;
  const auto within = [&](double v) { return v <= f0 + 1.0; };
  iv.lo = x0 <= lo ? (iv.lo_at_limit = true, lo) : edge(-1, within, iv.lo_at_limit, jump_lo);
  iv.hi = x0 >= hi ? (iv.hi_at_limit = true, hi) : edge(+1, within, iv.hi_at_limit, jump_hi);
  const auto flat = [&](double v) { return std::abs(v - f0) <= tiny; };
  iv.flat_lo = x0 <= lo ? lo : edge(-1, flat, flat_limit, flat_jump);
  iv.flat_hi = x0 >= hi ? hi : edge(+1, flat, flat_limit, flat_jump);
  // A continuous chi2 changes by ~2e-3 across a resolved crossing; one with steps by its step. A smooth
  // minimum is flat over ~1e-4 of its interval (where the change drops below the tolerance); a
  // piecewise-constant chi2 over its whole step: not identifiable when that is over 1 % of the interval
  // (the fit would return a step edge). Steps finer than that leave the interval honest.
  iv.step = jump_lo > 0.5 || jump_hi > 0.5;
  const double width = iv.hi - iv.lo, flat_width = iv.flat_hi - iv.flat_lo;
  iv.identifiable = flat_width <= std::max(0.01 * width, 1e-9 * range);
  return iv;
}

SetFit fit_set(Objective& o, const std::vector<int>& set, const std::vector<double>& start, double penalty_per_parameter) {
  const std::vector<int> all = all_conditions(o.space());
  SetFit f;
  f.set = set;
  f.theta = start;
  f.chi2 = descend(o, set, f.theta, all, -1);
  if (all.size() < 2) {  // nothing to hold out: the in-sample chi2 stands in (AIC)
    f.chi2_held_out = f.chi2;
    f.theta_held_out = {f.theta};
  } else {
    for (int k : all) {
      std::vector<int> rest;
      for (int q : all)
        if (q != k) rest.push_back(q);
      std::vector<double> t = f.theta;
      descend(o, set, t, rest, -1);
      f.theta_held_out.push_back(t);
      f.chi2_held_out += o.per_condition(set, t)[k];
    }
  }
  f.score = f.chi2_held_out + penalty_per_parameter * static_cast<double>(set.size());
  return f;
}

double fit_in_sample(Objective& o, const std::vector<int>& set, std::vector<double>& theta) {
  return descend(o, set, theta, all_conditions(o.space()), -1);
}

Interval profile_interval(Objective& o, const SetFit& fit, size_t j) {
  const Param& p = o.space().params[fit.set[j]];
  const std::vector<int> all = all_conditions(o.space());
  // Each point refits the others from the joint fit (not from the last point: the profile at t must
  // not depend on the order the edges are searched).
  auto profile = [&](double t) {
    std::vector<double> th = fit.theta;
    th[j] = t;
    if (fit.set.size() == 1) return o.chi2(fit.set, th, all);
    return descend(o, fit.set, th, all, static_cast<int>(j));
  };
  return interval_1d(profile, fit.theta[j], fit.chi2, p.lo, p.hi);
}

double largest_signature(Objective& o, int cand, const std::vector<double>& points) {
  const Residuals r0 = o.space().residuals({}, {});
  double best = 0.0;
  for (double t : points) {
    if (t == 0.0) continue;
    const Residuals r = o.space().residuals({cand}, {t});
    double d = 0.0;
    for (size_t k = 0; k < r.size(); ++k)
      for (size_t i = 0; i < r[k].size(); ++i) d += (r[k][i] - r0[k][i]) * (r[k][i] - r0[k][i]);
    best = std::max(best, d);
  }
  return best;
}

namespace {

// Share of the current chi2 a linearised fit of candidate c (added to the fitted set) removes.
double projection_share(Objective& o, const SetFit& cur, int c) {
  const Space& s = o.space();
  const Param& p = s.params[c];
  std::vector<int> set = cur.set;
  set.push_back(c);
  std::vector<double> th = cur.theta;
  th.push_back(p.probe);
  const Residuals r0 = s.residuals(cur.set, cur.theta), r1 = s.residuals(set, th);
  double rg = 0.0, gg = 0.0, chi2 = 0.0;
  for (size_t k = 0; k < r0.size(); ++k)
    for (size_t i = 0; i < r0[k].size(); ++i) {
      const double g = (r1[k][i] - r0[k][i]) / p.probe;
      rg += r0[k][i] * g, gg += g * g, chi2 += r0[k][i] * r0[k][i];
    }
  const double step = gg > 0.0 ? std::clamp(-rg / gg, p.lo, p.hi) : 0.0;
  double lin = 0.0;
  for (size_t k = 0; k < r0.size(); ++k)
    for (size_t i = 0; i < r0[k].size(); ++i) {
      const double g = (r1[k][i] - r0[k][i]) / p.probe, z = r0[k][i] + step * g;
      lin += z * z;
    }
  return chi2 > 0.0 ? std::max(0.0, 1.0 - lin / chi2) : 0.0;
}

}  // namespace

std::vector<Step> stepwise(Objective& o, const Decision& d, int dof) {
  const Space& s = o.space();
  std::vector<Step> steps(1);
  steps[0].fit = fit_set(o, {}, {}, d.penalty_per_parameter);
  steps[0].p = steps[0].p_held_out = stats::chi2_p_value(steps[0].fit.chi2, dof);
  while (static_cast<int>(steps.size()) <= std::min(d.max_effects, dof - 1)) {
    const Step& cur = steps.back();
    // No gate on the omnibus chi2: a fit within the noise may still hide an effect whose held-out
    // improvement counts (a second real effect under a wide noise model); the threshold decides.
    Step next;
    bool has_sim = false;
    for (int c : cur.fit.set) has_sim = has_sim || s.params[c].simulated;
    for (int c = 0; c < static_cast<int>(s.params.size()); ++c) {
      if (std::find(cur.fit.set.begin(), cur.fit.set.end(), c) != cur.fit.set.end()) continue;
      Try t;
      t.cand = c;
      if (has_sim && s.params[c].simulated) {
        t.note = "not tried: a second simulated effect needs joint runs";
      } else {
        t.share = projection_share(o, cur.fit, c);
      }
      next.tries.push_back(t);
    }
    std::stable_sort(next.tries.begin(), next.tries.end(), [](const Try& a, const Try& b) { return a.share > b.share; });
    int fitted = 0;
    const Try* best = nullptr;
    for (Try& t : next.tries) {
      if (!t.note.empty()) continue;
      if (fitted >= d.fit_leading) {
        t.note = fmt::format("not fitted (not among the leading {})", d.fit_leading);
        continue;
      }
      ++fitted;
      std::vector<int> set = cur.fit.set;
      set.push_back(t.cand);
      std::vector<double> start = cur.fit.theta;
      start.push_back(0.0);
      t.fit = fit_set(o, set, start, d.penalty_per_parameter);
      t.fitted = true;
      // Its own interval, the adopted parameters held: a flat or stepped chi2 cannot be adopted.
      std::vector<double> th = t.fit.theta;
      const size_t j = set.size() - 1;
      const std::vector<int> all = all_conditions(s);
      t.own = interval_1d([&](double x) { th[j] = x; return o.chi2(set, th, all); }, t.fit.theta[j], t.fit.chi2, s.params[t.cand].lo, s.params[t.cand].hi);
      t.adoptable = t.own.identifiable;
      if (!t.adoptable)
        t.note = fmt::format("not identifiable: chi2 {} on [{:.4g}, {:.4g}], {:.0f} % of its chi2 + 1 interval", t.own.step ? "piecewise constant, flat" : "flat",
                             t.own.flat_lo, t.own.flat_hi, 100.0 * (t.own.flat_hi - t.own.flat_lo) / std::max(t.own.hi - t.own.lo, 1e-300));
      if (t.adoptable && (!best || t.fit.chi2_held_out < best->fit.chi2_held_out)) best = &t;
    }
    if (!best || cur.fit.chi2_held_out - best->fit.chi2_held_out <= d.min_improvement) {
      best = nullptr;
      if (d.targeted && steps.size() == 1)  // the first step (as the null sets measure it): the best-predicting candidate passing the test and paying its parameter
        for (const Try& t : next.tries)
          if (t.fitted && t.adoptable && cur.fit.chi2_held_out - t.fit.chi2_held_out > d.penalty_per_parameter &&
              (!best || t.fit.chi2_held_out < best->fit.chi2_held_out) && d.targeted(cur.fit, t.fit))
            best = &t;
      if (!best) {
        steps.back().tries = std::move(next.tries);  // what was tried after the last adopted step
        break;
      }
      next.by_targeted_test = true;
    }
    next.fit = best->fit;
    next.added = best->cand;
    const int left = dof - static_cast<int>(next.fit.set.size());  // no degrees of freedom left: not a fit within the noise
    next.p = left > 0 ? stats::chi2_p_value(next.fit.chi2, left) : 0.0;
    next.p_held_out = stats::chi2_p_value(next.fit.chi2_held_out, dof);
    // Keep the tries on the step they were tried from.
    steps.back().tries = next.tries;
    next.tries.clear();
    steps.push_back(std::move(next));
  }
  for (size_t j = 0; j < steps.back().fit.set.size(); ++j) steps.back().fit.intervals.push_back(profile_interval(o, steps.back().fit, j));
  return steps;
}

std::vector<std::pair<const Try*, const Try*>> as_good_alternatives(const std::vector<Step>& steps, double margin) {
  std::vector<std::pair<const Try*, const Try*>> out;
  const std::vector<int>& adopted = steps.back().fit.set;
  for (size_t st = 1; st < steps.size(); ++st) {
    const Try* chosen = nullptr;
    for (const auto& t : steps[st - 1].tries)
      if (t.cand == steps[st].added) chosen = &t;
    if (!chosen) continue;
    for (const auto& t : steps[st - 1].tries) {
      if (&t == chosen || !t.fitted || !t.adoptable || t.fit.theta.back() == 0.0) continue;  // at 0: the set before, already weighed
      if (std::find(adopted.begin(), adopted.end(), t.cand) != adopted.end()) continue;
      // Nor one nearer the step before than the adopted fit: the step before would then fit as well.
      const double gap = t.fit.chi2 - chosen->fit.chi2, own = steps[st - 1].fit.chi2 - t.fit.chi2;
      if (gap <= margin && gap <= own) out.emplace_back(chosen, &t);
    }
  }
  return out;
}

}  // namespace crushlab::loop::select
