// The loop's model runs (cached by scenario hash), its predictions with candidate effects, and raw
// measured data (frames, tray photo) measured by imaging/ (loop_engine.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "crushlab/core/error.hpp"
#include "crushlab/imaging.hpp"
#include "crushlab/sim/campaign/campaign.hpp"
#include "loop_engine.hpp"

namespace crushlab::loop {

namespace fs = std::filesystem;
using namespace stats;
using detail::Shot;

// Runs (or reads from the cache) the model for candidate configurations, every condition and repeat.
Loop::RunConfig Loop::run_config(const std::string& name, double theta) const {
  if (name == kReference) return {kReference, {}, true};
  return {config_key(name, theta), detail::candidate_overrides(st_, name, theta), false};
}

void Loop::simulate(const std::vector<RunConfig>& all_configs, const std::string& stage, const std::vector<int>& all_conds) {
  preds_memo_.clear();  // new runs may change what a key predicts
  std::vector<RunConfig> configs;
  for (const RunConfig& rc : all_configs)
    if (std::none_of(configs.begin(), configs.end(), [&](const RunConfig& c) { return c.key == rc.key; })) configs.push_back(rc);
  std::vector<int> conds, material;
  for (int k : all_conds) (condition(k).is_material() ? material : conds).push_back(k);
  if (!material.empty()) simulate_material(configs, stage, material);
  std::vector<sim::RunJob> jobs;
  std::vector<std::tuple<std::string, int, int, int>> where;  // key, condition, repeat, the config's repeats
  for (const RunConfig& rc : configs) {
    const std::string& key = rc.key;
    for (int k : conds) {
      if (records_.count(key) && !records_.at(key)[k].empty()) continue;
      const MeasuredCondition& c = condition(k);
      for (int r = 0; r < repeats_of(rc); ++r) {
        sim::RunJob j;
        j.scenario = model_;
        j.overrides = rc.reference ? reference_ : resolution_;
        j.overrides.push_back(fmt::format("cohesive_particle.diameter_m={:.17g}", c.diameter_m));
        j.overrides.push_back(fmt::format("impact.speed_m_s={:.17g}", c.speed_m_s));
        for (const auto& o : rc.overrides) j.overrides.push_back(o);
        j.seed = mode_.seed_base + r;
        j.dir = fmt::format("runs/{}/{}_r{}", key, c.name, r);
        j.cost = std::pow(c.diameter_m, 3) * c.speed_m_s;
        jobs.push_back(j);
        where.emplace_back(key, k, r, repeats_of(rc));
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
  jo.packs = &packs_;
  if (opt_.progress) jo.progress = [&](int d, int t) { return opt_.progress(stage, d, t); };
  const std::vector<nlohmann::json> sums = sim::run_jobs(jobs, jo);
  for (size_t i = 0; i < jobs.size(); ++i) {
    const auto& [key, k, r, reps] = where[i];
    if (sums[i].is_null() || !sums[i].contains("breakage_record"))
      throw std::runtime_error(fmt::format("loop: run {} did not complete (interrupted: the completed runs are in the cache, {}; run the loop again to go on)", jobs[i].dir, cache_.string()));
    if (sums[i].value("status", "complete") != "complete") throw std::runtime_error("loop: run " + jobs[i].dir + " was interrupted");
    auto& recs = records_[key];
    if (recs.empty()) recs.resize(data_.conditions.size() + design_.size());
    if (recs[k].empty()) recs[k].resize(reps);
    recs[k][r] = sim::breakage_record_from_json(sums[i]["breakage_record"]);
  }
  runs_done_ += static_cast<int>(jobs.size());
}

const MeasuredCondition& Loop::condition(int k) const {
  const int n = static_cast<int>(data_.conditions.size());
  return k < n ? data_.conditions[k] : design_[k - n];
}

std::vector<Shot> Loop::shots(const std::string& key, int k, const detail::PostParams& p) const {
  if (condition(k).is_material()) return material_.at(key)[k];  // no post-run effect acts on a rock test
  // The condition's records sieved once per (comminution, sizing bias): the fit's other parameters
  // (velocity bias, fines lost) reuse it; a record, once run, never changes (simulate skips it). The
  // same bits as observe.
  const std::vector<sim::BreakageRecord>& recs = records_.at(key)[k];
  if (sieved_memo_.size() > kSievedMemoMax) sieved_memo_.clear();
  auto [it, fresh] = sieved_memo_.try_emplace(fmt::format("{}#{}#{}", key, k, detail::sieve_key(p)));
  if (fresh)
    for (const auto& rec : recs) it->second.push_back(detail::sieve_shot(rec, condition(k), p));
  std::vector<Shot> s;
  for (size_t r = 0; r < recs.size(); ++r)
    s.push_back(detail::observe_sieved(it->second[r], recs[r].feed_diameter_m, condition(k).speed_m_s, condition(k), p));
  return s;
}

Preds Loop::preds_of(const std::string& key, const detail::PostParams& p) const {
  Preds out;
  for (int k : all_) out.push_back(predict(shots(key, k, p), elems_[k]));
  return out;
}

// The model's predictions with the candidates `set` at theta: post-run effects composed and applied to
// the kept records, a simulated one (at most one) interpolated linearly between its grid points (0 =
// the base model); the resolution correction added (corrected()).
Preds Loop::preds(const std::vector<int>& set, const std::vector<double>& theta) const {
  std::string key;
  for (size_t j = 0; j < set.size(); ++j) key += fmt::format("{}:{:.17g};", set[j], theta[j]);
  auto it = preds_memo_.find(key);
  if (it != preds_memo_.end()) return it->second;
  if (preds_memo_.size() > kPredsMemoMax) preds_memo_.clear();  // the bootstrap's refits visit many new values
  return preds_memo_.emplace(key, corrected(preds_uncached(set, theta))).first->second;
}

Preds Loop::preds_uncached(const std::vector<int>& set, const std::vector<double>& theta) const {
  if (st_.joint.on) {  // the emulator (loop_joint.cpp), the candidates outside the set off
    std::vector<double> full(st_.candidates.size(), 0.0);
    for (size_t j = 0; j < set.size(); ++j) full[set[j]] = theta[j];
    return emulate(joint_unit(full));
  }
  detail::PostParams post = detail::candidate_post(st_, "", 0.0);
  const LoopCandidate* simc = nullptr;
  double t = 0.0;
  for (size_t j = 0; j < set.size(); ++j) {
    const LoopCandidate& c = st_.candidates[set[j]];
    if (c.simulated) {
      if (simc) throw std::logic_error("loop: two simulated effects in one set");
      simc = &c, t = theta[j];
    } else {
      detail::apply_post(c.name, theta[j], post);
    }
  }
  if (!simc || t == 0.0) return preds_of("base", post);
  std::vector<double> xs{0.0};
  for (double g : simc->grid) xs.push_back(g);
  if (t <= xs.front()) return preds_of(config_key(simc->name, xs.front()), post);
  for (size_t i = 1; i < xs.size(); ++i)
    if (t <= xs[i]) {
      const Preds a = preds_of(config_key(simc->name, xs[i - 1]), post), b = preds_of(config_key(simc->name, xs[i]), post);
      Preds out;
      for (size_t k = 0; k < a.size(); ++k) out.push_back(lerp(a[k], b[k], (t - xs[i - 1]) / (xs[i] - xs[i - 1])));
      return out;
    }
  return preds_of(config_key(simc->name, xs.back()), post);
}

// Raw data of a condition measured by the lab chain (imaging/lab_chain.hpp), with the camera file
// beside it: the velocity from its frames (n = 1; the sem its fit uncertainty); the coarse fraction's
// split from its tray photo: the photo shows the fragments retained on the lab sieve, so the
// condition's psd (the classes as sieved, the coarse ones weighed together in any split) comes with
// it, and the photo redistributes the coarse classes' total over them. Numbers in the file that
// the raw data would give take precedence (a velocity given is not measured again).
void Loop::measure_raw(MeasuredCondition& c) const {
  const fs::path dir = opt_.out_dir / "measured" / c.name;
  const std::string key = "conditions." + c.name;
  if (!c.frames.empty() && !c.velocity_mps) {
    const imaging::FlightVelocity v = imaging::measure_flight(c.frames, dir / "frames", opt_.sizing_file, opt_.threads);
    if (!v.measured) throw InputError(c.file, c.line, key + ".frames", "expected frames a velocity can be measured from: " + v.reason);
    c.velocity_mps = Stat{v.velocity_mps, v.uncertainty_mps, 1};
  }
  if (c.tray_photo.empty()) return;  // load_measured made sure a psd with the lab sieve comes with a tray photo
  const std::vector<double> series = detail::sieve_series(c);
  const imaging::SizingResult det = imaging::size_tray_photo(c.tray_photo, dir / "tray", opt_.sizing_file, opt_.threads);
  double coarse = 0.0;
  std::vector<double> sieved;
  for (size_t k = 0; k < series.size(); ++k) {
    if (imaging::coarse_class(series[k])) coarse += c.retained_fraction[k].mean;
    sieved.push_back(c.retained_fraction[k].mean);
  }
  if (coarse > 0.0 && det.particles.empty())
    throw InputError(c.file, c.line, key + ".tray_photo", "expected fragments on the tray photo (the psd has a coarse fraction)");
  const std::vector<double> lab = imaging::lab_psd_kg(std::vector<double>(series.begin(), series.end() - 1), sieved, coarse, det.particles);
  for (size_t k = 0; k < series.size(); ++k)
    if (imaging::coarse_class(series[k])) c.retained_fraction[k] = {lab[k], 0.0, c.retained_fraction[k].n};
}

}  // namespace crushlab::loop
