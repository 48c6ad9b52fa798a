// The loop's measured numbers (elements), which of them are degrees of freedom, and the measured
// resolution floors (loop_engine.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "crushlab/core/error.hpp"
#include "loop_engine.hpp"

namespace crushlab::loop {

using namespace stats;
using detail::Shot;

// A number's floor at a measured value: the larger of the settings' (psd: abs + rel x value; relative
// groups: rel x |value|) and the measured resolution floor of its group (relative groups x |value|);
// with a resolution correction, its standard error in quadrature (the correction is one estimate, the
// same at every parameter value: not noise the runs average away).
double Loop::floor_of(const Elem& e, double value) const {
  const double f = floor_without_correction(e, value);
  return e.correction_sem > 0.0 ? std::sqrt(f * f + e.correction_sem * e.correction_sem) : f;
}

double Loop::floor_without_correction(const Elem& e, double value) const {
  const double v = std::abs(value), group_floor = e.resolution_free || e.corrected ? 0.0 : resolution_floor_[e.group];
  const double res = relative_group(e.group) ? group_floor * v : group_floor;
  double set = 0.0;
  switch (e.group) {
    case kPsd: set = st_.floor_psd_abs + st_.floor_psd_rel * v; break;
    case kPieces: set = st_.floor_pieces; break;
    case kCrushingRatio: set = st_.floor_crushing_ratio_rel * v; break;
    case kSandRatio: set = st_.floor_sand_ratio; break;
    case kVelocity: set = st_.floor_velocity_rel * v; break;
    case kMassShare: set = st_.floor_mass_share; break;
    default: set = st_.floor_material_rel * v; break;  // the rock tests' macro values and dynamic strengths
  }
  return std::max(set, res);
}

// The measured numbers of a condition (one degree of freedom each, unless found uninformative).
CondElems Loop::elements_of(const MeasuredCondition& c) const {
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
      ce.elems.push_back({kPsd, j, last, mean, std::sqrt(var), 0.0, 1.0});
      ce.elems.back().floor = floor_of(ce.elems.back(), mean);
      ++ce.dof;
      j = last;
    }
  }
  auto scalar = [&](int g, const std::optional<Stat>& v) {
    if (!v) return;
    ce.elems.push_back({g, 0, 0, v->mean, v->sem(), 0.0, 1.0});
    ce.elems.back().floor = floor_of(ce.elems.back(), v->mean);
    ++ce.dof;
  };
  for (const auto& [g, v] : {std::pair{kPieces, &c.pieces}, {kCrushingRatio, &c.crushing_ratio}, {kSandRatio, &c.sand_ratio}, {kVelocity, &c.velocity_mps},
                             {kMassShare, &c.mass_share}, {kUcs, &c.ucs_mpa}, {kYoung, &c.young_gpa}, {kPoisson, &c.poisson_ratio}, {kTensile, &c.tensile_mpa},
                             {kStrengthRatio, &c.strength_ratio}})
    scalar(g, *v);
  for (size_t i = 0; i < c.dynamic_strength.size(); ++i) {
    const DynamicStrength& d = c.dynamic_strength[i];
    const double m = d.strength_mpa.mean;
    Elem e;
    e.group = kDynamic, e.cls = e.cls_last = static_cast<int>(i);
    e.data_mean = m, e.data_sem = d.strength_mpa.sem(), e.floor = floor_of(e, m);
    e.at_rate_s = d.strain_rate_s;
    ce.elems.push_back(e);
    ++ce.dof;
  }
  return ce;
}

void Loop::build_elements() {
  for (int k : all_) elems_.push_back(elements_of(data_.conditions[k]));
  mark_informative();
}

// The model's resolution discrepancy, measured: the base model at the mode's resolution against the
// same at its reference resolution (finer), per observable group over the informative numbers,
//   floor_g^2 = mean(d^2 - sem_d^2)^+   (d the mean of the per-seed differences, sem_d its standard error;
//                                        relative groups in d / measured),
// the excess of the difference over its noise. Each number's floor becomes the larger of the
// settings' and the measured one: the discrepancy is stated and widens the errors, no effect absorbs it.
// Both resolutions run the same seeds: a number's difference and its noise from the paired shots.
// A number that is zero in every shot at both resolutions (a sieve class below the sub-spheres' sizes:
// no fines without comminution) has no resolution discrepancy: it gets no measured floor and does not
// dilute its group's (a group floor spread over such numbers would hide a real lab's fines behind the
// coarse classes' discrepancy).
Stat stats::paired_difference(const std::vector<Shot>& a, const std::vector<Shot>& b, const Elem& e) {
  std::vector<double> d;
  for (size_t r = 0; r < a.size(); ++r) d.push_back(value(a[r], e) - value(b[r], e));
  return Stat::of(d);
}

