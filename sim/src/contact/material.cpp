#include "crushlab/sim/contact/material.hpp"

namespace crushlab::sim {

void complete_elastic_constants(Material& m) {
  // Isotropic linear elasticity: E = 2 G (1 + nu).
  if (m.young_modulus_pa > 0.0 && m.shear_modulus_pa <= 0.0)
    m.shear_modulus_pa = m.young_modulus_pa / (2.0 * (1.0 + m.poisson_ratio));
  else if (m.shear_modulus_pa > 0.0 && m.young_modulus_pa <= 0.0)
    m.young_modulus_pa = 2.0 * m.shear_modulus_pa * (1.0 + m.poisson_ratio);
}

}  // namespace crushlab::sim
