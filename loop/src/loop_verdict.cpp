// The loop's outcome (loop_engine.hpp): none, the adopted effects named, partial, or unexplained.
//
//   none         no effect adopted, the base model's chi2 within the noise (p > alpha on N informative
//                numbers; calibrated on null data where the loop measured it, loop_null.cpp) and no
//                group of numbers shifted coherently (mean z of a group, Bonferroni over the groups).
//   named        effects adopted — each lowering the held-out chi2 by more than the threshold
//                (min_improvement, raised where null data need it: loop_null.cpp), which
//                the selection asks even of a base model within the noise (a wide noise model hides a
//                coherent shift) —, the fit within the noise (p > alpha on N - k), no parameter at a bound.
//   partial      effects adopted and at least one reason not to call the residual explained:
//                  - a parameter within 1 % of its range's width of a bound other than 0 (the base
//                    model): the range or the model is wrong;
//                  - a measurement effect at the value that removes model output wholesale (fines_lost
//                    at 1: every model fragment below the fines sieve deleted): a model discrepancy (the
//                    model makes what the data do not show), not a lab effect;
//                  - the fit beyond the noise (p <= alpha): the largest remaining residuals are named;
//                  - not unique: another candidate fits as well in sample (its chi2 within
//                    alternative_margin of the adopted one's at the step it was adopted — a difference
//                    of AIC at equal parameter counts, Burnham & Anderson 2002, sec. 2.6): both named.
//   unexplained  no effect adopted and a significant residual or a coherent shift: no candidate lowers
//                the held-out chi2 by more than the threshold.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "loop_engine.hpp"

