#include "crushlab/loop/model_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "crushlab/imaging.hpp"
#include "crushlab/sim/campaign/campaign.hpp"
#include "crushlab/core/atomic_write.hpp"
#include "crushlab/sim/scenario/scenario.hpp"
#include "crushlab/core/error.hpp"
#include "loop_model.hpp"

namespace crushlab::loop {

namespace fs = std::filesystem;
using detail::Shot;

namespace {

enum Group { kPsd, kPieces, kCrushingRatio, kSandRatio, kVelocity, kMassShare, kGroups };
constexpr std::array<const char*, kGroups> kGroupName{"psd", "pieces", "crushing_ratio", "sand_ratio", "velocity", "mass_share"};

// One measured number of a condition, with what the model's residual against it needs.
struct Elem {
  int group = 0, cls = 0, cls_last = 0;  // psd: the sieve classes cls..cls_last (merged where a sub-sphere straddles them)
  double data_mean = 0.0, data_sem = 0.0, floor = 0.0;
  double weight = 1.0;              // the element's weight in chi2
};
struct CondElems {
  std::vector<Elem> elems;
  int dof = 0;                      // measured numbers: one degree of freedom each
};

// The model's mean and standard error per element of a condition.
struct Pred {
  std::vector<double> mean, sem;
};
using Preds = std::vector<Pred>;  // per condition

double value(const Shot& s, const Elem& e) {
  switch (e.group) {
    case kPsd: {
      double w = 0.0;
      for (int j = e.cls; j <= e.cls_last; ++j) w += s.psd[j];
      return w;
    }
    case kPieces: return s.pieces;
    case kCrushingRatio: return s.crushing_ratio;
    case kSandRatio: return s.sand_ratio;
    case kVelocity: return s.velocity_mps;
    default: return s.mass_share;
  }
}

Pred predict(const std::vector<Shot>& shots, const CondElems& ce) {
  Pred p;
  const double n = static_cast<double>(shots.size());
  for (const Elem& e : ce.elems) {
    double sum = 0.0, ss = 0.0;
    for (const Shot& s : shots) sum += value(s, e);
    const double mean = sum / n;
    for (const Shot& s : shots) ss += (value(s, e) - mean) * (value(s, e) - mean);
    p.mean.push_back(mean);
    p.sem.push_back(n > 1 ? std::sqrt(ss / (n - 1) / n) : 0.0);
  }
  return p;
}

// Weighted residuals sqrt(w) z of one condition: their squares sum to its chi2.
std::vector<double> residuals(const Pred& p, const CondElems& ce) {
  std::vector<double> r;
  for (size_t i = 0; i < ce.elems.size(); ++i) {
    const Elem& e = ce.elems[i];
    const double sd = std::sqrt(p.sem[i] * p.sem[i] + e.data_sem * e.data_sem + e.floor * e.floor);
    r.push_back(std::sqrt(e.weight) * (p.mean[i] - e.data_mean) / sd);
  }
  return r;
}

double chi2_of(const Pred& p, const CondElems& ce) {
  double c = 0.0;
  for (double z : residuals(p, ce)) c += z * z;
  return c;
}

double chi2_over(const Preds& p, const std::vector<CondElems>& ce, const std::vector<int>& conds) {
  double c = 0.0;
  for (int k : conds) c += chi2_of(p[k], ce[k]);
  return c;
}

// Upper tail of chi2 with dof degrees of freedom (Wilson & Hilferty 1931, PNAS 17, 684: the cube root
// of chi2 / dof is close to normal with mean 1 - 2 / (9 dof) and variance 2 / (9 dof)).
double chi2_p_value(double chi2, int dof) {
  if (dof <= 0) return 1.0;
  const double k = dof, v = 2.0 / (9.0 * k);
  const double zz = (std::cbrt(chi2 / k) - (1.0 - v)) / std::sqrt(v);
  return 0.5 * std::erfc(zz / std::sqrt(2.0));
}

Pred lerp(const Pred& a, const Pred& b, double t) {
  Pred p;
  for (size_t i = 0; i < a.mean.size(); ++i) {
    p.mean.push_back(a.mean[i] + t * (b.mean[i] - a.mean[i]));
    p.sem.push_back(a.sem[i] + t * (b.sem[i] - a.sem[i]));
  }
  return p;
}

// Golden-section refinement of a scan: the minimum of f over [lo, hi] (Kiefer 1953).
template <class F>
std::pair<double, double> minimise(F&& f, double lo, double hi, const std::vector<double>& extra) {
  std::vector<double> xs;
  const int n = 24;
  for (int i = 0; i <= n; ++i) xs.push_back(lo + (hi - lo) * i / n);
  for (double x : extra) xs.push_back(x);
  xs.push_back(0.0);
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  size_t best = 0;
  std::vector<double> fx;
  for (size_t i = 0; i < xs.size(); ++i) {
    fx.push_back(f(xs[i]));
    if (fx[i] < fx[best]) best = i;
  }
  double a = xs[best > 0 ? best - 1 : 0], b = xs[std::min(best + 1, xs.size() - 1)];
  double xb = xs[best], fb = fx[best];
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a), fc = f(c), fd = f(d);
  for (int it = 0; it < 40 && b - a > 1e-6 * (hi - lo); ++it) {
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - g * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd, d = a + g * (b - a), fd = f(d);
    }
  }
  for (auto [x, fv] : {std::pair{c, fc}, std::pair{d, fd}})
    if (fv < fb) xb = x, fb = fv;
  return {xb, fb};
}

