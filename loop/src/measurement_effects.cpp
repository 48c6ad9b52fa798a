#include "crushlab/loop/measurement_effects.hpp"

#include <stdexcept>

namespace crushlab::loop {

double measured_velocity(double true_mps, const MeasurementEffects& e) { return true_mps * (1.0 + e.velocity_bias); }

std::vector<double> lose_fines(const std::vector<double>& sieve_mm, const std::vector<double>& w, const MeasurementEffects& e) {
  if (sieve_mm.size() != w.size()) throw std::invalid_argument("lose_fines: one fraction per sieve class");
  std::vector<double> out = w;
  double total = 0.0;
  for (size_t k = 0; k < w.size(); ++k) {
    const double upper = k == 0 ? 1e300 : sieve_mm[k - 1];  // the class holds sizes in (sieve_mm[k], upper]
    if (upper <= e.fines_below_mm) out[k] *= 1.0 - e.fines_lost;
    total += out[k];
  }
  if (total > 0.0)
    for (double& x : out) x /= total;
  return out;
}

std::vector<double> measured_psd(const std::vector<double>& sieve_mm, const std::vector<double>& sizes_mm, const std::vector<double>& masses_kg,
                                 const MeasurementEffects& e) {
  if (sizes_mm.size() != masses_kg.size()) throw std::invalid_argument("measured_psd: one mass per fragment");
  std::vector<double> w(sieve_mm.size(), 0.0);
  double total = 0.0;
  for (size_t i = 0; i < sizes_mm.size(); ++i) {
    const double s = sizes_mm[i] > e.optical_above_mm ? sizes_mm[i] * (1.0 + e.sizing_bias) : sizes_mm[i];
    size_t k = 0;  // retained on the first sieve it does not pass, as sim/ sieves
    while (k + 1 < sieve_mm.size() && sieve_mm[k] >= s) ++k;
    w[k] += masses_kg[i];
    total += masses_kg[i];
  }
  if (total > 0.0)
    for (double& x : w) x /= total;
  return lose_fines(sieve_mm, w, e);
}

const std::vector<MeasurementEffectInfo>& measurement_effect_library() {
  static const std::vector<MeasurementEffectInfo> lib = {
      {"velocity_bias", "velocity_bias", "-", "measured velocity = true (1 + b): calibration plane vs flight plane",
       "Hartley & Zisserman 2004, Multiple View Geometry, sec. 6.1 (scale ~ 1 / depth)"},
      {"fines_lost", "fines_lost", "-", "a share of the mass passing fines_below_mm (the loop: 2.36 mm, assets/loop/loop.yaml) lost in collection, the PSD renormalised",
       "ASTM C136 sec. 8.2 (losses in sieving)"},
      {"sizing_bias", "sizing_bias", "-", "optical sieve sizes above 4.75 mm x (1 + s)",
       "Maerz, Palangio & Franklin 1996, WipFrag image-based sizing"},
  };
  return lib;
}

}  // namespace crushlab::loop
