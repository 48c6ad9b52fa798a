// The adopted parameters' parametric-bootstrap intervals (loop_engine.hpp; Efron & Tibshirani 1993,
// ch. 6 and 13: the percentile interval).
//
//   Data set b: every informative number drawn about the fitted model's prediction with the
//   likelihood's own error, y = mean + N(0, sqrt(sem_model^2 + sem_data^2 + floor^2)) — the same
//   variance as its residual (stats::residuals; in a joint calibration the emulator's variance is in
//   sem_model); the other numbers as measured. The adopted set refitted on it from the fitted values by
//   the selection's own descent (a global scan along each coordinate, then golden section).
//   The interval: the 2.5 and 97.5 % quantiles of the refitted values.
//
// Why beside the profile interval (chi2 <= chi2_min + 1): that one reads the curvature at the minimum
// and is honest for a smooth chi2. Where the model's chi2 is rugged in the parameter — a stepwise
// candidate interpolated between grid runs whose conditions break or not by the seeds' chance — or
// nearly flat over a wide range, its minimum moves far under a change of the data that the noise
// allows, which the curvature does not see (synth-lab's rate_strength case at seed 11: minimum at a
// grid node, the profile interval ±0.008 wide; docs/loop.md).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "crushlab/core/random.hpp"
#include "loop_engine.hpp"

namespace crushlab::loop {

using namespace stats;

namespace {

// The bootstrap's width against the profile's beyond which the profile interval is called understated:
// 2, past the sampling error of a 95 % width from 100 sets (about 15 %) and of the profile's own.
constexpr double kUnderstated = 2.0;

}  // namespace

std::vector<nlohmann::json> Loop::bootstrap_intervals(const select::Space& space, const select::SetFit& fit) const {
  const int sets = st_.bootstrap_sets;
  std::vector<nlohmann::json> out(fit.set.size());
  if (sets <= 0 || fit.set.empty()) return out;
  const Preds at_fit = preds(fit.set, fit.theta);
  std::vector<std::vector<double>> draws(fit.set.size());
  for (int b = 0; b < sets; ++b) {
    core::Rng rng(st_.null_seed, core::RngPurpose::Bootstrap, static_cast<std::uint64_t>(b));
    std::vector<CondElems> data = elems_;
    for (int k : all_)
      for (size_t i = 0; i < data[k].elems.size(); ++i) {
        Elem& e = data[k].elems[i];
        const double z = rng.normal();  // drawn for every number: the streams do not depend on which are informative
        if (!e.informative) continue;
        const double sem = at_fit[k].sem[i];
        e.data_mean = at_fit[k].mean[i] + z * std::sqrt(sem * sem + e.data_sem * e.data_sem + e.floor * e.floor);
      }
    select::Space sp = space;
    sp.residuals = residuals_against(data);
    select::Objective o(sp);
    std::vector<double> theta = fit.theta;
    select::fit_in_sample(o, fit.set, theta);
    for (size_t j = 0; j < fit.set.size(); ++j) draws[j].push_back(theta[j]);
  }
  for (size_t j = 0; j < fit.set.size(); ++j) {
    std::vector<double>& d = draws[j];
    std::sort(d.begin(), d.end());  // sd summed in this order, as measured
    const select::Param& p = space.params[fit.set[j]];
    const double tol = 1e-3 * (p.hi - p.lo);
    const auto at_lo = std::count_if(d.begin(), d.end(), [&](double t) { return t <= p.lo + tol; });
    const auto at_hi = std::count_if(d.begin(), d.end(), [&](double t) { return t >= p.hi - tol; });
    const Stat s = Stat::of(d);
    // Against the profile interval's 95 % width (1.96 x its chi2 + 1 width): about 1 on a quadratic chi2.
    const double lo95 = quantile(d, 0.025), hi95 = quantile(d, 0.975);
    const double profile95 = j < fit.intervals.size() ? 1.959964 * (fit.intervals[j].hi - fit.intervals[j].lo) : 0.0;
    const double ratio = profile95 > 0.0 ? (hi95 - lo95) / profile95 : (hi95 > lo95 ? 1e9 : 1.0);
    out[j] = {{"sets", sets}, {"width_ratio", ratio}, {"lo_95", lo95}, {"hi_95", hi95}, {"median", quantile(d, 0.5)},
              {"sd", s.std}, {"at_range_limits_share", {static_cast<double>(at_lo) / sets, static_cast<double>(at_hi) / sets}},
              {"interval", "parametric bootstrap: data drawn about the fitted model with the likelihood's own errors, the adopted set refitted on each; "
                           "the 2.5 and 97.5 % quantiles (Efron & Tibshirani 1993, ch. 13)"}};
    if (ratio > kUnderstated)
      out[j]["note"] = fmt::format("the bootstrap's 95 % interval is {:.3g} x the profile's (1.96 x its chi2 + 1 width): chi2 is rugged or flat along this parameter, "
                                   "and the profile interval understates what the data allow; read the bootstrap's", ratio);
  }
  return out;
}

}  // namespace crushlab::loop
