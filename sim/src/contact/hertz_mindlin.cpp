#include "crushlab/sim/contact/hertz_mindlin.hpp"

#include <cmath>
#include <numbers>

namespace crushlab::sim {

HertzMindlinCoefficients HertzMindlin::coefficients(const Material& a, const Material& b,
                                                    const PairProperties& p) {
  HertzMindlinCoefficients c;
  // EDEM theory guide: 1/E* = (1-nu_a^2)/E_a + (1-nu_b^2)/E_b ; 1/G* = (2-nu_a)/G_a + (2-nu_b)/G_b
  c.e_star_pa = 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.young_modulus_pa +
                       (1.0 - b.poisson_ratio * b.poisson_ratio) / b.young_modulus_pa);
  c.g_star_pa = 1.0 / ((2.0 - a.poisson_ratio) / a.shear_modulus_pa + (2.0 - b.poisson_ratio) / b.shear_modulus_pa);
  // Tsuji et al. 1992: beta = ln e / sqrt(ln^2 e + pi^2); damping coefficient -2 sqrt(5/6) beta.
  const double ln_e = std::log(p.restitution);
  const double beta = ln_e / std::sqrt(ln_e * ln_e + std::numbers::pi * std::numbers::pi);
  c.damping = -2.0 * std::sqrt(5.0 / 6.0) * beta;
  c.mu_s = p.static_friction;
  c.mu_r = p.rolling_friction;
  c.restitution = p.restitution;
  return c;
}

}  // namespace crushlab::sim
