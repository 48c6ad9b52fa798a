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
#include "loop_report.hpp"
#include "loop_stats.hpp"

namespace crushlab::loop {

namespace fs = std::filesystem;
using detail::Shot;

namespace {

using namespace stats;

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
    if (opt_.mpi_rank == 0) LoopReport{opt_, model_, st_, mode_, data_, all_, elems_, cache_}.write(out, base, after);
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


  // Raw data of a condition measured by the lab chain (imaging/lab_chain.hpp), with the camera file
  // beside it: the velocity from its frames (n = 1; the sem its fit uncertainty); the coarse fraction's
  // split from its tray photo: the photo shows the fragments retained on the lab sieve, so the
  // condition's psd (the classes as sieved, the coarse ones weighed together in any split) comes with
  // it, and the photo redistributes the coarse classes' total over them. Numbers in the file that
  // the raw data would give take precedence (a velocity given is not measured again).
  void measure_raw(MeasuredCondition& c) const {
    const fs::path dir = opt_.out_dir / "measured" / c.name;
    const std::string key = "conditions." + c.name;
    if (!c.frames.empty() && !c.velocity_mps) {
      const imaging::FlightVelocity v = imaging::measure_flight(c.frames, dir / "frames", opt_.sizing_file, opt_.threads);
      if (!v.measured) throw InputError(data_.source_file, 0, key + ".frames", "expected frames a velocity can be measured from: " + v.reason);
      c.velocity_mps = Stat{v.velocity_mps, v.uncertainty_mps, 1};
    }
    if (c.tray_photo.empty()) return;  // load_measured made sure a psd with the lab sieve comes with a tray photo
    const std::vector<double> series = detail::sieve_series(c);
    const imaging::SizingResult det = imaging::size_tray_photo(c.tray_photo, dir / "tray", opt_.sizing_file, opt_.threads);
    double coarse = 0.0;
    for (size_t k = 0; k < series.size(); ++k)
      if (series[k] >= imaging::kLabSieveMm) coarse += c.retained_fraction[k].mean;
    if (coarse > 0.0 && det.particles.empty())
      throw InputError(data_.source_file, 0, key + ".tray_photo", "expected fragments on the tray photo (the psd has a coarse fraction)");
    const std::vector<double> split = imaging::split_weighed_mass(det.particles, std::vector<double>(series.begin(), series.end() - 1), coarse);
    for (size_t k = 0; k < series.size(); ++k)
      if (series[k] >= imaging::kLabSieveMm) c.retained_fraction[k] = {split[k], 0.0, c.retained_fraction[k].n};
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


}  // namespace

nlohmann::json run_loop(const LoopOptions& opt) {
  fs::create_directories(opt.out_dir);
  Loop loop(opt);
  return loop.run();
}

}  // namespace crushlab::loop