struct CandidateResult {
  const LoopCandidate* c = nullptr;
  double share = 0.0, theta = 0.0, theta_lo = 0.0, theta_hi = 0.0, chi2 = 0.0, chi2_held_out = 0.0, score = 0.0;
  bool fitted = false;
  std::vector<double> theta_held_out;  // per condition left out
};

class Loop {
 public:
  Loop(const LoopOptions& opt) : opt_(opt) {
    if (opt.model.empty() || opt.settings.empty()) throw std::invalid_argument("run_loop: the model scenario and the loop settings file are required");
    model_ = opt.model;
    st_ = load_loop_settings(opt.settings);
    mode_ = opt.quick ? st_.quick : st_.full;
    data_ = load_measured(opt.measured);
    for (auto& c : data_.conditions) measure_raw(c);
    resolution_ = resolution_overrides(model_, mode_.resolution_scale);
    const sim::Scenario m = sim::load_scenario(model_, resolution_, std::nullopt, false);
    sub_diameter_min_mm_ = 2e3 * *std::min_element(m.particle.spec.sub_radii_m.begin(), m.particle.spec.sub_radii_m.end());
    sub_diameter_max_mm_ = 2e3 * *std::max_element(m.particle.spec.sub_radii_m.begin(), m.particle.spec.sub_radii_m.end());
    cache_ = opt.cache_dir.empty() ? opt.out_dir / "cache" : opt.cache_dir;
    for (int k = 0; k < static_cast<int>(data_.conditions.size()); ++k) all_.push_back(k);
  }

  nlohmann::json run() {
    const auto t0 = std::chrono::steady_clock::now();
    // 1. The base model and each simulated candidate's first grid point (its signature).
    std::vector<std::pair<std::string, double>> batch{{"", 0.0}};
    for (const auto& c : st_.candidates)
      if (c.simulated) batch.push_back({c.name, c.grid.front()});
    simulate(batch, "base and signatures");
    build_elements();
    const Preds base = preds_sim("", 0.0);
    const double chi2_base = chi2_over(base, elems_, all_);
    int dof = 0;
    for (const auto& ce : elems_) dof += ce.dof;
    const double p_base = chi2_p_value(chi2_base, dof);

    // 2. Signatures and the residual's projection on them.
    std::vector<double> r0;
    for (int k : all_)
      for (double z : residuals(base[k], elems_[k])) r0.push_back(z);
    std::vector<CandidateResult> res;
    for (const auto& c : st_.candidates) {
      CandidateResult cr;
      cr.c = &c;
      const double d = c.simulated ? c.grid.front() : 0.1 * (c.hi > 0.0 ? c.hi : c.lo);
      const Preds pd = preds(c, d);
      std::vector<double> g;
      size_t i = 0;
      for (int k : all_)
        for (double z : residuals(pd[k], elems_[k])) g.push_back((z - r0[i++]) / d);
      double rg = 0.0, gg = 0.0;
      for (size_t j = 0; j < g.size(); ++j) rg += r0[j] * g[j], gg += g[j] * g[j];
      const double step = gg > 0.0 ? std::clamp(-rg / gg, c.lo, c.hi) : 0.0;
      double lin = 0.0;
      for (size_t j = 0; j < g.size(); ++j) lin += (r0[j] + step * g[j]) * (r0[j] + step * g[j]);
      cr.share = chi2_base > 0.0 ? std::max(0.0, 1.0 - lin / chi2_base) : 0.0;
      res.push_back(cr);
    }
    std::vector<int> order(res.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return res[a].share > res[b].share; });

    // 3. Fit the leading candidates (the rest of their grids run first, in one batch).
    const int lead = std::min<int>(st_.fit_leading, static_cast<int>(order.size()));
    std::vector<std::pair<std::string, double>> more;
    for (int q = 0; q < lead; ++q) {
      const LoopCandidate& c = *res[order[q]].c;
      if (c.simulated)
        for (size_t i = 1; i < c.grid.size(); ++i) more.push_back({c.name, c.grid[i]});
    }
    if (!more.empty()) simulate(more, "fits");
    for (int q = 0; q < lead; ++q) fit(res[order[q]]);

