#include "crushlab/imaging/lab_psd.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace crushlab::imaging {

std::vector<double> split_weighed_mass(const std::vector<Particle>& photo, const std::vector<double>& apertures, double weighed_kg,
                                       double lab_sieve_mm) {
  std::vector<Particle> retained = photo;
  for (auto& q : retained) q.sieve_mm = std::max(q.sieve_mm, std::nextafter(lab_sieve_mm, 1e300));
  const Psd psd = particle_psd(retained, apertures);
  std::vector<double> kg(psd.retained_kg.size(), 0.0);
  for (size_t k = 0; k < kg.size(); ++k) kg[k] = psd.detected_kg > 0.0 ? weighed_kg * psd.retained_kg[k] / psd.detected_kg : 0.0;
  return kg;
}

std::vector<double> lab_psd_kg(const std::vector<double>& apertures, const std::vector<double>& sieved_kg, double coarse_weighed_kg,
                               const std::vector<Particle>& photo, double lab_sieve_mm) {
  if (sieved_kg.size() != apertures.size() + 1) throw std::invalid_argument("lab_psd_kg: expected one sieved mass per class and the pan");
  const std::vector<double> split = split_weighed_mass(photo, apertures, coarse_weighed_kg, lab_sieve_mm);
  std::vector<double> kg(sieved_kg.size(), 0.0);
  for (size_t k = 0; k < kg.size(); ++k) {
    const double aperture = k < apertures.size() ? apertures[k] : 0.0;  // the pan
    kg[k] = coarse_class(aperture, lab_sieve_mm) ? split[k] : sieved_kg[k];
  }
  return kg;
}

std::vector<double> mass_shares(const std::vector<double>& kg) {
  double total = 0.0;
  for (double w : kg) total += w;
  std::vector<double> share(kg.size(), 0.0);
  for (size_t k = 0; k < kg.size(); ++k) share[k] = total > 0.0 ? kg[k] / total : 0.0;
  return share;
}

}  // namespace crushlab::imaging