std::array<double, kGroups> stats::resolution_discrepancy(const std::vector<CondElems>& elems, const std::vector<std::vector<Shot>>& a,
                                                          const std::vector<std::vector<Shot>>& b, std::array<int, kGroups>& n) {
  std::array<double, kGroups> sum{}, out{};
  n = {};
  for (size_t k = 0; k < elems.size(); ++k)
    for (const Elem& e : elems[k].elems) {
      if (!e.informative || e.resolution_free) continue;
      const Stat st = paired_difference(a[k], b[k], e);
      const double d = st.mean, var = st.sem() * st.sem();
      const double scale = relative_group(e.group) ? std::max(std::abs(e.data_mean), 1e-12) : 1.0;
      sum[e.group] += (d * d - var) / (scale * scale);
      ++n[e.group];
    }
  for (int g = 0; g < kGroups; ++g) out[g] = n[g] > 0 ? std::sqrt(std::max(0.0, sum[g] / n[g])) : 0.0;
  return out;
}

int stats::mark_resolution_free(std::vector<CondElems>& elems, const std::vector<std::vector<Shot>>& a, const std::vector<std::vector<Shot>>& b) {
  int count = 0;
  for (size_t k = 0; k < elems.size(); ++k)
    for (Elem& e : elems[k].elems) {
      auto zero = [&](const Shot& s) { return value(s, e) == 0.0; };
      e.resolution_free = std::all_of(a[k].begin(), a[k].end(), zero) && std::all_of(b[k].begin(), b[k].end(), zero);
      count += e.resolution_free;
    }
  return count;
}

void Loop::resolution_shots(const detail::PostParams& post, std::vector<std::vector<Shot>>& a, std::vector<std::vector<Shot>>& b) const {
  a.clear(), b.clear();
  const bool extra = extra_floor_seeds();
  for (int k : all_) a.push_back(shots(extra ? kFloorBase : "base", k, post)), b.push_back(shots(extra ? kFloorReference : kReference, k, post));
}

std::array<double, kGroups> Loop::resolution_discrepancy(const detail::PostParams& post, std::array<int, kGroups>& n) const {
  std::vector<std::vector<Shot>> a, b;
  resolution_shots(post, a, b);
  return stats::resolution_discrepancy(elems_, a, b, n);
}

nlohmann::json Loop::measure_resolution_floors() {
  nlohmann::json out = {{"reference_scale", mode_.reference_scale}, {"resolution_scale", mode_.resolution_scale}, {"seeds", mode_.floor_seeds()}};
  if (mode_.reference_scale <= 0.0) {
    out["measured"] = false;
    return out;
  }
  const detail::PostParams base = detail::candidate_post(st_, "", 0.0);
  std::vector<std::vector<Shot>> a, b;
  resolution_shots(base, a, b);  // observed once: marked and measured on the same shots
  const int free = mark_resolution_free(elems_, a, b);  // no resolution discrepancy by construction
  std::array<int, kGroups> n{};
  resolution_floor_ = stats::resolution_discrepancy(elems_, a, b, n);
  nlohmann::json groups = nlohmann::json::object();
  for (int g = 0; g < kGroups; ++g)
    if (n[g] > 0) groups[kGroupName[g]] = {{"floor", resolution_floor_[g]}, {"relative", relative_group(g)}, {"numbers", n[g]}};
  if (mode_.resolution_correction) out["correction"] = apply_resolution_correction(a, b);
  for (int k : all_)
    for (Elem& e : elems_[k].elems) e.floor = floor_of(e, e.data_mean);
  out["measured"] = true;
  out["groups"] = groups;
  out["numbers_without_floor"] = free;  // zero in every base-model shot at both resolutions
  out["definition"] = "floor^2 = mean over the group's informative numbers of (d^2 - sem_d^2), at least 0; d = base model at resolution_scale minus at reference_scale, "
                      "the mean of the per-seed differences (the same seeds at both), sem_d its standard error (relative groups: d / measured); each number's floor is "
                      "the larger of this and the settings' floor; a number zero in every base-model shot at both resolutions has no measured floor and is not in its group's mean";
  return out;
}

