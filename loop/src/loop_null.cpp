// The loop's statistics calibrated on null data (loop_engine.hpp): a parametric bootstrap of the model's
// own repeats (Efron & Tibshirani 1993, ch. 6) stands in for measured data without any effect.
//
//   A null data set b: for every measured number, the mean of R shots drawn with replacement from the
//   base model's repeats at the reference resolution (the mode's own resolution without one), its
//   spread about their mean widened by sqrt(R / (R - 1)) (the bootstrap's bias), plus N(0, sem_model)
//   — the model's mean is one sample, fixed here, which an independent lab does not share — and the
//   measurement's stated noise, N(0, sem_data). Its difference from the model at the mode's resolution
//   is what seeds, resolution and measurement noise make by themselves. With a resolution correction
//   (modes.*.resolution_correction) the null lab is the corrected model: its mean is the base model's
//   corrected mean, the reference shots' spread about theirs, plus N(0, the correction's sem) — a lab
//   sharing the reference seeds the correction was estimated on would see a smaller difference than an
//   independent one.
//
//   Floors measured: one factor f on every floor (the settings' minima and the measured resolution
//   floors) such that the median of the null sets' base chi2 is the median of chi2 with N degrees of
//   freedom (Wilson-Hilferty); f by bisection on [min_floor_scale, 10]. A noise model too narrow gives
//   f > 1; one too wide f < 1, but not below min_floor_scale (default 1: the null sets see the model's
//   seeds and resolution at no effect, not how an effect's response changes with resolution — at the
//   fitted comminution of the identify case one sieve class differs 34 floors between x1.5 and x1.3 —
//   nor the measurement's precision; narrowing waits for a discrepancy model of the effects).
//   p calibrated: the observed base chi2's upper tail among the null sets' (floors scaled),
//   (1 + #{chi2_b >= chi2}) / (1 + B).
//   False-find rate: the first `decision_sets` null sets through the whole stepwise selection with the
//   calibrated floors; the share adopting any effect, with its binomial standard error, against alpha.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "crushlab/core/random.hpp"
#include "loop_engine.hpp"

namespace crushlab::loop {

using namespace stats;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The median of chi2 with n degrees of freedom (Wilson & Hilferty 1931).
double chi2_median(int n) {
  const double k = std::max(n, 1);
  return k * std::pow(1.0 - 2.0 / (9.0 * k), 3.0);
}

}  // namespace

// The null data sets' measured numbers: [set][condition][element].
std::vector<std::vector<std::vector<double>>> Loop::null_data_sets(int count) const {
  const detail::PostParams post = detail::candidate_post(st_, "", 0.0);
  const Preds base = preds({}, {});
  const std::string lab = mode_.reference_scale > 0.0 ? std::string(kReference) : std::string("base");
  // Each lab shot's value of every number, and their means: [condition][shot][element], [condition][element].
  std::vector<std::vector<std::vector<double>>> values;
  std::vector<std::vector<double>> means;
  for (int k : all_) {
    const std::vector<Shot> ls = shots(lab, k, post);
    std::vector<std::vector<double>> v(ls.size());
    std::vector<double> mean(elems_[k].elems.size(), 0.0);
    for (size_t j = 0; j < ls.size(); ++j)
      for (size_t i = 0; i < elems_[k].elems.size(); ++i) v[j].push_back(value(ls[j], elems_[k].elems[i])), mean[i] += v[j][i];
    for (double& m : mean) m /= static_cast<double>(ls.size());
    values.push_back(std::move(v));
    means.push_back(std::move(mean));
  }
  std::vector<std::vector<std::vector<double>>> out(count);
  for (int b = 0; b < count; ++b) {
    core::Rng rng(st_.null_seed, core::RngPurpose::NullData, static_cast<std::uint64_t>(b));
    for (size_t q = 0; q < all_.size(); ++q) {
      const size_t r = values[q].size();
      std::vector<size_t> pick(r);
      for (auto& p : pick) p = std::min(r - 1, static_cast<size_t>(rng.uniform() * static_cast<double>(r)));
      std::vector<double> y;
      const Pred& model = base[all_[q]];
      const double inflate = r > 1 ? std::sqrt(static_cast<double>(r) / static_cast<double>(r - 1)) : 1.0;
      for (size_t i = 0; i < elems_[all_[q]].elems.size(); ++i) {
        const Elem& e = elems_[all_[q]].elems[i];
        double m = 0.0;
        for (size_t p : pick) m += values[q][p][i];
        m /= static_cast<double>(r);
        const double mean = means[q][i];
        // Drawn for every number, so the streams do not depend on which are noisy.
        const double data_noise = rng.normal(), model_noise = rng.normal();
        if (mode_.resolution_correction) {  // the corrected model as the truth; the correction's own error drawn
          y.push_back(model.mean[i] + inflate * (m - mean) + model.sem[i] * model_noise + e.data_sem * data_noise + e.correction_sem * rng.normal());
          continue;
        }
        y.push_back(mean + inflate * (m - mean) + model.sem[i] * model_noise + e.data_sem * data_noise);
      }
      out[b].push_back(y);
    }
  }
  return out;
}

