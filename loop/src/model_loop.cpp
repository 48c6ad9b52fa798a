// `crushlab loop`: the run — the model at the measured conditions, the selection of effects, the
// outcome, loop.json (the steps' engine: loop_engine.hpp).
#include "crushlab/loop/model_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/core/run_dir.hpp"
#include "crushlab/sim/scenario/scenario.hpp"
#include "loop_engine.hpp"
#include "loop_report.hpp"

namespace crushlab::loop {

namespace fs = std::filesystem;
using namespace stats;

Loop::Loop(const LoopOptions& opt) : opt_(opt) {
  if (opt.model.empty() || opt.settings.empty()) throw std::invalid_argument("run_loop: the model scenario and the loop settings file are required");
  model_ = opt.model;
  st_ = load_loop_settings(opt.settings);
  mode_ = opt.quick ? st_.quick : st_.full;
  data_ = load_measured(opt.measured);
  for (auto& c : data_.conditions) measure_raw(c);
  resolution_ = resolution_overrides(model_, mode_.resolution_scale);
  if (mode_.reference_scale > 0.0) reference_ = resolution_overrides(model_, mode_.reference_scale);
  const sim::Scenario m = sim::load_scenario(model_, resolution_, std::nullopt, false);
  sub_diameter_min_mm_ = 2e3 * *std::min_element(m.particle.spec.sub_radii_m.begin(), m.particle.spec.sub_radii_m.end());
  sub_diameter_max_mm_ = 2e3 * *std::max_element(m.particle.spec.sub_radii_m.begin(), m.particle.spec.sub_radii_m.end());
  cache_ = opt.cache_dir.empty() ? opt.out_dir / "cache" : opt.cache_dir;
  for (int k = 0; k < static_cast<int>(data_.conditions.size()); ++k) all_.push_back(k);
  for (double d : st_.design_diameters_m)
    for (double v : st_.design_speeds_m_s) {
      MeasuredCondition g;
      g.name = fmt::format("design_d{:g}_v{:g}", 1e3 * d, v);
      g.diameter_m = d, g.speed_m_s = v, g.repeats = mode_.repeats;
      design_.push_back(g);
    }
}

std::string Loop::config_key(const std::string& name, double theta) {
  if (name == kReference) return name;
  return name.empty() || theta == 0.0 ? "base" : fmt::format("{}_{:.6g}", name, theta);
}

nlohmann::json Loop::run() {
  const auto t0 = std::chrono::steady_clock::now();
  // 1. The base model and every simulated candidate's grid, in one batch.
  std::vector<RunConfig> batch{run_config("", 0.0)};
  if (st_.joint.on) {
    for (const RunConfig& rc : joint_first_wave()) batch.push_back(rc);  // loop_joint.cpp: no grids, a joint design
  } else {
    for (const auto& c : st_.candidates)
      for (double g : c.grid) batch.push_back(run_config(c.name, g));
  }
  if (mode_.reference_scale > 0.0) batch.push_back(run_config(kReference, 0.0));
  simulate(batch, st_.joint.on ? "base, joint design and reference" : "base, candidates and reference", all_);
  // The floors' further seeds, after the batch: their first repeats are the base and reference runs (cached).
  if (extra_floor_seeds())
    simulate({{kFloorBase, {}, false, mode_.floor_seeds()}, {kFloorReference, {}, true, mode_.floor_seeds()}}, "the resolution floors' seeds", all_);
  build_elements();
  const nlohmann::json resolution = measure_resolution_floors();
  const nlohmann::json joint = st_.joint.on ? joint_waves() : nlohmann::json();  // loop_joint.cpp: the waves and the emulator
  const int dof = informative_count();

  // 2. Forward stepwise selection over the candidates (loop_select.hpp), the statistics calibrated on
  // null data, the discrepancy at the fit; in a joint calibration the fit runs.
  select::Space space = selection_space();
  Selection sel = select_effects(space, dof);
  const Preds& base = sel.base;
  const double chi2_base = sel.chi2_base;
  const NullCalibration& nc = sel.nc;
  std::vector<select::Step>& steps = sel.steps;
  const nlohmann::json& discrepancy = sel.discrepancy;
  const nlohmann::json& fit_runs = sel.fit_runs;
  const int evaluations = sel.evaluations;
  const nlohmann::json& null = nc.json;
  select::Objective obj(space);  // under the floors as they now are
  const select::SetFit& final_fit = steps.back().fit;

  // 3. The outcome (loop_verdict.cpp).
  const double p_base = null.value("calibrated", false) ? null["p_calibrated"].get<double>() : chi2_p_value(chi2_base, dof);
  const Verdict v = verdict(steps, space, chi2_base, dof, p_base);
  const std::vector<std::string>& adopted = v.adopted;
  const std::string& effect = v.outcome;
  std::string reason = v.reason;
  const double p_final = steps.back().p;
  // What the measured conditions could not have revealed: each candidate's largest signature over its
  // evaluated range below the threshold; and where on the design grid it would show (the shot to make next).
  std::vector<double> signature(st_.candidates.size(), 0.0);
  std::vector<int> unseen;
  for (size_t c = 0; c < st_.candidates.size(); ++c) {
    const LoopCandidate& lc = st_.candidates[c];
    signature[c] = select::largest_signature(obj, static_cast<int>(c), lc.simulated ? lc.grid : std::vector<double>{lc.lo, lc.hi});
    const bool adopted_c = std::find(final_fit.set.begin(), final_fit.set.end(), static_cast<int>(c)) != final_fit.set.end();
    if (signature[c] <= st_.min_improvement && !adopted_c) unseen.push_back(static_cast<int>(c));
  }
  const nlohmann::json next = next_shots(unseen);
  for (int c : unseen) {
    const std::string& n = st_.candidates[c].name;
    if (!st_.candidates[c].acts_alone) {  // its signature alone is nil by construction, not a finding
      reason += fmt::format("; {}: acts only beside another candidate (its signature alone, chi2 {:.1f}, says nothing of it)", n, signature[c]);
      continue;
    }
    reason += fmt::format("; {}: not identifiable at these conditions (its largest signature, chi2 {:.1f}, is below {:g}){}", n, signature[c], st_.min_improvement,
                          !next.contains(n) ? std::string()
                          : next[n]["reveals"].get<bool>()
                              ? fmt::format(", largest at D = {:g} mm, v = {:g} m/s (chi2 {:.1f} with {} shots): the shot to make next", 1e3 * next[n]["diameter_m"].get<double>(),
                                            next[n]["speed_m_s"].get<double>(), next[n]["signature_chi2"].get<double>(), mode_.repeats)
                              : fmt::format(", and no condition of the design grid reveals it either (largest chi2 {:.1f}, at D = {:g} mm, v = {:g} m/s)",
                                            next[n]["signature_chi2"].get<double>(), 1e3 * next[n]["diameter_m"].get<double>(), next[n]["speed_m_s"].get<double>()));
  }
  const bool named = !adopted.empty() && effect != "unexplained";
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto err = [&](double chi2) { return std::sqrt(chi2 / std::max(dof, 1)); };
  nlohmann::json out = header_json();
  out["dof"] = dof;
  out["numbers"] = numbers_json();
  out["resolution_floors"] = resolution;
  out["null"] = null;
  if (st_.joint.on) {
    out["joint"] = joint;
    out["joint"]["fit_runs"] = fit_runs;
    out["joint"]["fit_run"] = fit_runs.back();
  }
  out["discrepancy_at_fit"] = discrepancy;
  out["error_before"] = err(chi2_base);
  out["error_after"] = err(named ? final_fit.chi2 : chi2_base);
  out["error_after_held_out"] = err(named ? final_fit.chi2_held_out : chi2_base);
  out["chi2_before"] = chi2_base;
  out["p_before"] = p_base;
  out["effect"] = effect;
  out["effects"] = named ? nlohmann::json(adopted) : nlohmann::json::array();
  out["reason"] = reason;
  out["partial_reasons"] = v.partial_reasons;
  out["model_discrepancies"] = v.discrepancies;
  out["largest_residuals_after"] = v.largest_after;
  out["alternatives"] = v.alternatives;
  out["coherent_shifts"] = v.shifts;
  out["shpb_rates"] = rate_coverage();
  out["parameters"] = nlohmann::json::object();
  const std::vector<nlohmann::json> boot = named ? bootstrap_intervals(space, final_fit) : std::vector<nlohmann::json>{};
  if (named)
    for (size_t j = 0; j < final_fit.set.size(); ++j) {
      nlohmann::json& pj = out["parameters"][st_.candidates[final_fit.set[j]].parameter] = parameter_json(final_fit, j, final_fit.intervals[j]);
      if (!boot[j].is_null()) pj["bootstrap"] = boot[j];
      if (p_final <= st_.alpha) pj["note"] = "the fit stays beyond the noise: the chi2 + 1 interval is not scaled for it and is too narrow";
      if (v.at_bound[j]) pj["at_bound"] = true;
    }
  out["steps"] = nlohmann::json::array();
  for (size_t i = 0; i < steps.size(); ++i) out["steps"].push_back(step_json(steps[i], static_cast<int>(i), err));
  out["candidates"] = nlohmann::json::array();
  for (const auto& t : steps[0].tries) out["candidates"].push_back(candidate_json(t, signature[t.cand], err));
  out["not_identifiable_at_these_conditions"] = nlohmann::json::array();
  for (int c : unseen) out["not_identifiable_at_these_conditions"].push_back(st_.candidates[c].name);
  out["next_shot"] = next;
  out["base"] = {{"error_in_sample", err(chi2_base)}, {"error_held_out", err(chi2_base)}, {"score", chi2_base}};
  out["conditions"] = nlohmann::json::array();
  const Preds after = named ? preds(final_fit.set, final_fit.theta) : base;
  for (int k : all_) out["conditions"].push_back(condition_json(k, base[k], after[k]));
  out["runs"] = {{"simulated_or_cached", runs_done_}, {"cache", cache_.string()}, {"model_evaluations", evaluations + obj.evaluations()}};
  out["performance"] = {{"wall_s", wall}, {"threads", opt_.threads}, {"ranks", opt_.mpi_size}};
  out["fitted_scenario"] = "fitted_scenario.yaml";
  if (opt_.mpi_rank == 0) {
    // The fitted model first: loop.json, written last, marks a complete output.
    select::SetFit fitted = named ? final_fit : select::SetFit{};
    write_file_atomic(opt_.out_dir / "fitted_scenario.yaml", fitted_scenario(fitted, out));
    LoopReport{opt_, model_, st_, mode_, data_, all_, elems_, cache_}.write(out, base, after);
  }
  return out;
}

select::Space Loop::selection_space() const {
  select::Space space;
  space.conditions = 0;  // the held-out units (stats::held_out_units): a condition, or each SHPB test alone
  for (int k : all_) space.conditions += static_cast<int>(held_out_units(elems_[k]).size());
  for (const auto& c : st_.candidates) {
    select::Param p{c.name, c.lo, c.hi, c.grid, c.simulated ? c.grid.front() : 0.1 * (c.hi > 0.0 ? c.hi : c.lo), c.simulated};
    if (st_.joint.on) {
      p.knots.clear(), p.simulated = false;  // emulated: any value in the range, any set of candidates together
    } else if (c.simulated) {
      p.hi = std::min(p.hi, c.grid.back());  // no extrapolation past the last simulated point
    }
    space.params.push_back(p);
  }
  return space;
}

// The residuals against a data set (the measured one, or a null set of the calibration), one vector per
// held-out unit (stats::held_out_units: a condition, or each SHPB test alone). In a joint calibration
// each unit's residuals end with the emulator's variance penalty (loop_joint.cpp, emulator_penalty): its
// chi2 is then the Gaussian deviance.
std::function<select::Residuals(const std::vector<int>&, const std::vector<double>&)> Loop::residuals_against(const std::vector<CondElems>& data) const {
  return [this, &data](const std::vector<int>& set, const std::vector<double>& theta) {
    const Preds p = preds(set, theta);
    select::Residuals r;
    for (int k : all_) {
      const std::vector<double> z = residuals(p[k], data[k]);
      for (const std::vector<size_t>& unit : held_out_units(data[k])) {
        r.emplace_back();
        for (size_t i : unit) r.back().push_back(z[i]);
        if (st_.joint.on) r.back().push_back(std::sqrt(emulator_penalty(p[k], data[k], unit)));
      }
    }
    return r;
  };
}

// The selection; in a joint calibration then the fit run (the model at the fit): where it disagrees
// with the emulator, the run joins the design, the emulator is refitted and the selection repeated
// (at most joint.refits times: sequential design where the fit is).
Loop::Selection Loop::select_effects(select::Space& space, int dof) {
  const select::Decision dec0{st_.alpha, st_.min_improvement, st_.penalty_per_parameter, st_.fit_leading, st_.max_effects, {}};
  Selection sel;
  sel.fit_runs = nlohmann::json::array();
  for (int refit = 0;; ++refit) {
    sel.base = preds({}, {});
    const double chi2_unscaled = chi2_over(sel.base, elems_, all_);
    select::Decision dec = dec0;
    // The statistics calibrated on null data (loop_null.cpp): every floor scaled, p calibrated, the
    // false-find rate of the selection's first step measured.
    sel.nc = calibrate_on_null(chi2_unscaled, dof, [&](const std::vector<CondElems>& data) {
      select::Space sp = space;
      sp.residuals = residuals_against(data);
      select::Objective o(sp);
      select::Decision one = dec;
      one.max_effects = 1;  // the first step: the best candidate's drop on null data, and whether the
      one.min_improvement = std::numeric_limits<double>::infinity();  // targeted test alone would adopt it
      one.targeted = shift_removed_on(data);
      return select::stepwise(o, one, dof);
    });
    dec.min_improvement = threshold_ = sel.nc.threshold;
    sel.chi2_base = chi2_over(sel.base, elems_, all_);
    space.residuals = residuals_against(elems_);
    if (sel.nc.targeted) dec.targeted = shift_removed_on(elems_);  // only where its false finds were measured and held
    select::Objective first(space);
    sel.steps = select::stepwise(first, dec, dof);
    sel.discrepancy = discrepancy_at_fit(first, sel.steps.back(), dof);
    sel.evaluations += first.evaluations();
    if (!st_.joint.on) break;
    nlohmann::json fr = joint_check(sel.steps.back().fit, dof, refit < st_.joint.refits);
    fr["refit"] = refit;
    sel.fit_runs.push_back(fr);
    if (!fr["joined_design"].get<bool>() || refit >= st_.joint.refits) break;  // the emulator as it was used, or as far as allowed
  }
  return sel;
}

nlohmann::json Loop::header_json() const {
  nlohmann::json out;
  out["schema"] = 2;
  out["measured"] = data_.source_file;
  out["model"] = model_.string();
  out["settings"] = st_.source_file;
  out["mode"] = opt_.quick ? "quick" : "full";
  out["resolution_scale"] = mode_.resolution_scale;
  out["repeats"] = mode_.repeats;
  out["seeds"] = nlohmann::json::array();
  for (int r = 0; r < mode_.repeats; ++r) out["seeds"].push_back(mode_.seed_base + r);
  out["error_definition"] = "sqrt(chi2 / N): chi2 sums z^2 over the measured numbers (sieve classes a piece of the feed can be retained on, pieces, ratios, velocity, mass share, per condition; "
                            "a material condition's macro values of the model's material in virtual rock tests), "
                            "z = (model - measured) / sqrt(sem_model^2 + sem_data^2 + floor^2); N counts the informative ones (numbers equal on both sides without scatter in every "
                            "repeat and in every model run are not degrees of freedom)";
  return out;
}

nlohmann::json Loop::interval_json(const select::Interval& iv) const {
  nlohmann::json j = {{"lo", iv.lo}, {"hi", iv.hi}, {"identifiable", iv.identifiable}};
  if (iv.lo_at_limit || iv.hi_at_limit) j["at_range_limit"] = {iv.lo_at_limit, iv.hi_at_limit};
  if (!iv.identifiable) j["flat_range"] = {iv.flat_lo, iv.flat_hi};
  if (iv.step) j["chi2_piecewise_constant"] = true;
  return j;
}

nlohmann::json Loop::parameter_json(const select::SetFit& f, size_t j, const select::Interval& iv) const {
  nlohmann::json p = interval_json(iv);
  p["value"] = f.theta[j];
  p["uncertainty"] = 0.5 * (iv.hi - iv.lo);
  p["unit"] = st_.candidates[f.set[j]].unit;
  p["effect"] = st_.candidates[f.set[j]].name;
  p["interval"] = f.set.size() == 1 ? "chi2 <= chi2_min + 1" : "profile likelihood: chi2 <= chi2_min + 1, the other adopted parameters refitted";
  return p;
}

nlohmann::json Loop::step_json(const select::Step& s, int index, const Err& err) const {
  nlohmann::json params = nlohmann::json::object();
  for (size_t j = 0; j < s.fit.set.size(); ++j) params[st_.candidates[s.fit.set[j]].parameter] = s.fit.theta[j];
  std::vector<std::string> names;
  for (int c : s.fit.set) names.push_back(st_.candidates[c].name);
  return {{"step", index}, {"added", s.added < 0 ? "base model" : st_.candidates[s.added].name}, {"effects", names}, {"parameters", params},
          {"error_in_sample", err(s.fit.chi2)}, {"error_held_out", err(s.fit.chi2_held_out)}, {"chi2_in_sample", s.fit.chi2},
          {"chi2_held_out", s.fit.chi2_held_out}, {"score", s.fit.score}, {"p", s.p}, {"p_held_out", s.p_held_out},
          {"adopted_by", s.added < 0 ? "" : s.by_targeted_test ? "coherent shift (targeted test)" : "held-out chi2 drop"}};
}

nlohmann::json Loop::candidate_json(const select::Try& t, double sig, const Err& err) const {
  const LoopCandidate& c = st_.candidates[t.cand];
  nlohmann::json j = {{"name", c.name}, {"parameter", c.parameter}, {"unit", c.unit}, {"model", c.meaning}, {"source", c.source}, {"simulated", c.simulated},
                      {"residual_share", t.share}, {"fitted", t.fitted}, {"adoptable", t.adoptable}, {"range", {c.lo, c.hi}}, {"note", t.note}};
  // What the measured conditions can reveal: the largest residual change over the evaluated range.
  j["largest_signature_chi2"] = sig;
  j["identifiable_at_these_conditions"] = sig > st_.min_improvement;
  j["acts_alone"] = c.acts_alone;  // false: its signature alone is nil by construction
  if (t.fitted) {
    nlohmann::json iv = interval_json(t.own);
    iv["value"] = t.fit.theta.back();
    j["parameters"] = {{c.parameter, iv}};
    j["error_in_sample"] = err(t.fit.chi2);
    j["error_held_out"] = err(t.fit.chi2_held_out);
    j["chi2_in_sample"] = t.fit.chi2;
    j["chi2_held_out"] = t.fit.chi2_held_out;
    j["score"] = t.fit.score;
    std::vector<double> ho;
    for (const auto& th : t.fit.theta_held_out) ho.push_back(th.back());
    j["theta_held_out"] = ho;
  }
  return j;
}

nlohmann::json Loop::condition_json(int k, const Pred& before, const Pred& after) const {
  const MeasuredCondition& c = data_.conditions[k];
  const CondElems& ce = elems_[k];
  const std::vector<double> zb = residuals(before, ce), za = residuals(after, ce);
  nlohmann::json obs = nlohmann::json::array();
  for (size_t i = 0; i < ce.elems.size(); ++i) {
    const Elem& e = ce.elems[i];
    const nlohmann::json cls = e.group == kPsd ? nlohmann::json(detail::sieve_series(c)[e.cls_last]) : e.group == kDynamic ? nlohmann::json(e.at_rate_s) : nlohmann::json();
    obs.push_back({{"observable", kGroupName[e.group]}, {"class", cls},
                   {"measured", e.data_mean}, {"measured_sem", e.data_sem}, {"model_before", before.mean[i]}, {"model_before_sem", before.sem[i]},
                   {"model_after", after.mean[i]}, {"model_after_sem", after.sem[i]}, {"z_before", zb[i] / std::sqrt(e.weight)},
                   {"z_after", za[i] / std::sqrt(e.weight)}, {"informative", e.informative}});
    if (e.group == kDynamic) obs.back()["test"] = c.dynamic_strength[e.cls].test;
  }
  nlohmann::json j = {{"name", c.name}, {"diameter_m", c.diameter_m}, {"speed_m_s", c.speed_m_s}, {"repeats_measured", c.repeats},
                      {"chi2_before", chi2_of(before, ce)}, {"chi2_after", chi2_of(after, ce)}, {"dof", ce.dof}, {"observables", obs}};
  if (c.is_material()) {
    j["material_tests"] = nlohmann::json::object();
    if (!c.ucs_test.empty()) j["material_tests"]["ucs"] = c.ucs_test.string();
    if (!c.brazilian_test.empty()) j["material_tests"]["brazilian"] = c.brazilian_test.string();
    if (!c.shpb_test.empty()) j["material_tests"]["shpb"] = c.shpb_test.string();
  }
  return j;
}

nlohmann::json run_loop(const LoopOptions& opt) {
  core::ensure_out_dir(opt.out_dir);
  Loop loop(opt);
  return loop.run();
}

}  // namespace crushlab::loop