// The resolution correction (modes.*.resolution_correction; Kennedy & O'Hagan 2000, Biometrika 87, 1:
// the finer code = the coarser one + an additive discrepancy, here estimated at the base model and taken
// as the same at every parameter value): each informative number's correction is the paired mean of
// (reference - mode's resolution) over the floor seeds, its standard error the correction's; the
// measured floors are then not applied to it (the discrepancy they measure is corrected; the design
// grid's numbers, which have none, keep them), and the discrepancy at the fit measures only what changes
// with the fitted effects (loop_null.cpp). Additive in every group, the rock's strengths too: a constant
// in MPa across the parameters, not a share of the strength.
void stats::set_resolution_corrections(std::vector<CondElems>& elems, const std::vector<std::vector<Shot>>& a, const std::vector<std::vector<Shot>>& b) {
  for (size_t k = 0; k < elems.size(); ++k)
    for (Elem& e : elems[k].elems) {
      e.correction = e.correction_sem = 0.0;
      e.corrected = false;
      if (!e.informative || e.resolution_free) continue;
      const Stat d = paired_difference(b[k], a[k], e);
      e.correction = d.mean, e.correction_sem = d.sem(), e.corrected = true;
    }
}

nlohmann::json Loop::apply_resolution_correction(const std::vector<std::vector<Shot>>& a, const std::vector<std::vector<Shot>>& b) {
  set_resolution_corrections(elems_, a, b);
  std::array<double, kGroups> sum_z2{};
  std::array<int, kGroups> count{};
  for (const CondElems& ce : elems_)
    for (const Elem& e : ce.elems)
      if (e.correction_sem > 0.0) sum_z2[e.group] += e.correction * e.correction / (e.correction_sem * e.correction_sem), ++count[e.group];
  nlohmann::json groups = nlohmann::json::object();
  for (int g = 0; g < kGroups; ++g)
    if (count[g] > 0) groups[kGroupName[g]] = {{"numbers", count[g]}, {"mean_z2", sum_z2[g] / count[g]}};
  return {{"applied", true}, {"groups", groups},
          {"definition", "each informative number's model mean + (reference - resolution), the paired mean over the floor seeds, its standard error in quadrature "
                         "with the settings' floor; the measured floors above are not applied to the corrected numbers (the design grid's, which have no "
                         "correction, keep them); mean_z2: the corrections' mean (correction / its sem)^2 per group"}};
}

Preds Loop::corrected(Preds p) const {
  if (!mode_.resolution_correction) return p;
  for (int k : all_)
    for (size_t i = 0; i < elems_[k].elems.size(); ++i) p[k].mean[i] += elems_[k].elems[i].correction;
  return p;
}

// A number equal on both sides without scatter — in every measured repeat and in every model run (the
// base and every simulated candidate's grid) — has z = 0 by construction: not a degree of freedom
// (an empty sieve class on both sides, a velocity the model takes as given). A condition left with none
// is refused.
void Loop::mark_informative() {
  const detail::PostParams post = detail::candidate_post(st_, "", 0.0);
  std::vector<Preds> runs;
  for (const auto& [key, recs] : records_) runs.push_back(preds_of(key, post));
  for (int k : all_) {
    int n = 0;
    for (size_t i = 0; i < elems_[k].elems.size(); ++i) {
      Elem& e = elems_[k].elems[i];
      bool fixed = e.data_sem == 0.0;
      for (const Preds& p : runs) fixed = fixed && p[k].sem[i] == 0.0 && std::abs(p[k].mean[i] - e.data_mean) <= 1e-12 * std::max(1.0, std::abs(e.data_mean));
      e.informative = !fixed;
      n += e.informative;
    }
    elems_[k].dof = n;
    if (n == 0)
      throw InputError(data_.conditions[k].file, data_.conditions[k].line, fmt::format("conditions.{}", k),
                       fmt::format("expected at least one informative number in condition '{}': every measured number equals the model's in every repeat and every run, "
                                   "without scatter (nothing to compare)", data_.conditions[k].name));
  }
}

int Loop::informative_count() const {
  int n = 0;
  for (const auto& ce : elems_)
    for (const auto& e : ce.elems) n += e.informative;
  return n;
}

// The numbers counted in N and those dropped, with why.
nlohmann::json Loop::numbers_json() const {
  nlohmann::json dropped = nlohmann::json::array();
  int total = 0;
  for (int k : all_)
    for (const Elem& e : elems_[k].elems) {
      ++total;
      if (e.informative) continue;
      dropped.push_back({{"condition", data_.conditions[k].name}, {"observable", kGroupName[e.group]},
                         {"class", e.group == kPsd ? nlohmann::json(detail::sieve_series(data_.conditions[k])[e.cls_last]) : nlohmann::json()},
                         {"why", e.data_mean == 0.0 ? "empty on both sides in every repeat and every model run" : "equal on both sides without scatter in every repeat and every model run (given, not measured)"}});
    }
  return {{"measured", total}, {"informative", informative_count()}, {"dropped", dropped.size()}, {"dropped_numbers", dropped}};
}

}  // namespace crushlab::loop