// The condition elements with a null set's numbers in place of the measured ones, each floor taken at
// the null value (relative floors follow the value) times floor_scale.
std::vector<CondElems> Loop::with_data(const std::vector<std::vector<double>>& y, double floor_scale) const {
  std::vector<CondElems> ce = elems_;
  for (size_t q = 0; q < all_.size(); ++q)
    for (size_t i = 0; i < ce[all_[q]].elems.size(); ++i) {
      Elem& e = ce[all_[q]].elems[i];
      e.data_mean = y[q][i];
      e.floor = floor_scale * floor_of(e, e.data_mean);
    }
  return ce;
}

// The coherent-shift statistic on the null sets (their floors as calibrated): its mean and spread per
// group, which coherent_shifts() uses in place of the independent normal's 0 and 1.
nlohmann::json Loop::calibrate_shifts(const Preds& base, const std::vector<std::vector<CondElems>>& data) {
  std::array<std::vector<double>, kGroups> t_sets;
  std::array<int, kGroups> n{};  // the numbers per group: the same in every null set (with_data keeps elems_'s)
  for (const auto& d : data) {
    const std::array<double, kGroups> t = shift_statistics(base, d, n);
    for (int g = 0; g < kGroups; ++g) t_sets[g].push_back(t[g]);
  }
  nlohmann::json out = nlohmann::json::object();
  for (int g = 0; g < kGroups; ++g) {
    shift_null_[g] = Stat::of(t_sets[g]);
    if (n[g] >= 3 && shift_null_[g].n >= 2) out[kGroupName[g]] = {{"numbers", n[g]}, {"t_mean", shift_null_[g].mean}, {"t_sd", shift_null_[g].std}};
  }
  return out;
}