    // 4. The outcome.
    const double score_base = chi2_base;  // no parameter; held-out = in-sample
    const CandidateResult* best = nullptr;
    for (const auto& cr : res)
      if (cr.fitted && (!best || cr.score < best->score)) best = &cr;
    std::string effect = "none", reason;
    double chi2_after = chi2_base, chi2_after_ho = chi2_base;
    if (p_base > st_.alpha) {
      reason = fmt::format("the base model's residual is within the noise: chi2 {:.1f} on {} numbers, p = {:.3g} > {:g}", chi2_base, dof, p_base, st_.alpha);
    } else if (best == nullptr) {
      effect = "unexplained";
      reason = "no candidate was fitted";
    } else {
      const double drop = score_base - best->score;
      const double p_ho = chi2_p_value(best->chi2_held_out, dof);
      const double removed = 1.0 - best->chi2_held_out / chi2_base;
      const bool significant = drop > st_.min_improvement - st_.penalty_per_parameter;  // score holds the penalty already
      const bool enough = p_ho > st_.alpha || removed >= st_.explained_share;
      if (significant && enough) {
        effect = best->c->name;
        chi2_after = best->chi2;
        chi2_after_ho = best->chi2_held_out;
        reason = fmt::format("{} lowers the {} chi2 from {:.1f} to {:.1f} ({:.0f} % removed; p = {:.3g} on {} numbers)", effect,
                             all_.size() < 2 ? "in-sample (one condition: none to hold out)" : "held-out", chi2_base, best->chi2_held_out,
                             100.0 * removed, p_ho, dof);
      } else {
        effect = "unexplained";
        reason = fmt::format("the residual is significant (chi2 {:.1f} on {} numbers, p = {:.2g}) and the best candidate, {}, {} (held-out chi2 {:.1f}, {:.0f} % removed, p = {:.2g})",
                             chi2_base, dof, p_base, best->c->name,
                             !significant ? "does not lower it significantly on held-out conditions" : "leaves a held-out residual beyond the noise",
                             best->chi2_held_out, 100.0 * removed, p_ho);
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    auto err = [&](double chi2) { return std::sqrt(chi2 / std::max(dof, 1)); };
    nlohmann::json out;
    out["schema"] = 1;
    out["measured"] = data_.source_file;
    out["model"] = model_.string();
    out["settings"] = st_.source_file;
    out["mode"] = opt_.quick ? "quick" : "full";
    out["resolution_scale"] = mode_.resolution_scale;
    out["repeats"] = mode_.repeats;
    out["seeds"] = nlohmann::json::array();
    for (int r = 0; r < mode_.repeats; ++r) out["seeds"].push_back(mode_.seed_base + r);
    out["error_definition"] = "sqrt(chi2 / N): chi2 sums z^2 over the N measured numbers (sieve classes a piece of the feed can be retained on, pieces, ratios, velocity, mass share, per condition), z = (model - measured) / sqrt(sem_model^2 + sem_data^2 + floor^2)";
    out["dof"] = dof;
    out["error_before"] = err(chi2_base);
    out["error_after"] = err(chi2_after);
    out["error_after_held_out"] = err(chi2_after_ho);
    out["chi2_before"] = chi2_base;
    out["p_before"] = p_base;
    out["effect"] = effect;
    out["reason"] = reason;
    out["parameters"] = nlohmann::json::object();
    const CandidateResult* chosen = nullptr;
    for (const auto& cr : res)
      if (cr.c->name == effect) chosen = &cr;
    if (chosen)
      out["parameters"][chosen->c->parameter] = {{"value", chosen->theta}, {"lo", chosen->theta_lo}, {"hi", chosen->theta_hi},
                                                 {"uncertainty", 0.5 * (chosen->theta_hi - chosen->theta_lo)}, {"unit", chosen->c->unit},
                                                 {"interval", "chi2 <= chi2_min + 1"}};
    out["candidates"] = nlohmann::json::array();
    for (int i : order) {
      const auto& cr = res[i];
      nlohmann::json j = {{"name", cr.c->name}, {"parameter", cr.c->parameter}, {"unit", cr.c->unit}, {"model", cr.c->meaning},
                          {"source", cr.c->source}, {"simulated", cr.c->simulated}, {"residual_share", cr.share}, {"fitted", cr.fitted},
                          {"range", {cr.c->lo, cr.c->hi}}};
      if (cr.fitted) {
        j["parameters"] = {{cr.c->parameter, {{"value", cr.theta}, {"lo", cr.theta_lo}, {"hi", cr.theta_hi}}}};
        j["error_in_sample"] = err(cr.chi2);
        j["error_held_out"] = err(cr.chi2_held_out);
        j["chi2_in_sample"] = cr.chi2;
        j["chi2_held_out"] = cr.chi2_held_out;
        j["score"] = cr.score;
        j["theta_held_out"] = cr.theta_held_out;
      }
      out["candidates"].push_back(j);
    }
    out["base"] = {{"error_in_sample", err(chi2_base)}, {"error_held_out", err(chi2_base)}, {"score", score_base}};
    out["conditions"] = nlohmann::json::array();
    const Preds after = chosen ? preds(*chosen->c, chosen->theta) : base;
    for (int k : all_) out["conditions"].push_back(condition_json(k, base[k], after[k]));
    out["runs"] = {{"simulated_or_cached", runs_done_}, {"cache", cache_.string()}};
    out["performance"] = {{"wall_s", wall}, {"threads", opt_.threads}, {"ranks", opt_.mpi_size}};
    if (opt_.mpi_rank == 0) write_outputs(out, base, after);
    return out;
  }

 private:
  // Runs (or reads from the cache) the model for candidate configurations, every condition and repeat.
  void simulate(const std::vector<std::pair<std::string, double>>& configs, const std::string& stage) {
    std::vector<sim::RunJob> jobs;
    std::vector<std::tuple<std::string, int, int>> where;
    for (const auto& [name, theta] : configs) {
      const std::string key = config_key(name, theta);
      if (records_.count(key)) continue;
      for (int k : all_) {
        const MeasuredCondition& c = data_.conditions[k];
        for (int r = 0; r < mode_.repeats; ++r) {
          sim::RunJob j;
          j.scenario = model_;
          j.overrides = resolution_;
          j.overrides.push_back(fmt::format("cohesive_particle.diameter_m={:.17g}", c.diameter_m));
          j.overrides.push_back(fmt::format("impact.speed_m_s={:.17g}", c.speed_m_s));
          for (const auto& o : detail::candidate_overrides(st_, name, theta)) j.overrides.push_back(o);
          j.seed = mode_.seed_base + r;
          j.dir = fmt::format("runs/{}/{}_r{}", key, c.name, r);
          j.cost = std::pow(c.diameter_m, 3) * c.speed_m_s;
          jobs.push_back(j);
          where.emplace_back(key, k, r);
        }
      }
    }
    if (jobs.empty()) return;
    sim::JobOptions jo;
    jo.out_dir = opt_.out_dir;
    jo.threads = opt_.threads;
    jo.mpi_rank = opt_.mpi_rank;
    jo.mpi_size = opt_.mpi_size;
    jo.gather = opt_.allgather;
    jo.breakage_record = true;
    jo.cache_dir = cache_;
    if (opt_.progress) jo.progress = [&](int d, int t) { return opt_.progress(stage, d, t); };
    const std::vector<nlohmann::json> sums = sim::run_jobs(jobs, jo);
    for (size_t i = 0; i < jobs.size(); ++i) {
      const auto& [key, k, r] = where[i];
      if (sums[i].is_null() || !sums[i].contains("breakage_record"))
        throw std::runtime_error(fmt::format("loop: run {} did not complete (interrupted: the completed runs are in the cache, {}; run the loop again to go on)", jobs[i].dir, cache_.string()));
      if (sums[i].value("status", "complete") != "complete") throw std::runtime_error("loop: run " + jobs[i].dir + " was interrupted");
      auto& recs = records_[key];
      if (recs.empty()) recs.assign(data_.conditions.size(), std::vector<sim::BreakageRecord>(mode_.repeats));
      recs[k][r] = sim::breakage_record_from_json(sums[i]["breakage_record"]);
    }
    runs_done_ += static_cast<int>(jobs.size());
  }

  static std::string config_key(const std::string& name, double theta) { return name.empty() || theta == 0.0 ? "base" : fmt::format("{}_{:.6g}", name, theta); }

  std::vector<Shot> shots(const std::string& key, int k, const detail::PostParams& p) const {
    std::vector<Shot> s;
    for (const auto& rec : records_.at(key)[k]) s.push_back(detail::observe(rec, data_.conditions[k].speed_m_s, data_.conditions[k], p));
    return s;
  }

  Preds preds_sim(const std::string& name, double theta) const {
    const detail::PostParams p = detail::candidate_post(st_, "", 0.0);
    Preds out;
    for (int k : all_) out.push_back(predict(shots(config_key(name, theta), k, p), elems_[k]));
    return out;
  }

  // The model's predictions for a candidate at theta: post-run effects on the base records, simulated
  // ones interpolated linearly between their grid points (0 = the base model).
  Preds preds(const LoopCandidate& c, double theta) const {
    if (!c.simulated) {
      const detail::PostParams p = detail::candidate_post(st_, c.name, theta);
      Preds out;
      for (int k : all_) out.push_back(predict(shots("base", k, p), elems_[k]));
      return out;
    }
    std::vector<double> xs{0.0};
    for (double g : c.grid)
      if (records_.count(config_key(c.name, g))) xs.push_back(g);
    if (theta <= xs.front()) return preds_sim(c.name, xs.front());
    for (size_t i = 1; i < xs.size(); ++i)
      if (theta <= xs[i]) {
        const Preds a = preds_sim(c.name, xs[i - 1]), b = preds_sim(c.name, xs[i]);
        Preds out;
        for (size_t k = 0; k < a.size(); ++k) out.push_back(lerp(a[k], b[k], (theta - xs[i - 1]) / (xs[i] - xs[i - 1])));
        return out;
      }
    return preds_sim(c.name, xs.back());
  }

  // Memoised predictions (golden-section search revisits values).
  const Preds& preds_cached(const LoopCandidate& c, double theta) {
    auto& m = memo_[c.name];
    auto it = m.find(theta);
    if (it == m.end()) it = m.emplace(theta, preds(c, theta)).first;
    return it->second;
  }

  void fit(CandidateResult& cr) {
    const LoopCandidate& c = *cr.c;
    double hi = c.hi;
    if (c.simulated) hi = std::min(hi, c.grid.back());  // no extrapolation past the last simulated point
    auto fit_on = [&](const std::vector<int>& conds) {
      return minimise([&](double t) { return chi2_over(preds_cached(c, t), elems_, conds); }, c.lo, hi, c.grid);
    };
    const auto [theta, chi2] = fit_on(all_);
    cr.theta = theta;
    cr.chi2 = chi2;
    // Interval: chi2 <= chi2_min + 1 on a fine scan.
    cr.theta_lo = cr.theta_hi = theta;
    for (int i = 0; i <= 200; ++i) {
      const double t = c.lo + (hi - c.lo) * i / 200.0;
      if (chi2_over(preds_cached(c, t), elems_, all_) <= chi2 + 1.0) cr.theta_lo = std::min(cr.theta_lo, t), cr.theta_hi = std::max(cr.theta_hi, t);
    }
    // Leave one condition out (one condition only: nothing to hold out; the in-sample chi2 stands in, AIC).
    cr.chi2_held_out = 0.0;
    if (all_.size() < 2) {
      cr.chi2_held_out = chi2;
      cr.theta_held_out = {theta};
    }
    for (int k : all_.size() < 2 ? std::vector<int>{} : all_) {
      std::vector<int> rest;
      for (int q : all_)
        if (q != k) rest.push_back(q);
      const double t = rest.empty() ? 0.0 : fit_on(rest).first;
      cr.theta_held_out.push_back(t);
      cr.chi2_held_out += chi2_of(preds_cached(c, t)[k], elems_[k]);
    }
    cr.score = cr.chi2_held_out + st_.penalty_per_parameter;
    cr.fitted = true;
  }

  // The measured numbers per condition, one degree of freedom each.
  void build_elements() {
    for (int k : all_) {
      const MeasuredCondition& c = data_.conditions[k];
      CondElems ce;
      if (!c.retained_fraction.empty()) {  // the classes a piece of the feed can be retained on
        const std::vector<double> series = detail::sieve_series(c);
        // A single sub-sphere's size is the model's resolution, not a measured size: the classes its
        // sizes (the model's sub-sphere diameters) fall in are compared as one.
        auto class_of = [&](double size_mm) {
          size_t j = 0;
          while (j + 1 < series.size() && series[j] >= size_mm) ++j;
          return static_cast<int>(j);
        };
        const int band_first = class_of(sub_diameter_max_mm_), band_last = class_of(sub_diameter_min_mm_);
        for (int j = 0; j < static_cast<int>(c.retained_fraction.size()); ++j) {
          if (series[j] >= 1e3 * c.diameter_m) continue;
          const int last = j == band_first ? std::max(j, band_last) : j;
          double mean = 0.0, var = 0.0;
          for (int q = j; q <= last; ++q) mean += c.retained_fraction[q].mean, var += c.retained_fraction[q].sem() * c.retained_fraction[q].sem();
          Elem e{kPsd, j, last, mean, std::sqrt(var), st_.floor_psd_abs + st_.floor_psd_rel * mean, 1.0};
          ce.elems.push_back(e);
          ++ce.dof;
          j = last;
        }
      }
      auto scalar = [&](int g, const std::optional<Stat>& v, double floor) {
        if (!v) return;
        ce.elems.push_back({g, 0, 0, v->mean, v->sem(), floor, 1.0});
        ++ce.dof;
      };
      scalar(kPieces, c.pieces, st_.floor_pieces);
      scalar(kCrushingRatio, c.crushing_ratio, c.crushing_ratio ? st_.floor_crushing_ratio_rel * std::abs(c.crushing_ratio->mean) : 0.0);
      scalar(kSandRatio, c.sand_ratio, st_.floor_sand_ratio);
      scalar(kVelocity, c.velocity_mps, c.velocity_mps ? st_.floor_velocity_rel * std::abs(c.velocity_mps->mean) : 0.0);
      scalar(kMassShare, c.mass_share, st_.floor_mass_share);
      elems_.push_back(ce);
    }
  }

  nlohmann::json condition_json(int k, const Pred& before, const Pred& after) const {
    const MeasuredCondition& c = data_.conditions[k];
    const CondElems& ce = elems_[k];
    const std::vector<double> zb = residuals(before, ce), za = residuals(after, ce);
    nlohmann::json obs = nlohmann::json::array();
    for (size_t i = 0; i < ce.elems.size(); ++i) {
      const Elem& e = ce.elems[i];
      obs.push_back({{"observable", kGroupName[e.group]}, {"class", e.group == kPsd ? nlohmann::json(detail::sieve_series(c)[e.cls_last]) : nlohmann::json()},
                     {"measured", e.data_mean}, {"measured_sem", e.data_sem}, {"model_before", before.mean[i]}, {"model_before_sem", before.sem[i]},
                     {"model_after", after.mean[i]}, {"model_after_sem", after.sem[i]}, {"z_before", zb[i] / std::sqrt(e.weight)},
                     {"z_after", za[i] / std::sqrt(e.weight)}});
    }
    return {{"name", c.name}, {"diameter_m", c.diameter_m}, {"speed_m_s", c.speed_m_s}, {"repeats_measured", c.repeats},
            {"chi2_before", chi2_of(before, ce)}, {"chi2_after", chi2_of(after, ce)}, {"dof", ce.dof}, {"observables", obs}};
  }

  void write_outputs(const nlohmann::json& out, const Preds& before, const Preds& after) const;

  // Raw data of a condition measured by imaging/ with the camera file beside it (camera.yaml): the
  // velocity from its frames, the PSD from its tray photo (sizes on the tray plane z = 0), each one
  // measurement (n = 1; the velocity's sem its fit uncertainty). Numbers in the file take precedence.
  void measure_raw(MeasuredCondition& c) const {
    const fs::path dir = opt_.out_dir / "measured" / c.name;
    if (!c.frames.empty() && !c.velocity_mps) {
      imaging::SizeOptions so;
      so.input = c.frames;
      so.calib = (fs::is_directory(c.frames) ? c.frames : c.frames.parent_path()) / "camera.yaml";
      so.out_dir = dir / "frames";
      so.sizing_file = opt_.sizing_file;
      so.threads = opt_.threads;
      const nlohmann::json r = imaging::size_command(so);
      if (!r["velocity"]["measured"].get<bool>())
        throw InputError(data_.source_file, 0, "conditions." + c.name + ".frames", "expected frames a velocity can be measured from: " + r["velocity"].value("reason", std::string()));
      c.velocity_mps = Stat{r["velocity"]["velocity_mps"].get<double>(), r["velocity"]["uncertainty_mps"].get<double>(), 1};
    }
    if (!c.tray_photo.empty() && c.retained_fraction.empty()) {
      imaging::SizeOptions so;
      so.input = c.tray_photo;
      so.calib = c.tray_photo.parent_path() / "camera.yaml";
      if (fs::exists(c.tray_photo.parent_path() / "background.png")) so.background = c.tray_photo.parent_path() / "background.png";
      so.out_dir = dir / "tray";
      so.sizing_file = opt_.sizing_file;
      so.plane_normal = cv::Vec3d(0, 0, 1);
      so.threads = opt_.threads;
      imaging::SizingResult det;
      imaging::size_command(so, &det);
      const std::vector<double> series = detail::sieve_series(c);
      const imaging::Psd psd = imaging::particle_psd(det.particles, std::vector<double>(series.begin(), series.end() - 1));
      c.sieve_mm = series;
      for (double w : psd.retained_fraction) c.retained_fraction.push_back({w, 0.0, 1});
    }
  }

  LoopOptions opt_;
  fs::path model_, cache_;
  LoopSettings st_;
  ModeSettings mode_;
  MeasuredData data_;
  std::vector<std::string> resolution_;
  double sub_diameter_min_mm_ = 0.0, sub_diameter_max_mm_ = 0.0;  // the model's sub-spheres at its resolution
  std::vector<int> all_;
  std::vector<CondElems> elems_;
  std::map<std::string, std::vector<std::vector<sim::BreakageRecord>>> records_;  // config -> [condition][repeat]
  std::map<std::string, std::map<double, Preds>> memo_;
  int runs_done_ = 0;
};

void Loop::write_outputs(const nlohmann::json& out, const Preds& before, const Preds& after) const {
  const fs::path plots = opt_.out_dir / "plots";
  fs::create_directories(plots);
  // Cumulative passing per condition (error bars: the classes' standard errors combined in quadrature).
  std::string gp = "set terminal pngcairo size 1400,900 font ',10' noenhanced\nset output 'psd.png'\n";
  const int n = static_cast<int>(all_.size()), cols = n <= 2 ? n : (n <= 4 ? 2 : (n <= 6 ? 3 : 4)), rows = (n + cols - 1) / cols;
  gp += fmt::format("set multiplot layout {},{} title 'Measured and model PSD, before and after ({})'\nset logscale x\nset grid\nset key bottom right\n"
                    "set xlabel 'sieve (mm)'\nset ylabel 'cumulative passing'\nset yrange [0:1.05]\n",
                    rows, cols, out["effect"].get<std::string>());
  bool any_psd = false;
  for (int k : all_) {
    const auto& c = data_.conditions[k];
    if (c.retained_fraction.empty()) continue;
    any_psd = true;
    const std::vector<double> series = detail::sieve_series(c);
    std::string dat = "# sieve_mm measured measured_err before after\n";
    // Passing sieve j sums the classes below it, or 1 minus those above: the classes' standard errors in
    // quadrature over the shorter side (they are anti-correlated: the fractions sum to 1).
    double pm = 1.0, pb = 1.0, pa = 1.0, total_var = 0.0, var_above = 0.0;
    for (const auto& w : c.retained_fraction) total_var += w.sem() * w.sem();
    for (size_t j = 0; j + 1 < series.size(); ++j) {
      double wb = 0.0, wa = 0.0;
      bool inside = false;  // inside a merged class: no point at this sieve
      for (size_t i = 0; i < elems_[k].elems.size(); ++i) {
        const Elem& e = elems_[k].elems[i];
        if (e.group != kPsd) continue;
        if (e.cls_last == static_cast<int>(j)) wb = before[k].mean[i], wa = after[k].mean[i];
        if (e.cls <= static_cast<int>(j) && static_cast<int>(j) < e.cls_last) inside = true;
      }
      pm -= c.retained_fraction[j].mean;
      pb -= wb;
      pa -= wa;
      var_above += c.retained_fraction[j].sem() * c.retained_fraction[j].sem();
      const double var = std::min(var_above, std::max(0.0, total_var - var_above));
      if (series[j] < 1.5 * 1e3 * c.diameter_m && !inside)
        dat += fmt::format("{} {} {} {} {}\n", series[j], std::max(pm, 0.0), std::sqrt(var), std::max(pb, 0.0), std::max(pa, 0.0));
    }
    const std::string file = fmt::format("psd_{}.dat", c.name);
    write_file_atomic(plots / file, dat);
    gp += fmt::format("set title '{}: D = {:g} mm, v = {:g} m/s'\nplot '{}' using 1:2:3 with yerrorbars pt 7 lc rgb 'black' title 'measured', "
                      "'' using 1:4 with linespoints lw 2 lc rgb '#d62728' title 'model before', '' using 1:5 with linespoints lw 2 lc rgb '#1f77b4' title 'model after'\n",
                      c.name, 1e3 * c.diameter_m, c.speed_m_s, file);
  }
  gp += "unset multiplot\n";
  // Scalar observables: one panel per observable, conditions along x.
  std::string gs = "set terminal pngcairo size 1400,900 font ',10' noenhanced\nset output 'observables.png'\n";
  std::vector<int> present;
  for (int g = kPieces; g < kGroups; ++g)
    for (int k : all_)
      for (const auto& e : elems_[k].elems)
        if (e.group == g && std::find(present.begin(), present.end(), g) == present.end()) present.push_back(g);
  const int m = static_cast<int>(present.size()), mc = m <= 2 ? std::max(m, 1) : (m <= 4 ? 2 : 3), mr = (std::max(m, 1) + mc - 1) / mc;
  gs += fmt::format("set multiplot layout {},{} title 'Measured and model, before and after ({})'\nset grid\nset key outside top center horizontal\nset xtics rotate by -30\n", mr, mc,
                    out["effect"].get<std::string>());
  for (int g : present) {
    std::string dat = "# index measured err before before_err after after_err name\n";
    for (int k : all_)
      for (size_t i = 0; i < elems_[k].elems.size(); ++i) {
        const Elem& e = elems_[k].elems[i];
        if (e.group != g) continue;
        dat += fmt::format("{} {} {} {} {} {} {} {}\n", k, e.data_mean, e.data_sem, before[k].mean[i], before[k].sem[i], after[k].mean[i], after[k].sem[i],
                           data_.conditions[k].name);
      }
    const std::string file = fmt::format("{}.dat", kGroupName[g]);
    write_file_atomic(plots / file, dat);
    gs += fmt::format("set title '{}'\nset xrange [-0.5:{}]\nplot '{}' using 1:2:3:xtic(8) with yerrorbars pt 7 ps 1.2 lc rgb 'black' title 'measured', "
                      "'' using ($1-0.15):4:5 with yerrorbars pt 5 lc rgb '#d62728' title 'model before', '' using ($1+0.15):6:7 with yerrorbars pt 9 lc rgb '#1f77b4' title 'model after'\n",
                      kGroupName[g], n - 0.5, file);
  }
  gs += "unset multiplot\n";
  if (any_psd) write_file_atomic(plots / "psd.gp", gp);
  if (m > 0) write_file_atomic(plots / "observables.gp", gs);
  std::vector<std::string> pngs;
  for (const char* name : {"psd", "observables"}) {
    if (!fs::exists(plots / (std::string(name) + ".gp"))) continue;
    const std::string cmd = fmt::format("cd '{}' && gnuplot {}.gp > /dev/null 2>&1", plots.string(), name);
    if (std::system(cmd.c_str()) == 0 && fs::exists(plots / (std::string(name) + ".png"))) pngs.push_back(std::string("plots/") + name + ".png");
  }
  std::string csv = "condition,diameter_m,speed_m_s,observable,sieve_mm,measured,measured_sem,model_before,model_before_sem,model_after,model_after_sem,z_before,z_after\n";
  for (const auto& c : out["conditions"])
    for (const auto& o : c["observables"])
      csv += fmt::format("{},{:g},{:g},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.4f},{:.4f}\n", c["name"].get<std::string>(), c["diameter_m"].get<double>(),
                         c["speed_m_s"].get<double>(), o["observable"].get<std::string>(), o["class"].is_null() ? "" : fmt::format("{:g}", o["class"].get<double>()),
                         o["measured"].get<double>(), o["measured_sem"].get<double>(), o["model_before"].get<double>(), o["model_before_sem"].get<double>(),
                         o["model_after"].get<double>(), o["model_after_sem"].get<double>(), o["z_before"].get<double>(), o["z_after"].get<double>());
  write_file_atomic(opt_.out_dir / "residuals.csv", csv);
  nlohmann::json j = out;
  j["plots"] = pngs;
  j["table"] = "residuals.csv";
  write_json_atomic(opt_.out_dir / "loop.json", j);

  std::string md = fmt::format("# Model-measurement loop: {}\n\nMeasured: `{}`; model: `{}` ({} mode: resolution x{:g}, {} repeats per condition, seeds {}..{}).\n\n",
                               out["effect"].get<std::string>(), data_.source_file, model_.string(), out["mode"].get<std::string>(), mode_.resolution_scale,
                               mode_.repeats, mode_.seed_base, mode_.seed_base + mode_.repeats - 1);
  md += fmt::format("**Outcome: {}.** {}.\n\n| | error (sqrt(chi2/N), N = {} measured numbers) |\n|---|---|\n| before | {:.3f} |\n| after (in sample) | {:.3f} |\n| after (held out) | {:.3f} |\n\n",
                    out["effect"].get<std::string>(), out["reason"].get<std::string>(), out["dof"].get<int>(), out["error_before"].get<double>(),
                    out["error_after"].get<double>(), out["error_after_held_out"].get<double>());
  for (const auto& [name, p] : out["parameters"].items())
    md += fmt::format("Fitted `{}` = {:.4g} {} (chi2 + 1 interval {:.4g} .. {:.4g}).\n\n", name, p["value"].get<double>(), p["unit"].get<std::string>(),
                      p["lo"].get<double>(), p["hi"].get<double>());
  md += "## Candidates (by the share of the residual their signature explains)\n\n| candidate | share | fitted parameter | error in sample | error held out | score (held-out chi2 + penalty) |\n|---|---|---|---|---|---|\n";
  md += fmt::format("| base model | - | - | {:.3f} | {:.3f} | {:.1f} |\n", out["error_before"].get<double>(), out["error_before"].get<double>(), out["chi2_before"].get<double>());
  for (const auto& c : out["candidates"]) {
    if (c["fitted"].get<bool>())
      md += fmt::format("| {} | {:.2f} | {} = {:.4g} {} | {:.3f} | {:.3f} | {:.1f} |\n", c["name"].get<std::string>(), c["residual_share"].get<double>(),
                        c["parameter"].get<std::string>(), c["parameters"][c["parameter"].get<std::string>()]["value"].get<double>(), c["unit"].get<std::string>(),
                        c["error_in_sample"].get<double>(), c["error_held_out"].get<double>(), c["score"].get<double>());
    else
      md += fmt::format("| {} | {:.2f} | not fitted (not among the leading {}) | | | |\n", c["name"].get<std::string>(), c["residual_share"].get<double>(), st_.fit_leading);
  }
  md += "\n## Conditions\n\n| condition | D (mm) | v (m/s) | chi2 before | chi2 after | measured numbers |\n|---|---|---|---|---|---|\n";
  for (const auto& c : out["conditions"])
    md += fmt::format("| {} | {:g} | {:g} | {:.2f} | {:.2f} | {} |\n", c["name"].get<std::string>(), 1e3 * c["diameter_m"].get<double>(), c["speed_m_s"].get<double>(),
                      c["chi2_before"].get<double>(), c["chi2_after"].get<double>(), c["dof"].get<int>());
  md += "\n";
  for (const auto& p : pngs) md += fmt::format("![{}]({})\n\n", p, p);
  md += "Every measured number with the model before and after and its z: `residuals.csv`.\n\n";
  md += fmt::format("Runs: {} simulated or read from the cache (`{}`); wall time {:.1f} s on {} thread(s) x {} rank(s).\n", out["runs"]["simulated_or_cached"].get<int>(),
                    cache_.string(), out["performance"]["wall_s"].get<double>(), opt_.threads, opt_.mpi_size);
  write_file_atomic(opt_.out_dir / "report.md", md);
}

}  // namespace

nlohmann::json run_loop(const LoopOptions& opt) {
  fs::create_directories(opt.out_dir);
  Loop loop(opt);
  return loop.run();
}

}  // namespace crushlab::loop
