// Which shot next: for each candidate the measured conditions cannot reveal (its largest signature
// below the threshold), the condition on the design grid (settings: design) where its signature is
// largest against the noise — a one-factor sequential design from the signatures the loop computes
// (the expected chi2 change of one more condition; Atkinson, Donev & Tobias 2007, Optimum
// Experimental Designs, ch. 17: the design point of largest expected discrimination). The base
// model's own shots stand in for the lab's there (as many shots, the same scatter, the same floors).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "loop_engine.hpp"

namespace crushlab::loop {

using namespace stats;
using detail::Shot;

namespace {

// A condition "measured" as the base model's shots: the numbers a lab would report there.
MeasuredCondition as_measured(MeasuredCondition m, const std::vector<Shot>& s) {
  const size_t nk = detail::sieve_series(m).size();
  std::vector<double> pieces, cr, sand, vel;
  for (const Shot& x : s) pieces.push_back(x.pieces), cr.push_back(x.crushing_ratio), sand.push_back(x.sand_ratio), vel.push_back(x.velocity_mps);
  for (size_t j = 0; j < nk; ++j) {
    std::vector<double> w;
    for (const Shot& x : s) w.push_back(x.psd[j]);
    m.retained_fraction.push_back(Stat::of(w));
  }
  m.pieces = Stat::of(pieces), m.crushing_ratio = Stat::of(cr), m.sand_ratio = Stat::of(sand), m.velocity_mps = Stat::of(vel);
  return m;
}

}  // namespace

nlohmann::json Loop::next_shots(const std::vector<int>& cands) {
  nlohmann::json out = nlohmann::json::object();
  if (cands.empty() || design_.empty()) return out;
  const int n = static_cast<int>(data_.conditions.size());
  std::vector<int> grid;
  for (int i = 0; i < static_cast<int>(design_.size()); ++i) grid.push_back(n + i);
  std::vector<RunConfig> configs{run_config("", 0.0)};
  for (int c : cands)
    if (st_.candidates[c].simulated) configs.push_back(run_config(st_.candidates[c].name, st_.candidates[c].grid.back()));
  simulate(configs, "design grid", grid);
  const detail::PostParams post0 = detail::candidate_post(st_, "", 0.0);
  std::vector<CondElems> ce;
  for (int k : grid) ce.push_back(elements_of(as_measured(condition(k), shots("base", k, post0))));
  for (int c : cands) {
    const LoopCandidate& lc = st_.candidates[c];
    nlohmann::json per = nlohmann::json::array();
    double best = -1.0, best_theta = 0.0;
    int best_k = grid.front();
    for (size_t i = 0; i < grid.size(); ++i) {
      double sig = 0.0, theta = 0.0;
      const std::vector<double> thetas = lc.simulated ? std::vector<double>{lc.grid.back()} : std::vector<double>{lc.lo, lc.hi};
      for (double t : thetas) {
        if (t == 0.0) continue;
        const std::vector<Shot> s = lc.simulated ? shots(config_key(lc.name, t), grid[i], post0) : shots("base", grid[i], detail::candidate_post(st_, lc.name, t));
        const double v = chi2_of(predict(s, ce[i]), ce[i]);
        if (v > sig) sig = v, theta = t;
      }
      per.push_back({{"condition", condition(grid[i]).name}, {"diameter_m", condition(grid[i]).diameter_m}, {"speed_m_s", condition(grid[i]).speed_m_s},
                     {"signature_chi2", sig}});
      if (std::isfinite(sig) && sig > best) best = sig, best_k = grid[i], best_theta = theta;
    }
    out[lc.name] = {{"diameter_m", condition(best_k).diameter_m}, {"speed_m_s", condition(best_k).speed_m_s}, {"signature_chi2", std::max(best, 0.0)},
                    {"parameter", {{lc.parameter, best_theta}}}, {"shots", mode_.repeats}, {"reveals", best > st_.min_improvement}, {"grid", per}};
  }
  return out;
}

}  // namespace crushlab::loop