Loop::NullCalibration Loop::calibrate_on_null(double chi2_observed, int dof,
                                              const std::function<std::vector<select::Step>(const std::vector<CondElems>&)>& select_on) {
  NullCalibration nc;
  nc.threshold = st_.min_improvement;
  nlohmann::json& out = nc.json;
  out = {{"floor_sets", st_.null_floor_sets}, {"decision_sets", st_.null_decision_sets}, {"seed", st_.null_seed},
         {"lab", mode_.reference_scale > 0.0 ? fmt::format("the base model at the reference resolution x{:g}, its seeds bootstrapped", mode_.reference_scale)
                                             : std::string("the base model's own repeats, bootstrapped (no reference resolution)")}};
  if (st_.null_floor_sets <= 0) {
    out["calibrated"] = false;
    return nc;
  }
  const auto sets = null_data_sets(std::max(st_.null_floor_sets, st_.null_decision_sets));
  const Preds base = preds({}, {});
  // The null sets' numbers with their floors at f = 1, made once; chi2s(f) scales those floors.
  std::vector<std::vector<CondElems>> data;
  for (int b = 0; b < st_.null_floor_sets; ++b) data.push_back(with_data(sets[b], 1.0));
  const std::vector<std::vector<CondElems>> unit = data;
  auto chi2s = [&](double f) {
    std::vector<double> c;
    for (size_t b = 0; b < data.size(); ++b) {
      for (int k : all_)
        for (size_t i = 0; i < data[b][k].elems.size(); ++i) data[b][k].elems[i].floor = f * unit[b][k].elems[i].floor;
      c.push_back(chi2_over(base, data[b], all_));
    }
    return c;
  };
  constexpr double kMaxScale = 10.0;
  const double fmin = st_.null_min_floor_scale;
  const double target = chi2_median(dof), before = median(chi2s(1.0));
  double lo = fmin, hi = kMaxScale, f = 1.0;
  if (median(chi2s(fmin)) <= target) {
    f = fmin;
  } else if (median(chi2s(kMaxScale)) >= target) {
    f = kMaxScale;
  } else {
    for (int it = 0; it < 50; ++it) (median(chi2s(f = 0.5 * (lo + hi))) > target ? lo : hi) = f;
    f = 0.5 * (lo + hi);
  }
  const std::vector<double> c = chi2s(f);
  out["coherent_shift_null"] = calibrate_shifts(base, data);
  out["coherent_shift_note"] = "t = sqrt(n) x the mean z of a group's informative numbers on each null set (floors as calibrated): a coherent shift's p uses (t - t_mean) / t_sd, "
                               "not the independent normal's (t - 0) / 1";
  for (int k : all_)
    for (Elem& e : elems_[k].elems) e.floor = f * floor_of(e, e.data_mean);
  const double chi2_now = chi2_over(base, elems_, all_);
  int above = 0;
  for (double x : c) above += x >= chi2_now;
  out["calibrated"] = true;
  out["floor_scale"] = f;
  out["min_floor_scale"] = fmin;
  out["floor_scale_unbounded_below"] = f == fmin ? "at min_floor_scale: the null sets would narrow the floors further" : "inside its range";
  out["floor_scale_note"] = f == fmin ? fmt::format("at min_floor_scale {:g}: the null sets' median chi2 is {:.3g} there against chi2_N's {:.3g} (the floors would be narrowed further; "
                                                    "they are not, below min_floor_scale: the null sets see the model's seeds and resolution at no effect, not how an effect's "
                                                    "response changes with resolution nor the measurement's precision)", fmin, median(chi2s(fmin)), target)
                            : f == kMaxScale ? "the null sets' spread exceeds what floors up to 10 times the settings' explain"
                                             : "every floor times this factor: the null sets' median chi2 equals chi2_N's";
  out["null_chi2_median_before"] = before;
  out["null_chi2_median_target"] = target;
  out["null_chi2_quantiles"] = {{"q05", quantile(c, 0.05)}, {"q50", quantile(c, 0.5)}, {"q95", quantile(c, 0.95)}};
  out["chi2_observed_unscaled"] = chi2_observed;
  out["chi2_observed"] = chi2_now;
  out["p_calibrated"] = (1.0 + above) / (1.0 + static_cast<double>(c.size()));
  out["p_wilson_hilferty"] = chi2_p_value(chi2_now, dof);
  if (st_.null_decision_sets <= 0 || !select_on) return nc;
  // The selection on null sets: the best candidate's held-out chi2 drop at the first step of each.
  std::vector<double> best_drop;
  std::vector<std::string> targeted;  // per set: the candidate the targeted test alone adopts ("" none)
  nlohmann::json drops = nlohmann::json::array();
  for (int b = 0; b < st_.null_decision_sets; ++b) {
    const std::vector<select::Step> steps = select_on(with_data(sets[b], f));
    double drop = 0.0;
    std::string name;
    for (const auto& t : steps[0].tries)
      if (t.fitted && t.adoptable && steps[0].fit.chi2_held_out - t.fit.chi2_held_out > drop)
        drop = steps[0].fit.chi2_held_out - t.fit.chi2_held_out, name = st_.candidates[t.cand].name;
    best_drop.push_back(drop);
    targeted.push_back(steps.size() > 1 && steps[1].by_targeted_test ? st_.candidates[steps[1].added].name : std::string());
    drops.push_back({{"set", b}, {"best_candidate", name}, {"held_out_chi2_drop", drop}, {"targeted_test_adopts", targeted.back()}});
  }
  // The threshold that counts: min_improvement, raised to the null sets' (1 - alpha) quantile of the best
  // drop where the model's own discrepancy (resolution, seeds) lets a candidate absorb more than it.
  const double q = quantile(best_drop, 1.0 - st_.alpha);
  nc.threshold = std::max(st_.min_improvement, q);
  // A false find: the drop beyond the threshold, or below it the targeted test's adoption (a coherent
  // shift its fit removes, loop_verdict.cpp) — the selection's whole first step on null data.
  int finds = 0, finds_settings = 0, finds_targeted = 0;
  for (size_t b = 0; b < best_drop.size(); ++b) {
    const bool t_thr = best_drop[b] <= nc.threshold && !targeted[b].empty(), t_set = best_drop[b] <= st_.min_improvement && !targeted[b].empty();
    finds += best_drop[b] > nc.threshold || t_thr, finds_settings += best_drop[b] > st_.min_improvement || t_set, finds_targeted += t_thr;
  }
  const double n = st_.null_decision_sets;
  auto rate_json = [&](int k, double threshold) {
    const double rate = k / n, se = std::sqrt(std::max(rate * (1.0 - rate), 1.0 / n) / n);
    return nlohmann::json{{"threshold", threshold}, {"false_finds", k}, {"false_find_rate", rate}, {"false_find_rate_se", se},
                          {"within_alpha_plus_2se", rate <= st_.alpha + 2.0 * se}};
  };
  out["at_min_improvement"] = rate_json(finds_settings, st_.min_improvement);
  out["at_threshold"] = rate_json(finds, nc.threshold);
  out["at_threshold"]["of_them_by_the_targeted_test"] = finds_targeted;
  // The targeted test adopts only where the null sets measured its false finds and the whole rate held.
  nc.targeted = out["at_threshold"]["within_alpha_plus_2se"].get<bool>();
  out["targeted_test"] = nc.targeted ? "on: the false-find rate with it within alpha + 2 se"
                                     : "off: with it the false-find rate exceeds alpha + 2 se on the null sets";
  out["threshold"] = nc.threshold;
  out["threshold_note"] = nc.threshold > st_.min_improvement
                              ? fmt::format("raised from min_improvement {:g} to the null sets' {:g} quantile of the best candidate's held-out chi2 drop: the model's own "
                                            "discrepancy (resolution, seeds) lets a candidate absorb that much without any effect; the drops' rate at it is in-sample (<= alpha by construction), the targeted test's finds come on top",
                                            st_.min_improvement, 1.0 - st_.alpha)
                              : fmt::format("min_improvement: the null sets' {:g} quantile of the best drop, {:.3g}, stays below it", 1.0 - st_.alpha, q);
  out["false_find_note"] = "a false find: the best candidate's held-out chi2 drop at the first step beyond the threshold on a null set, or below it a candidate the targeted "
                           "test adopts (a coherent shift on the null set that its fit removes, with a held-out drop above penalty_per_parameter); standard error "
                           "sqrt(max(r (1 - r), 1 / n) / n)";
  out["null_sets_best_drop"] = drops;
  return nc;
}

}  // namespace crushlab::loop

