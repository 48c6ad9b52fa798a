#include "crushlab/sim/bond/effects.hpp"

namespace crushlab::sim {

const std::vector<EffectInfo>& effect_library() {
  static const std::vector<EffectInfo> lib = {
      {"size_strength", "sim (bond strengths at build)", "sigma_c(D) = sigma_c (D / D_ref)^(-3/m), both bond strengths of every class",
       "Weibull 1951 (J. Appl. Mech. 18, 293); Bazant & Planas 1998, Fracture and Size Effect, ch. 12",
       {{"weibull_modulus", "-", "Weibull modulus m (limestone: strength ~ D^-0.54, m ~ 5.6)", 5.6},
        {"reference_diameter_m", "m", "diameter the bond strengths hold for", 0.015}}},
      {"rate_strength", "sim (bond breakage, every step)", "strengths x DIF, DIF = 1 + (eps_dot / eps_dot_0)^n, eps_dot = |v_n| / (r_a + r_b)",
       "Zhang & Zhao 2014 (Rock Mech. Rock Eng. 47, 1411), review of rock dynamic strength",
       {{"reference_rate_s", "1/s", "strain rate at which the strength doubles (limestone: 150-300)", 200.0},
        {"exponent", "-", "how fast the factor rises with rate", 1.0}}},
      {"comminution", "sim (fragments, after the run)",
       "a sub-sphere with specific wall-contact loading energy e > e_0 turns phi = 1 - exp(-(e - e_0)/e_c) of its mass into fines, "
       "P(x) = (x/d)^alpha below its diameter d, alpha = ln t10 / ln 0.1",
       "Narayanan & Whiten 1988 (Trans. IMM C 97, 115), t10 breakage model; Gaudin 1926, Schuhmann 1940 (progeny size distribution)",
       {{"energy_scale_j_kg", "J/kg", "specific energy over the threshold that crushes 63 % of a sub-sphere", 2000.0},
        {"threshold_j_kg", "J/kg", "specific loading energy below which nothing is crushed", 0.0},
        {"t10", "-", "share of the fines passing a tenth of the parent's size", 0.3}}},
      {"bond_friction", "sim (bond breakage, every step)",
       "every parallel_bond class becomes mohr_coulomb_bond: shear strength tau_c = c + sigma tan(phi_b) under compression (sigma = F_n / A)",
       "PFC linear parallel bond (pb_coh, pb_fa); Potyondy 2015, Geosyst. Eng. 18, 1 (sec. 2.2)",
       {{"friction_angle_deg", "deg", "phi_b, in [0, 89]", 30.0}}},
      {"interaction_range", "sim (bonds at build)",
       "the cohesive particle bonds pairs closer than (contact_radius_factor + increase) (r_a + r_b): near neighbours that do not touch",
       "Scholtes & Donze 2013, J. Mech. Phys. Solids 61, 352 (JCFpm's interaction range)",
       {{"increase", "-", "added to contact_radius_factor (result <= 2)", 0.1}}},
      {"material_scale", "sim (materials and bond classes at load)",
       "the cohesive particle's bulk moduli (E, G) and every bond class's stiffness per area and strengths x k: macro E and UCS x k, strains and UCS/BTS kept",
       "Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41, 1329 (sec. 3.1, 4: calibrating a BPM's micro moduli and strengths to a rock's E and UCS)",
       {{"factor", "-", "k, in [0.01, 1000]", 1.0}}},
  };
  return lib;
}

}  // namespace crushlab::sim
