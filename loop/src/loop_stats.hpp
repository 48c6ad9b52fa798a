#pragma once
// The loop's statistics (private to loop/src): the measured numbers of a condition (elements), the
// model's predictions, weighted residuals, chi2 and its upper tail, golden-section minimisation.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "loop_model.hpp"

namespace crushlab::loop::stats {

using detail::Shot;

enum Group { kPsd, kPieces, kCrushingRatio, kSandRatio, kVelocity, kMassShare, kUcs, kYoung, kPoisson, kTensile, kStrengthRatio, kDynamic, kGroups };
constexpr std::array<const char*, kGroups> kGroupName{"psd", "pieces", "crushing_ratio", "sand_ratio", "velocity", "mass_share",
                                                      "ucs_mpa", "young_gpa", "poisson_ratio", "tensile_mpa", "strength_ratio", "dynamic_strength_mpa"};
// Groups whose floors are relative to the measured value.
constexpr bool relative_group(int g) { return g == kCrushingRatio || g == kVelocity || g >= kUcs; }

// One measured number of a condition, with what the model's residual against it needs.
struct Elem {
  int group = 0, cls = 0, cls_last = 0;  // psd: the sieve classes cls..cls_last (merged where a sub-sphere straddles them); dynamic: cls the test
  double data_mean = 0.0, data_sem = 0.0, floor = 0.0;
  double weight = 1.0;              // the element's weight in chi2
  bool informative = true;          // counts in N (see model_loop.cpp, mark_informative)
  bool resolution_free = false;     // zero in every base-model shot at both resolutions: no resolution floor (loop_elements.cpp)
  double at_rate_s = 0.0;           // dynamic: the test's strain rate
  // modes.*.resolution_correction: added to the model's mean (the base model at the reference resolution
  // minus at the mode's, paired seeds), and its standard error, which floor_of adds in quadrature
  double correction = 0.0, correction_sem = 0.0;
  bool corrected = false;           // carries a correction: no measured resolution floor (the design grid's numbers keep it)
};
struct CondElems {
  std::vector<Elem> elems;
  int dof = 0;                      // informative numbers: one degree of freedom each
};

// The model's mean and standard error per element of a condition.
struct Pred {
  std::vector<double> mean, sem;
};
using Preds = std::vector<Pred>;  // per condition

inline double value(const Shot& s, const Elem& e) {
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
    case kUcs: return s.ucs_mpa;
    case kYoung: return s.young_gpa;
    case kPoisson: return s.poisson_ratio;
    case kTensile: return s.tensile_mpa;
    case kStrengthRatio: return s.strength_ratio;
    case kDynamic: return detail::dynamic_strength_at(s, e.at_rate_s);
    default: return s.mass_share;
  }
}

inline Pred predict(const std::vector<Shot>& shots, const CondElems& ce) {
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

// The per-seed differences of a number between two sets of shots run with the same seeds
// (loop_elements.cpp): their mean and standard error.
Stat paired_difference(const std::vector<Shot>& a, const std::vector<Shot>& b, const Elem& e);

// The model's resolution discrepancy per observable group (loop_elements.cpp): condition k's shots at
// the mode's resolution a[k] and at the finer reference b[k] (the same seeds), over the informative
// numbers not marked resolution_free; n: the numbers per group.
std::array<double, kGroups> resolution_discrepancy(const std::vector<CondElems>& elems, const std::vector<std::vector<Shot>>& a,
                                                   const std::vector<std::vector<Shot>>& b, std::array<int, kGroups>& n);
// The resolution correction of each informative number not resolution_free (loop_elements.cpp): the
// paired mean of (b - a) over the seeds — the reference's minus the mode's — and its standard error;
// 0 for the others.
void set_resolution_corrections(std::vector<CondElems>& elems, const std::vector<std::vector<Shot>>& a, const std::vector<std::vector<Shot>>& b);
// With a resolution correction, the discrepancy at the fit beyond the base's (loop_null.cpp): the paired
// difference at the fit (mode - reference) plus the correction (reference - mode at the base), beyond
// both's noise (their variances added: conservative, the fit's seeds being among the correction's),
// with the correction's own error kept in quadrature. Without one (correction 0, sem 0) the paired
// difference beyond its noise.
inline double discrepancy_beyond_correction(const Stat& at_fit, const Elem& e) {
  const double rest = at_fit.mean + e.correction, noise2 = at_fit.sem() * at_fit.sem() + e.correction_sem * e.correction_sem;
  return std::sqrt(std::max(0.0, rest * rest - noise2) + e.correction_sem * e.correction_sem);
}

// Marks the numbers that are zero in every shot at both resolutions (resolution_free); returns how many.
int mark_resolution_free(std::vector<CondElems>& elems, const std::vector<std::vector<Shot>>& a, const std::vector<std::vector<Shot>>& b);

// Weighted residuals sqrt(w) z of one condition: their squares sum to its chi2.
inline std::vector<double> residuals(const Pred& p, const CondElems& ce) {
  std::vector<double> r;
  for (size_t i = 0; i < ce.elems.size(); ++i) {
    const Elem& e = ce.elems[i];
    const double sd = std::sqrt(p.sem[i] * p.sem[i] + e.data_sem * e.data_sem + e.floor * e.floor);
    r.push_back(std::sqrt(e.weight) * (p.mean[i] - e.data_mean) / sd);
  }
  return r;
}

// The held-out units of a condition (loop_select.hpp: each unit predicted with the fit to the others):
// the numbers from one set of shots or one set of rock tests are left out together — they share the
// shots — but each SHPB strength is a specimen of its own, tested once at its own rate, and is a unit by
// itself (leave-one-out cross-validation over exchangeable specimens; Stone 1977, J. R. Stat. Soc. B 39,
// 44: asymptotically AIC). Each unit lists its element indices, in order.
inline std::vector<std::vector<size_t>> held_out_units(const CondElems& ce) {
  std::vector<std::vector<size_t>> units(1);
  for (size_t i = 0; i < ce.elems.size(); ++i)
    if (ce.elems[i].group == kDynamic) units.push_back({i});
    else units.front().push_back(i);
  if (units.front().empty()) units.erase(units.begin());
  return units;
}

inline double chi2_of(const Pred& p, const CondElems& ce) {
  double c = 0.0;
  for (double z : residuals(p, ce)) c += z * z;
  return c;
}

inline double chi2_over(const Preds& p, const std::vector<CondElems>& ce, const std::vector<int>& conds) {
  double c = 0.0;
  for (int k : conds) c += chi2_of(p[k], ce[k]);
  return c;
}

// The q-quantile of v, linear between order statistics (0 for an empty v): the null calibration's
// thresholds (loop_null.cpp) and the bootstrap's percentile intervals (loop_bootstrap.cpp).
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double x = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(x);
  return i + 1 < v.size() ? v[i] + (x - static_cast<double>(i)) * (v[i + 1] - v[i]) : v.back();
}

// Upper tail of chi2 with dof degrees of freedom (Wilson & Hilferty 1931, PNAS 17, 684: the cube root
// of chi2 / dof is close to normal with mean 1 - 2 / (9 dof) and variance 2 / (9 dof)).
inline double chi2_p_value(double chi2, int dof) {
  if (dof <= 0) return 1.0;
  const double k = dof, v = 2.0 / (9.0 * k);
  const double zz = (std::cbrt(chi2 / k) - (1.0 - v)) / std::sqrt(v);
  return 0.5 * std::erfc(zz / std::sqrt(2.0));
}

inline Pred lerp(const Pred& a, const Pred& b, double t) {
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


}  // namespace crushlab::loop::stats
