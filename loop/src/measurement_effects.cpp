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

std::vector<double> measured_psd(const std::vector<double>& sieve_mm, const std::vector<sim::SizedMass>& pieces,
                                 const std::vector<sim::Progeny>& fines, double feed_diameter_m, const MeasurementEffects& e,
                                 sim::SieveAnalysis* sieved) {
  std::vector<sim::SizedMass> kept;
  for (auto q : pieces) {
    if (q.mass_kg <= 0.0) continue;
    if (1e3 * q.sieve_size_m > e.optical_above_mm) q.sieve_size_m *= 1.0 + e.sizing_bias;  // sized on the photo
    kept.push_back(q);
  }
  const sim::SieveAnalysis a = sim::sieve_analysis(kept, fines, feed_diameter_m, e.optical_above_mm, sieve_mm);
  if (sieved) *sieved = a;
  return lose_fines(a.sieve_mm, a.retained_mass_fraction, e);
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
