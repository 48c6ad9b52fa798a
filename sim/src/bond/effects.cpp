#include "crushlab/sim/bond/effects.hpp"

#include "crushlab/core/random.hpp"

namespace crushlab::sim {

const std::vector<EffectInfo>& effect_library() {
  static const std::vector<EffectInfo> lib = {
      {"size_strength", "sim (bond strengths at build)", "sigma_c(D) = sigma_c (D / D_ref)^(-3/m), both bond strengths of every class",
       "Weibull 1951 (J. Appl. Mech. 18, 293); Bazant & Planas 1998, Fracture and Size Effect, ch. 12",
       {{"weibull_modulus", "-", "Weibull modulus m (limestone: strength ~ D^-0.54, m ~ 5.6)", 5.6},
        {"reference_diameter_m", "m", "diameter the bond strengths hold for", 0.015}}},
      {"rate_strength", "sim (bond breakage, every step)",
       "strengths x DIF, DIF = min(DIF_max, 1 + a log10(eps_dot / eps_dot_t)) above eps_dot_t, else 1; eps_dot = |v_n| / (r_a + r_b), optionally averaged over tau",
       "Zhang & Zhao 2014 (Rock Mech. Rock Eng. 47, 1411), review of rock dynamic strength: log-linear DIF above a threshold rate",
       {{"threshold_rate_s", "1/s", "eps_dot_t: no increase below this rate", 10.0},
        {"slope_per_decade", "-", "a: the increase per decade of rate above the threshold", 0.5},
        {"max_factor", "-", "DIF_max: the bound (>= 1)", 4.0},
        {"averaging_time_s", "s", "tau: eps_dot averaged per bond over this time (0: the step's own)", 0.0}}},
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
      {"stiffness_scale", "sim (materials and bond classes at load)",
       "the cohesive particle's bulk moduli (E, G) and every bond class's stiffness per area x k_E: macro E x k_E, strengths kept",
       "Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41, 1329 (sec. 3.1: the deformability calibration)",
       {{"factor", "-", "k_E, in [0.01, 1000]", 1.0}}},
      {"strength_scale", "sim (bond classes at load)", "every bond class's strengths (sigma_c, tau_c) x k_s: macro strengths x k_s, stiffness kept",
       "Potyondy & Cundall 2004 (sec. 3.1: the strength calibration)", {{"factor", "-", "k_s, in [0.01, 1000]", 1.0}}},
      {"bond_strength_ratio", "sim (bond classes at load)", "every bond class's shear strength tau_c = r sigma_c (Table 3: r = 0.5)",
       "Potyondy & Cundall 2004 (sec. 4); Scholtes & Donze 2013, J. Mech. Phys. Solids 61, 352 (UCS / sigma_t needs cohesion above tension)",
       {{"shear_to_normal", "-", "r = tau_c / sigma_c, in [0.05, 20]", 0.5}}},
      {"bond_stiffness_ratio", "sim (bond classes at load)", "every bond class's shear stiffness S_t = S_n / r (Table 3: r = 2): sets Poisson's ratio",
       "Potyondy & Cundall 2004 (sec. 3.1: nu rises with k_n / k_s)", {{"normal_to_shear", "-", "r = S_n / S_t, in [0.5, 20]", 2.0}}},
      {"bond_flaws", "sim (bond strengths at the engine's start)",
       "each bond's strengths x f, f drawn once per bond from a Weibull distribution of modulus m and mean 1 (seeded)",
       "Weibull 1951 (J. Appl. Mech. 18, 293); per-bond strengths drawn from a distribution as in PFC's BPM (Potyondy & Cundall 2004)",
       {{"weibull_modulus", "-", "m, in [1, 100] (coefficient of variation ~ 1.2 / m)", 6.0}}},
  };
  return lib;
}

std::vector<double> bond_flaw_factors(const BondFlawsEffect& e, std::uint64_t seed, size_t bond_count) {
  std::vector<double> f(bond_count, 1.0);
  if (!e.on) return f;
  core::Rng rng(seed, core::RngPurpose::Flaws);
  const double inv_m = 1.0 / e.weibull_modulus, scale = 1.0 / std::tgamma(1.0 + inv_m);  // Weibull 1951, mean 1
  for (double& v : f) v = scale * std::pow(-std::log1p(-rng.uniform()), inv_m);
  return f;
}

}  // namespace crushlab::sim
