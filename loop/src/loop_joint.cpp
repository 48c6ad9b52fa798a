// The joint calibration (loop_engine.hpp): every candidate one parameter of one emulated model.
//
//   design    a Latin hypercube of design_points joint configurations over the candidates' ranges
//             (maximin of 50 draws; emulator.hpp), the base model besides; a post-run parameter's
//             coordinate costs no run (it acts on the records of the simulated ones).
//   emulator  one Gaussian process per measured number over the unit cube of the parameters, trained
//             on the model's repeat means with their sem^2 as known noise (emulator.hpp). Its predictive
//             variance enters every residual: z = (emulated mean - measured) / sqrt(var_emulator +
//             sem_data^2 + floor^2) (Kennedy & O'Hagan 2001, J. R. Stat. Soc. B 63, 425, sec. 4: the
//             code uncertainty in the likelihood).
//   waves     history matching (Vernon, Goldstein & Bower 2010, Bayesian Anal. 5, 619): each wave, the
//             implausibility I(x) = max over the informative numbers of |z| on 2000 Latin-hypercube
//             points; runs go to the emulated best fit (NLopt BOBYQA) and to the non-implausible points
//             (I <= implausibility) farthest from every run so far; the emulator is refitted.
//   validated each wave's runs are predicted before they are made: the share of their numbers within the
//             emulator's 95 % interval (the model's sem^2 added) is its held-out coverage; the
//             leave-one-out coverage of the design is reported beside it.
// The selection (loop_select.hpp) then works on the emulator: any set of candidates fitted jointly,
// intervals by profile likelihood, held-out by condition, the null calibration's decision sets alike.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "loop_engine.hpp"