namespace crushlab::loop {

nlohmann::json Loop::discrepancy_at_fit(select::Objective& obj, select::Step& last, int dof) {
  nlohmann::json out = {{"applied", false}};
  if (mode_.reference_scale <= 0.0) return out;
  select::SetFit& fit = last.fit;
  detail::PostParams post = detail::candidate_post(st_, "", 0.0);
  std::vector<std::string> on, simulated;
  std::vector<double> full(st_.candidates.size(), 0.0);
  for (size_t j = 0; j < fit.set.size(); ++j) {
    const LoopCandidate& c = st_.candidates[fit.set[j]];
    full[fit.set[j]] = fit.theta[j];
    if (!c.simulated) detail::apply_post(c.name, fit.theta[j], post), on.push_back(c.name);
    else if (fit.theta[j] != 0.0) simulated.push_back(c.name);
  }
  if (on.empty() && simulated.empty()) {
    out["note"] = "no effect adopted: the base model's discrepancy holds";
    return out;
  }
  // The simulated effects at their fitted values, run at both resolutions (the same seeds), so that
  // their discrepancy is measured where the fit is, not only the base model's.
  RunConfig at{"base", {}, false}, ref{kReference, {}, true};
  if (!simulated.empty()) {
    if (st_.joint.on) {
      at = joint_config(full);
    } else {  // one simulated effect: run at its fitted value (the stepwise fit interpolates between its grid's runs)
      for (size_t j = 0; j < fit.set.size(); ++j)
        if (st_.candidates[fit.set[j]].simulated) at = run_config(st_.candidates[fit.set[j]].name, fit.theta[j]), at.key += "_at_fit";
    }
    ref = {"reference_" + at.key, at.overrides, true};
    simulate({at, ref}, "the discrepancy at the fit", all_);
  }
  // Per number: the paired difference of the two resolutions' shots at the fit, beyond its noise.
  int raised = 0;
  double largest = 0.0;
  std::string where;
  for (int k : all_) {
    const std::vector<Shot> sa = shots(at.key, k, post), sb = shots(ref.key, k, post);
    for (Elem& e : elems_[k].elems) {
      if (!e.informative) continue;
      // With a resolution correction, only what the fit changes of the base's discrepancy (stats::).
      const double d = discrepancy_beyond_correction(paired_difference(sa, sb, e), e);
      if (d > e.floor) {
        ++raised;
        if (d / std::max(e.floor, 1e-300) > largest) largest = d / std::max(e.floor, 1e-300), where = fmt::format("{} {}", data_.conditions[k].name, kGroupName[e.group]);
        e.floor = d;
      }
    }
  }
  out["post_run_effects"] = on;
  out["simulated_effects"] = simulated;
  out["runs"] = {at.key, ref.key};
  out["numbers_raised"] = raised;
  if (raised == 0) return out;
  out["largest_raise"] = {{"factor", largest}, {"where", where}};
  // Refitted under the raised floors (a fresh objective: the memo holds chi2 under the old ones).
  select::Objective o(obj.space());
  select::SetFit refit = select::fit_set(o, fit.set, fit.theta, st_.penalty_per_parameter);
  for (size_t j = 0; j < refit.set.size(); ++j) refit.intervals.push_back(select::profile_interval(o, refit, j));
  out["theta_before"] = fit.theta;
  out["theta_after"] = refit.theta;
  fit = refit;
  const int left = dof - static_cast<int>(fit.set.size());
  last.p = left > 0 ? chi2_p_value(fit.chi2, left) : 0.0;
  last.p_held_out = chi2_p_value(fit.chi2_held_out, dof);
  out["applied"] = true;
  out["note"] = "the resolution discrepancy measured again, per number, at the fit: the adopted simulated effects run at both resolutions with the same seeds, "
                "the adopted post-run effects on both's records (the paired difference beyond its noise); where larger than the number's floor it becomes the floor, "
                "and the adopted set is refitted (intervals included)";
  return out;
}

}  // namespace crushlab::loop