namespace crushlab::loop {

using namespace stats;

namespace {
constexpr double kBoundShare = 0.01;  // within 1 % of the range's width of a bound
constexpr int kResidualsNamed = 3;

// A flagged coherent shift (an entry of coherent_shifts()) in words: "OBS numbers VERB low (mean z ...,
// p = ..., Bonferroni over ... groups)".
std::string shift_words(const nlohmann::json& sh, const char* verb) {
  return fmt::format("{} numbers {} {} (mean z {:+.2f} over {}, p = {:.2g}, Bonferroni over {} groups)", sh["observable"].get<std::string>(), verb,
                     sh["mean_z"].get<double>() < 0.0 ? "low" : "high", sh["mean_z"].get<double>(), sh["numbers"].get<int>(), sh["p"].get<double>(),
                     sh["groups_tested"].get<int>());
}
}  // namespace

namespace detail {

// Wholesale: fitted there, or its chi2 + 1 interval reaching it (the data cannot exclude deleting all).
std::string wholesale_discrepancy(const LoopCandidate& c, double theta, double lo, double hi, double tol) {
  if (std::isnan(c.wholesale_at)) return {};
  if (std::abs(theta - c.wholesale_at) <= tol)
    return fmt::format("{} = {:.4g} removes model output wholesale ({}): a model discrepancy — the model makes what the data do not show — not a lab effect",
                       c.name, theta, c.wholesale_means);
  if (lo - tol <= c.wholesale_at && c.wholesale_at <= hi + tol)
    return fmt::format("{} = {:.4g}, its interval reaching {:g} ({}): the data cannot exclude deleting it wholesale — a model discrepancy, "
                       "the model making what the data do not show, more than a lab effect",
                       c.name, theta, c.wholesale_at, c.wholesale_means);
  return {};
}

}  // namespace detail

// The largest |z| of the fit with the adopted set: condition, observable, sieve class, model and measured.
nlohmann::json Loop::largest_residuals(const Preds& after, int count) const {
  struct Z {
    double z;
    int k;
    size_t i;
  };
  std::vector<Z> zs;
  for (int k : all_) {
    const std::vector<double> r = residuals(after[k], elems_[k]);
    for (size_t i = 0; i < r.size(); ++i)
      if (elems_[k].elems[i].informative) zs.push_back({r[i] / std::sqrt(elems_[k].elems[i].weight), k, i});
  }
  std::stable_sort(zs.begin(), zs.end(), [](const Z& a, const Z& b) { return std::abs(a.z) > std::abs(b.z); });
  nlohmann::json out = nlohmann::json::array();
  for (int j = 0; j < std::min<int>(count, static_cast<int>(zs.size())); ++j) {
    const Z& z = zs[j];
    const MeasuredCondition& c = data_.conditions[z.k];
    const Elem& e = elems_[z.k].elems[z.i];
    nlohmann::json r = {{"condition", c.name}, {"observable", kGroupName[e.group]}, {"z", z.z}, {"model", after[z.k].mean[z.i]}, {"measured", e.data_mean}};
    if (e.group == kPsd) r["class_mm"] = detail::sieve_series(c)[e.cls_last];
    out.push_back(r);
  }
  return out;
}

// Coherent shifts: per observable group of at least 3 numbers, t = sqrt(n) x the mean z of its
// informative numbers — normal under the null if they are independent, which they are not where the
// model's resolution discrepancy shifts a whole group or one set of runs gives several numbers —, so
// located and scaled by its mean and spread over the null sets where the loop measured them
// (calibrate_on_null: the same parametric bootstrap as chi2's p), and its two-sided p, significant at
// alpha / (groups tested) (Bonferroni). A shift of every number by less than its error hides in chi2
// (whose power against it is low) and shows here.
std::array<double, kGroups> Loop::shift_statistics(const Preds& p, const std::vector<CondElems>& elems, std::array<int, kGroups>& n) const {
  std::array<double, kGroups> sum{};
  n = {};
  for (int k : all_) {
    const std::vector<double> r = residuals(p[k], elems[k]);
    for (size_t i = 0; i < r.size(); ++i)
      if (elems[k].elems[i].informative) sum[elems[k].elems[i].group] += r[i] / std::sqrt(elems[k].elems[i].weight), ++n[elems[k].elems[i].group];
  }
  for (int g = 0; g < kGroups; ++g) sum[g] = n[g] > 0 ? sum[g] / std::sqrt(static_cast<double>(n[g])) : 0.0;
  return sum;
}

nlohmann::json Loop::coherent_shifts(const Preds& p, const std::vector<CondElems>& elems) const {
  std::array<int, kGroups> n{};
  const std::array<double, kGroups> t = shift_statistics(p, elems, n);
  nlohmann::json out = nlohmann::json::array();
  int tested = 0;
  for (int g = 0; g < kGroups; ++g) tested += n[g] >= 3;  // a shift needs a few numbers to be told from one large residual
  for (int g = 0; g < kGroups; ++g) {
    if (n[g] < 3) continue;
    const double p_independent = std::erfc(std::abs(t[g]) / std::sqrt(2.0));
    const Stat& null_t = shift_null_[g];
    const bool calibrated = null_t.n >= 2 && null_t.std > 0.0;
    const double tc = calibrated ? (t[g] - null_t.mean) / null_t.std : t[g];
    const double pv = std::erfc(std::abs(tc) / std::sqrt(2.0));
    // Bonferroni over the groups tested: each at alpha / groups.
    if (pv > st_.alpha / tested) continue;
    nlohmann::json s = {{"observable", kGroupName[g]}, {"numbers", n[g]}, {"mean_z", t[g] / std::sqrt(static_cast<double>(n[g]))}, {"p", pv},
                        {"p_independent", p_independent}, {"groups_tested", tested}, {"calibrated_on_null", calibrated}};
    if (calibrated) s["null_t"] = {{"mean", null_t.mean}, {"sd", null_t.std}, {"sets", null_t.n}};
    out.push_back(s);
  }
  return out;
}

// A coherent shift is evidence chi2 has little power against; a candidate whose fit removes it is
// adopted on it (select::Decision::targeted) where its held-out chi2 drop pays its parameter but stays
// below the threshold. Its false finds are counted on the null sets with the others (loop_null.cpp).
std::function<bool(const select::SetFit&, const select::SetFit&)> Loop::shift_removed_on(const std::vector<CondElems>& data) const {
  return [this, &data](const select::SetFit& current, const select::SetFit& candidate) {
    return !coherent_shifts(preds(current.set, current.theta), data).empty() && coherent_shifts(preds(candidate.set, candidate.theta), data).empty();
  };
}

Loop::Verdict Loop::verdict(const std::vector<select::Step>& steps, const select::Space& space, double chi2_base, int dof, double p_base) const {
  Verdict v;
  const select::SetFit& fit = steps.back().fit;
  for (int c : fit.set) v.adopted.push_back(st_.candidates[c].name);
  const double p_final = steps.back().p;
  const double removed = chi2_base > 0.0 ? 1.0 - fit.chi2_held_out / chi2_base : 0.0;
  const std::string how = space.conditions < 2 ? "in-sample (one condition: none to hold out)" : "held-out";
  const std::string residual = fmt::format("chi2 {:.1f} on {} informative numbers, p = {:.2g}", chi2_base, dof, p_base);
  if (v.adopted.empty() && p_base > st_.alpha) {
    v.outcome = "none";
    v.reason = fmt::format("the base model's residual is within the noise: chi2 {:.1f} on {} informative numbers, p = {:.3g} > {:g}", chi2_base, dof, p_base, st_.alpha);
    v.shifts = coherent_shifts(preds({}, {}));
    if (!v.shifts.empty()) v.outcome = "unexplained";  // within the noise by chi2, not by its shift
    for (const auto& sh : v.shifts)
      v.reason += fmt::format("; but its {}: a shift of every number by less than its error, which chi2 has little power against — no candidate lowered the "
                              "held-out chi2 by more than {:.3g}",
                              shift_words(sh, "sit coherently"), threshold_);
    return v;
  }
  if (v.adopted.empty()) {
    v.outcome = "unexplained";
    const select::Try* best = nullptr;
    for (const auto& t : steps[0].tries)
      if (t.fitted && t.adoptable && (!best || t.fit.chi2_held_out < best->fit.chi2_held_out)) best = &t;
    v.reason = best ? fmt::format("the residual is significant ({}) and the best candidate, {}, does not lower the {} chi2 by more than {:g} (to {:.1f})", residual,
                                  st_.candidates[best->cand].name, how, threshold_, best->fit.chi2_held_out)
                    : fmt::format("the residual is significant ({}) and no candidate could be adopted", residual);
    return v;
  }
  const Preds after = preds(fit.set, fit.theta);
  v.largest_after = largest_residuals(after, kResidualsNamed);
  // A coherent shift the fit leaves is a residual beyond the noise that chi2 does not show.
  v.shifts = coherent_shifts(after);
  for (const auto& sh : v.shifts) v.partial_reasons.push_back("the fit leaves its " + shift_words(sh, "coherently"));
  // Parameters at a bound; measurement effects that delete model output wholesale.
  for (size_t j = 0; j < fit.set.size(); ++j) {
    const LoopCandidate& c = st_.candidates[fit.set[j]];
    const select::Param& p = space.params[fit.set[j]];
    const double theta = fit.theta[j], tol = kBoundShare * (p.hi - p.lo);
    const bool at_lo = p.lo != 0.0 && theta - p.lo <= tol, at_hi = p.hi != 0.0 && p.hi - theta <= tol;
    v.at_bound.push_back(at_lo || at_hi);
    const bool has_interval = j < fit.intervals.size();
    if (const std::string d = detail::wholesale_discrepancy(c, theta, has_interval ? fit.intervals[j].lo : theta, has_interval ? fit.intervals[j].hi : theta, tol);
        !d.empty()) {
      v.discrepancies.push_back(d);
      v.partial_reasons.push_back(d);
    } else if (at_lo || at_hi) {
      v.partial_reasons.push_back(fmt::format("{} = {:.4g} is at its range's bound ({:g} of [{:g}, {:g}]): the range or the model is wrong", c.name, theta,
                                              at_lo ? p.lo : p.hi, p.lo, p.hi));
    }
  }
  // Not unique: at the step an effect was adopted, another candidate that fits the data as well in
  // sample (chi2 within alternative_margin of the adopted one's, and nearer it than the step before's,
  // which it improves on by more than it trails the adopted) — the conditions cannot tell them apart.
  // (Not the adoption threshold: that guards against the look-elsewhere of many candidates on null data
  // and grows with the model's own discrepancy, 28-61 at the quick mode, where two fits differing by
  // that much are not "as good".)
  for (const auto& [chosen, alt] : select::as_good_alternatives(steps, st_.alternative_margin)) {
    const LoopCandidate& a = st_.candidates[chosen->cand];
    const LoopCandidate& b = st_.candidates[alt->cand];
    v.alternatives.push_back({{"instead_of", a.name}, {"alternative", b.name}, {"parameter", b.parameter}, {"value", alt->fit.theta.back()},
                              {"lo", alt->own.lo}, {"hi", alt->own.hi}, {"chi2_in_sample", alt->fit.chi2}, {"chi2_held_out", alt->fit.chi2_held_out},
                              {"adopted_chi2_in_sample", chosen->fit.chi2}, {"adopted_chi2_held_out", chosen->fit.chi2_held_out}, {"margin", st_.alternative_margin}});
    v.partial_reasons.push_back(fmt::format("not unique: {} ({} = {:.4g}) fits as well as {} in sample (chi2 {:.1f} against {:.1f}; held out {:.1f} against {:.1f}): "
                                            "these conditions cannot tell them apart",
                                            b.name, b.parameter, alt->fit.theta.back(), a.name, alt->fit.chi2, chosen->fit.chi2, alt->fit.chi2_held_out,
                                            chosen->fit.chi2_held_out));
  }
  // Adopted on the targeted test: which shift, and that its drop alone would not have counted.
  std::string targeted;
  for (size_t st = 1; st < steps.size(); ++st) {
    if (!steps[st].by_targeted_test) continue;
    const select::SetFit& before = steps[st - 1].fit;
    double drop = 0.0;  // at the adoption (the step's fit may since carry the discrepancy at the fit)
    for (const auto& t : steps[st - 1].tries)
      if (t.cand == steps[st].added) drop = before.chi2_held_out - t.fit.chi2_held_out;
    std::string which;  // under the floors as they now are (those raised at the fit may hide the shift)
    for (const auto& sh : coherent_shifts(preds(before.set, before.theta))) which += (which.empty() ? "the " : "; the ") + shift_words(sh, "sitting coherently");
    targeted += fmt::format("; {} adopted on a coherent shift which its fit removes ({}): its held-out chi2 drop, {:.1f}, is below the threshold {:.3g} but above its "
                            "parameter's cost {:g}",
                            st_.candidates[steps[st].added].name, which.empty() ? "under the floors raised at the fit it no longer shows" : which, drop, threshold_,
                            st_.penalty_per_parameter);
  }
  const std::string adopted = fmt::format("{}", fmt::join(v.adopted, " and "));
  const std::string lowers = fmt::format("{} lower{} the {} chi2 from {:.1f} to {:.1f} ({:.0f} % removed)", adopted, v.adopted.size() == 1 ? "s" : "", how, chi2_base,
                                         fit.chi2_held_out, 100.0 * removed);
  const std::string fit_p = fmt::format("the fit's chi2 {:.1f} on {} degrees of freedom ({} informative numbers - {} parameter{}), p = {:.3g}", fit.chi2,
                                        dof - static_cast<int>(v.adopted.size()), dof, v.adopted.size(), v.adopted.size() == 1 ? "" : "s", p_final);
  std::string named;
  for (const auto& r : v.largest_after)
    named += fmt::format("{}{} {}{} z = {:+.1f} (model {:.4g}, measured {:.4g})", named.empty() ? "" : "; ", r["condition"].get<std::string>(),
                         r["observable"].get<std::string>(), r.contains("class_mm") ? fmt::format(" {:g} mm", r["class_mm"].get<double>()) : std::string(),
                         r["z"].get<double>(), r["model"].get<double>(), r["measured"].get<double>());
  if (p_final <= st_.alpha)
    v.partial_reasons.push_back(fmt::format("the fit's residual is beyond the noise (p = {:.2g} <= {:g}); largest remaining residuals: {}", p_final, st_.alpha, named));
  v.outcome = v.partial_reasons.empty() ? fmt::format("{}", fmt::join(v.adopted, "+")) : "partial";
  v.reason = fmt::format("{}{}; {}", lowers, targeted, fit_p);
  if (!v.partial_reasons.empty()) v.reason = fmt::format("not explained in full: {} — {}", fmt::join(v.partial_reasons, "; "), v.reason);
  return v;
}

}  // namespace crushlab::loop