namespace crushlab::loop {

using namespace stats;

namespace {

constexpr int kImplausibilitySamples = 2000;

// A rock's strengths and modulus are emulated on a log scale: each is a positive scale that the
// log2 factors multiply (log y near linear in theta, which the GP's linear trend then carries across
// the box), and the emulated value stays positive. Every other number (mass shares and classes that can
// be 0, counts, nu) on its own scale.
constexpr bool log_scale_group(int g) { return g == kUcs || g == kYoung || g == kTensile || g == kStrengthRatio || g == kDynamic; }

}  // namespace

std::vector<double> Loop::joint_theta(const std::vector<double>& u) const {
  std::vector<double> t;
  for (size_t j = 0; j < st_.candidates.size(); ++j) t.push_back(st_.candidates[j].lo + u[j] * (st_.candidates[j].hi - st_.candidates[j].lo));
  return t;
}

std::vector<double> Loop::joint_unit(const std::vector<double>& theta) const {
  std::vector<double> u;
  for (size_t j = 0; j < st_.candidates.size(); ++j) u.push_back((theta[j] - st_.candidates[j].lo) / (st_.candidates[j].hi - st_.candidates[j].lo));
  return u;
}

// The runs of a joint point: its simulated candidates' overrides (post-run ones need none).
Loop::RunConfig Loop::joint_config(const std::vector<double>& theta) const {
  RunConfig rc{"joint", {}, false};
  std::vector<std::string> names;
  std::vector<double> values;
  for (size_t j = 0; j < st_.candidates.size(); ++j) {
    const LoopCandidate& c = st_.candidates[j];
    if (!c.simulated || theta[j] == 0.0) continue;
    rc.key += fmt::format("_{}{:.6g}", c.name, theta[j]);
    names.push_back(c.name), values.push_back(theta[j]);
  }
  rc.overrides = detail::set_overrides(st_, names, values);
  if (names.empty()) rc.key = "base";
  return rc;
}

detail::PostParams Loop::joint_post(const std::vector<double>& theta) const {
  detail::PostParams post = detail::candidate_post(st_, "", 0.0);
  for (size_t j = 0; j < st_.candidates.size(); ++j)
    if (!st_.candidates[j].simulated) detail::apply_post(st_.candidates[j].name, theta[j], post);
  return post;
}

std::vector<Loop::RunConfig> Loop::joint_first_wave() {
  const int d = static_cast<int>(st_.candidates.size());
  joint_points_.push_back({joint_unit(std::vector<double>(d, 0.0)), std::vector<double>(d, 0.0), "base", 0});
  std::vector<RunConfig> configs;
  for (const auto& u : emu::latin_hypercube(st_.joint.design_points, d, st_.joint.seed, 50)) {
    const std::vector<double> theta = joint_theta(u);
    const RunConfig rc = joint_config(theta);
    joint_points_.push_back({u, theta, rc.key, 0});
    configs.push_back(rc);
  }
  return configs;
}

// One Gaussian process per number of every measured condition, on every joint point run so far; on
// log(y) (log_scale_group, every value > 0) with the sem^2 carried over to the log scale (sem/y)^2.
void Loop::fit_emulator() {
  preds_memo_.clear();
  gps_.clear();
  gp_offset_.assign(all_.size() + 1, 0);
  std::vector<Preds> runs;
  std::vector<std::vector<double>> x;
  for (const JointPoint& p : joint_points_) runs.push_back(preds_of(p.key, joint_post(p.theta))), x.push_back(p.u);
  for (int k : all_) {
    gp_offset_[k + 1] = gp_offset_[k] + static_cast<int>(elems_[k].elems.size());
    for (size_t i = 0; i < elems_[k].elems.size(); ++i) {
      std::vector<double> y, noise;
      for (const Preds& r : runs) y.push_back(r[k].mean[i]), noise.push_back(r[k].sem[i] * r[k].sem[i]);
      const bool log_y = log_scale_group(elems_[k].elems[i].group) && std::all_of(y.begin(), y.end(), [](double v) { return v > 0.0; });
      gps_.emplace_back(x, y, noise, log_y ? emu::Scale::Log : emu::Scale::Linear);
    }
  }
}

Preds Loop::emulate(const std::vector<double>& u) const {
  Preds out;
  for (int k : all_) {
    Pred p;
    for (size_t i = 0; i < elems_[k].elems.size(); ++i) {
      const emu::Prediction e = gps_[gp_offset_[k] + i].predict(u);
      p.mean.push_back(e.mean);
      p.sem.push_back(std::sqrt(e.var));
    }
    out.push_back(std::move(p));
  }
  return out;
}

// The largest |z| over the informative numbers at u (the emulator's variance in each).
double Loop::implausibility(const std::vector<double>& u) const {
  const Preds p = corrected(emulate(u));
  double worst = 0.0;
  for (int k : all_) {
    const std::vector<double> r = residuals(p[k], elems_[k]);
    for (size_t i = 0; i < r.size(); ++i)
      if (elems_[k].elems[i].informative) worst = std::max(worst, std::abs(r[i]) / std::sqrt(elems_[k].elems[i].weight));
  }
  return worst;
}

// The share of the numbers of runs `from`.. within the emulator's 95 % interval as predicted before
// them (pred: per point, the emulation then, by the emulators still in gps_). A run's number is a noisy
// value, so its predictive variance is the emulated mean's, the run's own sem^2 and the nugget the
// emulator fitted to its training values (R&W eq. 2.24; Bastos & O'Hagan 2009, Technometrics 51, 425,
// sec. 3: a stochastic simulator's validation runs are judged against the noisy predictive
// distribution, as the leave-one-out residuals are). The share without the nugget is reported beside it,
// and each point's share with its worst number (each_point: where the emulator misses, and in what).
nlohmann::json Loop::coverage_of(const std::vector<Preds>& pred, size_t from) const {
  int in = 0, in_mean_only = 0, n = 0;
  double sum_z2 = 0.0;
  nlohmann::json each = nlohmann::json::array();
  for (size_t q = from; q < joint_points_.size(); ++q) {
    const JointPoint& p = joint_points_[q];
    const Preds run = preds_of(p.key, joint_post(p.theta));
    int in_here = 0, n_here = 0;
    nlohmann::json worst = nullptr;
    for (int k : all_)
      for (size_t i = 0; i < elems_[k].elems.size(); ++i) {
        if (!elems_[k].elems[i].informative) continue;
        const double var_mean = pred[q - from][k].sem[i] * pred[q - from][k].sem[i] + run[k].sem[i] * run[k].sem[i];
        const double var = var_mean + emulator_nugget(k, i, pred[q - from][k].mean[i]);
        if (var <= 0.0) continue;
        const double dev = run[k].mean[i] - pred[q - from][k].mean[i], z = dev / std::sqrt(var);
        in += std::abs(z) <= 1.959964, ++n, sum_z2 += z * z;
        in_here += std::abs(z) <= 1.959964, ++n_here;
        in_mean_only += var_mean > 0.0 && std::abs(dev) <= 1.959964 * std::sqrt(var_mean);
        if (worst.is_null() || std::abs(z) > std::abs(worst["z"].get<double>()))
          worst = worst_number(k, i, z, run[k].mean[i], pred[q - from][k].mean[i]);
      }
    each.push_back({{"theta", p.theta}, {"numbers", n_here}, {"within_95", in_here}, {"worst", worst}});
  }
  return {{"numbers", n}, {"coverage_95", n > 0 ? static_cast<double>(in) / n : 1.0}, {"mean_z2", n > 0 ? sum_z2 / n : 0.0},
          {"coverage_95_without_nugget", n > 0 ? static_cast<double>(in_mean_only) / n : 1.0}, {"each_point", each}};
}

// A number named for the reader: its condition and observable, and which of them — the sieve class or
// the SHPB test (its name and rate) —, with the run's value, the emulated one and their z.
nlohmann::json Loop::worst_number(int k, size_t i, double z, double run, double emulated) const {
  const Elem& e = elems_[k].elems[i];
  const MeasuredCondition& c = data_.conditions[k];
  nlohmann::json w = {{"condition", c.name}, {"observable", kGroupName[e.group]}, {"number", i}, {"z", z}, {"run", run}, {"emulated", emulated}};
  if (e.group == kPsd) w["class_mm"] = detail::sieve_series(c)[e.cls_last];
  if (e.group == kDynamic) w["test"] = c.dynamic_strength[e.cls].test, w["strain_rate_s"] = e.at_rate_s;
  return w;
}

double Loop::emulator_nugget(int k, size_t i, double mean) const {
  return gps_.empty() ? 0.0 : gps_[gp_offset_[k] + i].nugget_var_at(mean);
}

nlohmann::json Loop::loo_coverage() const {
  int in = 0, n = 0;
  for (int k : all_)
    for (size_t i = 0; i < elems_[k].elems.size(); ++i) {
      const emu::Gp& gp = gps_[gp_offset_[k] + i];
      if (!elems_[k].elems[i].informative || gp.constant()) continue;
      for (double z : gp.loo_z()) in += std::abs(z) <= 1.959964, ++n;
    }
  return {{"numbers", n}, {"coverage_95", n > 0 ? static_cast<double>(in) / n : 1.0}};
}

double Loop::emulated_chi2(const std::vector<double>& u) const {
  return chi2_over(corrected(emulate(u)), elems_, all_);
}

// The points us predicted by the emulators as they are, then run (stage), and kept in joint_points_
// with `wave`: the share of their numbers within the emulator's 95 % intervals (coverage_of).
nlohmann::json Loop::predict_then_run(const std::vector<std::vector<double>>& us, int wave, const std::string& stage) {
  std::vector<Preds> predicted;
  std::vector<RunConfig> configs;
  const size_t from = joint_points_.size();
  for (const auto& u : us) {
    predicted.push_back(emulate(u));
    const std::vector<double> theta = joint_theta(u);
    const RunConfig rc = joint_config(theta);
    joint_points_.push_back({u, theta, rc.key, wave});
    configs.push_back(rc);
  }
  simulate(configs, stage, all_);
  return coverage_of(predicted, from);
}

// Validation (Bastos & O'Hagan 2009, Technometrics 51, 425, sec. 3): a wave's runs go where the emulator
// says the data are matched, so the numbers it got wrong in the data's favour are chosen more often and
// their coverage reads low by the choice. `validation_points` points of a Latin hypercube of their own
// (seed + 1000), chosen by nothing the emulator says, are predicted, run and judged alike, and are not
// trained on: the emulator and every answer stay as without them.
nlohmann::json Loop::joint_validation() {
  const int n = st_.joint.validation_points;
  if (n == 0) return {{"points", 0}, {"note", "none run (joint.validation_points 0)"}};
  const auto us = emu::latin_hypercube(n, static_cast<int>(st_.candidates.size()), st_.joint.seed + 1000, 20);
  const size_t from = joint_points_.size();
  nlohmann::json out = predict_then_run(us, -2, "joint calibration, validation points");
  joint_points_.resize(from);  // not trained on
  out["points"] = n;
  out["note"] = "a Latin hypercube of its own, predicted before it was run and not trained on: the held-out coverage free of the waves' choice (90-99 % expected)";
  return out;
}

// The new points of a wave: the emulated best fit, then the non-implausible points farthest from every
// run so far (the least implausible ones where too few are left).
std::vector<std::vector<double>> Loop::wave_points(int wave, nlohmann::json& info) const {
  std::vector<std::vector<double>> done, starts;
  for (const JointPoint& p : joint_points_) done.push_back(p.u);
  std::vector<std::pair<double, size_t>> by_chi2;
  for (size_t q = 0; q < done.size(); ++q) by_chi2.push_back({emulated_chi2(done[q]), q});
  std::sort(by_chi2.begin(), by_chi2.end());
  for (size_t q = 0; q < std::min<size_t>(3, by_chi2.size()); ++q) starts.push_back(done[by_chi2[q].second]);
  const auto [best, best_chi2] = emu::minimise_in_cube([this](const std::vector<double>& u) { return emulated_chi2(u); }, starts);
  const auto sample = emu::latin_hypercube(kImplausibilitySamples, static_cast<int>(st_.candidates.size()), st_.joint.seed + static_cast<std::uint64_t>(wave), 1);
  std::vector<std::pair<double, size_t>> plaus;
  for (size_t s = 0; s < sample.size(); ++s) plaus.push_back({implausibility(sample[s]), s});
  std::sort(plaus.begin(), plaus.end());
  size_t keep = 0;
  while (keep < plaus.size() && plaus[keep].first <= st_.joint.implausibility) ++keep;
  info = {{"wave", wave}, {"emulated_best", joint_theta(best)}, {"emulated_best_chi2", best_chi2},
          {"non_implausible_share", static_cast<double>(keep) / static_cast<double>(sample.size())}};
  const size_t pool = std::max<size_t>(keep, std::min<size_t>(plaus.size(), 4 * static_cast<size_t>(st_.joint.wave_points)));
  std::vector<std::vector<double>> out;
  if (emu::nearest_distance(best, done) > 1e-3) out.push_back(best), done.push_back(best);
  while (static_cast<int>(out.size()) < st_.joint.wave_points) {
    double far = -1.0;
    size_t pick = 0;
    for (size_t q = 0; q < pool; ++q) {
      const double dist = emu::nearest_distance(sample[plaus[q].second], done);
      if (dist > far) far = dist, pick = plaus[q].second;
    }
    if (far <= 1e-6) break;
    out.push_back(sample[pick]), done.push_back(sample[pick]);
  }
  return out;
}

nlohmann::json Loop::joint_waves() {
  fit_emulator();
  nlohmann::json waves = nlohmann::json::array();
  waves.push_back({{"wave", 0}, {"runs", st_.joint.design_points}, {"design", "Latin hypercube (maximin of 50), the base model besides"}});
  for (int w = 1; w <= st_.joint.waves; ++w) {
    nlohmann::json info;
    const std::vector<std::vector<double>> next = wave_points(w, info);
    info["runs"] = next.size();
    info["held_out"] = predict_then_run(next, w, fmt::format("joint calibration, wave {}", w));
    waves.push_back(info);
    fit_emulator();
  }
  nlohmann::json points = nlohmann::json::array();
  for (const JointPoint& p : joint_points_)
    points.push_back({{"theta", p.theta}, {"wave", p.wave}, {"runs", p.key}, {"chi2_simulated", chi2_over(corrected(preds_of(p.key, joint_post(p.theta))), elems_, all_)}});
  nlohmann::json params = nlohmann::json::array();
  for (const auto& c : st_.candidates) params.push_back({{"name", c.name}, {"parameter", c.parameter}, {"range", {c.lo, c.hi}}, {"simulated", c.simulated}});
  const nlohmann::json validation = joint_validation();
  int n_hold = 0;
  double in_hold = 0.0;
  for (size_t w = 1; w < waves.size(); ++w) {
    const int n = waves[w]["held_out"]["numbers"];
    n_hold += n, in_hold += n * waves[w]["held_out"]["coverage_95"].get<double>();
  }
  return {{"parameters", params}, {"points", points}, {"waves", waves}, {"configurations", joint_points_.size()},
          {"emulator", "a Gaussian process per measured number (Matern 5/2, one length scale per parameter, linear trend, the repeats' sem^2 as noise plus a fitted nugget; "
                       "a rock's strengths and modulus on log y, their sem^2 as (sem/y)^2)"},
          {"leave_one_out", loo_coverage()}, {"validation", validation},
          {"held_out", {{"numbers", n_hold}, {"coverage_95", n_hold > 0 ? in_hold / n_hold : 1.0},
                        {"note", "each wave's runs predicted before they were made: the share within the emulator's 95 % interval (90-99 % expected)"}}}};
}

namespace {

// Over the given numbers of a condition (the informative ones): sum w f(var_emulator / s0), s0 =
// sem_data^2 + floor^2 the variance without the emulator (numbers with s0 = 0 left out).
template <class F>
double emulator_variance_sum(const Pred& p, const CondElems& ce, const std::vector<size_t>& numbers, F f) {
  double sum = 0.0;
  for (size_t i : numbers) {
    const Elem& e = ce.elems[i];
    const double s0 = e.data_sem * e.data_sem + e.floor * e.floor;
    if (e.informative && s0 > 0.0) sum += e.weight * f(p.sem[i] * p.sem[i] / s0);
  }
  return sum;
}

std::vector<size_t> every_number(const CondElems& ce) {
  std::vector<size_t> a(ce.elems.size());
  std::iota(a.begin(), a.end(), size_t{0});
  return a;
}

}  // namespace

// The emulator's variance in the likelihood is not free: a region the emulator knows little of would
// look good by its wide errors alone. The Gaussian deviance, -2 log L = sum z^2 + sum log(s^2) + const
// (Kennedy & O'Hagan 2001, eq. 10's normalisation), penalises it: relative to the variance without the
// emulator, each number adds w log(s^2 / s0^2) >= 0, zero at a design point of a noise-free output.
double Loop::emulator_penalty(const Pred& p, const CondElems& ce, const std::vector<size_t>& unit) {
  return emulator_variance_sum(p, ce, unit, [](double x) { return std::log1p(x); });
}

// How far the run's chi2 lies above what the emulator predicts for it, in standard deviations: with the
// emulator's mean mu, variance v, its nugget g and the run's sem, the run's number m - y ~ N(mu - y, V),
// V = v + sem^2 + g (coverage_of), so each (m - y)^2 / s^2 (s^2 = sem_data^2 + floor^2 + sem^2, as the
// residual has it) has mean ((mu - y)^2 + V) / s^2 and variance (2 V^2 + 4 (mu - y)^2 V) / s^4.
double Loop::fit_chi2_z(const Preds& emulated, const Preds& run) const {
  double got = 0.0, expect = 0.0, var = 0.0;
  for (int k : all_)
    for (size_t i = 0; i < elems_[k].elems.size(); ++i) {
      const Elem& e = elems_[k].elems[i];
      if (!e.informative) continue;
      const double sem2 = run[k].sem[i] * run[k].sem[i], v = emulated[k].sem[i] * emulated[k].sem[i] + sem2 + emulator_nugget(k, i, emulated[k].mean[i] - e.correction);
      const double s2 = e.data_sem * e.data_sem + e.floor * e.floor + sem2, a = emulated[k].mean[i] - e.data_mean, m = run[k].mean[i] - e.data_mean;
      if (s2 <= 0.0) continue;
      got += e.weight * m * m / s2;
      expect += e.weight * (a * a + v) / s2;
      var += e.weight * e.weight * (2.0 * v * v + 4.0 * a * a * v) / (s2 * s2);
    }
  return var > 0.0 ? (got - expect) / std::sqrt(var) : (got > expect * (1.0 + 1e-9) ? 1e9 : 0.0);
}

// The fit run: the model at the fitted parameters (the adopted set, the others off), its simulated chi2
// beside the emulated one — the emulator checked where the answer is. They agree when the run's numbers
// are within the emulator's predictive spread: sum of z^2 (emulator variance + the run's sem^2) not
// beyond chi2 on as many numbers at alpha.
nlohmann::json Loop::joint_check(const select::SetFit& fit, int dof, bool keep) {
  std::vector<double> full(st_.candidates.size(), 0.0);
  for (size_t j = 0; j < fit.set.size(); ++j) full[fit.set[j]] = fit.theta[j];
  const RunConfig rc = joint_config(full);
  const std::vector<double> u = joint_unit(full);
  const Preds emulated = emulate(u);
  simulate({rc}, "joint calibration, the fit run", all_);
  const Preds run = preds_of(rc.key, joint_post(full));
  joint_points_.push_back({u, full, rc.key, -1});
  const nlohmann::json cov = coverage_of({emulated}, joint_points_.size() - 1);
  const int n = cov["numbers"];
  const double d2 = cov["mean_z2"].get<double>() * n;
  const Preds emulated_c = corrected(emulated), run_c = corrected(run);  // against the data
  const double chi2_z = fit_chi2_z(emulated_c, run_c);
  const bool agrees = chi2_p_value(d2, n) > st_.alpha && chi2_z <= 3.0;
  // The emulator's variance at the fit against the data's: above 1 in chi2 units it shapes the answer,
  // and the run belongs in the design even where it agrees.
  double var_share = 0.0;
  for (int k : all_) var_share += emulator_variance_sum(emulated[k], elems_[k], every_number(elems_[k]), [](double x) { return x; });
  const bool joins = (!agrees || var_share > 1.0) && keep && emu::nearest_distance(u, [&] {
                       std::vector<std::vector<double>> us;
                       for (size_t q = 0; q + 1 < joint_points_.size(); ++q) us.push_back(joint_points_[q].u);
                       return us;
                     }()) > 1e-6;
  if (joins) {
    fit_emulator();
  } else {
    joint_points_.pop_back();  // checked, not trained on: the emulator stays the one the fit used
  }
  const double chi2_sim = chi2_over(run_c, elems_, all_), chi2_emu = chi2_over(emulated_c, elems_, all_);
  nlohmann::json per = nlohmann::json::array();
  for (int k : all_) per.push_back({{"condition", data_.conditions[k].name}, {"chi2_emulated", chi2_of(emulated_c[k], elems_[k])}, {"chi2_simulated", chi2_of(run_c[k], elems_[k])}});
  return {{"theta", full}, {"runs", rc.key}, {"chi2_emulated", chi2_emu}, {"chi2_simulated", chi2_sim}, {"conditions", per},
          {"p_simulated", chi2_p_value(chi2_sim, std::max(dof - static_cast<int>(fit.set.size()), 1))}, {"coverage_at_fit", cov},
          {"numbers_p", chi2_p_value(d2, n)}, {"chi2_z", chi2_z}, {"emulator_variance_chi2", var_share}, {"emulator_agrees", agrees}, {"joined_design", joins},
          {"note", "the model run at the fitted parameters with the mode's repeats: its chi2 against the emulator's (the same floors); where its numbers lie beyond "
                   "the emulator's spread the run joins the design and the selection is repeated"}};
}

}  // namespace crushlab::loop
