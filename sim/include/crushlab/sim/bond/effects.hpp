#pragma once
// Candidate effects the base model lacks (the model-measurement loop's library). Each is off by
// default, has one or two parameters in the scenario's `effects:` section, and a cited source.
//   size_strength  Weibull size effect on the bond strengths: sigma_c(D) = sigma_c (D / D_ref)^(-3/m)
//                  (Weibull 1951; for rock, e.g. Bazant & Planas 1998, ch. 12). Limestone data suggest
//                  strength ~ D^-0.54, i.e. m ~ 5.6.
//   rate_strength  Strain-rate dependent strength: each bond's strengths times a dynamic increase factor
//                  DIF = 1 + (eps_dot / eps_dot_0)^n, eps_dot = |closing speed| / (r_a + r_b) (the form
//                  reviewed by Zhang & Zhao 2014, Rock Mech. Rock Eng. 47, 1411; limestone's dynamic
//                  strength doubles around 150-300 1/s, so eps_dot_0 ~ 200 1/s).
//   comminution    Crushing below the sub-sphere size (a BPM cannot make fragments smaller than one
//                  sub-sphere, nor the crushed zone under the contact): a sub-sphere whose specific
//                  contact loading energy e (J/kg, the Hertz strain energy taken up while its contacts
//                  with the walls load) passes a threshold e_0 turns a share
//                  phi = 1 - exp(-(e - e_0) / e_c) of its mass into fines (the form of the JKMRC t10
//                  model, t10 = A (1 - exp(-b E_cs)), Narayanan & Whiten 1988, Trans. IMM C 97, 115),
//                  spread below its own diameter d as P(x) = (x / d)^alpha (Gaudin 1926, Schuhmann 1940)
//                  with alpha set by t10, the share passing d / 10: alpha = ln t10 / ln 0.1. Applied to
//                  the fragments after the run (the fines' feedback on the dynamics is neglected).
//   bond_friction  Mohr-Coulomb shear strength of every parallel bond under compression,
//                  tau_c = c + sigma tan(phi_b) (PFC's linear parallel bond; Potyondy 2015): each
//                  parallel_bond class becomes a mohr_coulomb_bond class with this phi_b (mohr_coulomb_bond.hpp).
//   interaction_range  Bonds between near neighbours that do not touch (Scholtes & Donze 2013, JCFpm's
//                  interaction range): the cohesive particle bonds pairs closer than
//                  (contact_radius_factor + increase) (r_a + r_b), raising the coordination number.
//   material_scale  The particle's material calibrated by one factor k: the bulk material's moduli
//                  (Hertz-Mindlin contacts between sub-spheres and with walls) and every bond class's
//                  stiffness per area and strengths times k. A bonded-particle material's macro modulus
//                  scales with its contact and bond moduli and its macro strengths with its bond
//                  strengths at fixed ratios (Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41,
//                  1329, sec. 3.1 and 4: the calibration of a BPM to a rock's E and UCS); strains, the
//                  UCS/BTS ratio and Poisson's ratio stay. An impact at speed v then loads the stronger,
//                  stiffer material as the base one at about v / sqrt(k) (the same rho v^2 / sigma_c).
#include <cmath>
#include <string>
#include <vector>

namespace crushlab::sim {

struct SizeStrengthEffect {
  bool on = false;
  double weibull_modulus = 5.6;          // m
  double reference_diameter_m = 0.015;   // D_ref: the size the bond strengths are given for
};

struct RateStrengthEffect {
  bool on = false;
  double reference_rate_s = 200.0;       // eps_dot_0 (1/s): the strength doubles here
  double exponent = 1.0;                 // n
};

struct ComminutionEffect {
  bool on = false;
  double threshold_j_kg = 0.0;           // e_0: no fines below this specific loading energy
  double energy_scale_j_kg = 2000.0;     // e_c: the specific energy over e_0 that crushes 63 % of a sub-sphere
  double t10 = 0.3;                      // share of the fines passing a tenth of the parent's size
};

struct BondFrictionEffect {
  bool on = false;
  double friction_angle_deg = 30.0;      // phi_b
};

struct InteractionRangeEffect {
  bool on = false;
  double increase = 0.1;                 // added to the cohesive particle's contact_radius_factor
};

struct MaterialScaleEffect {
  bool on = false;
  double factor = 1.0;                   // k: moduli, bond stiffness and bond strengths x k
};

struct EffectsSpec {
  SizeStrengthEffect size_strength;
  RateStrengthEffect rate_strength;
  ComminutionEffect comminution;
  BondFrictionEffect bond_friction;
  InteractionRangeEffect interaction_range;
  MaterialScaleEffect material_scale;
};

// Share of a sub-sphere's mass turned into fines at a specific loading energy (J/kg); 0 when off.
inline double comminuted_share(const ComminutionEffect& e, double specific_energy_j_kg) {
  if (!e.on || specific_energy_j_kg <= e.threshold_j_kg) return 0.0;
  return 1.0 - std::exp(-(specific_energy_j_kg - e.threshold_j_kg) / e.energy_scale_j_kg);  // Narayanan & Whiten 1988 form
}

// Gaudin-Schuhmann exponent of the progeny from t10 (the share passing d / 10).
inline double progeny_exponent(const ComminutionEffect& e) { return std::log(e.t10) / std::log(0.1); }

// sigma_c(D) / sigma_c(D_ref) (Weibull 1951).
inline double size_strength_factor(const SizeStrengthEffect& e, double diameter_m) {
  return e.on ? std::pow(diameter_m / e.reference_diameter_m, -3.0 / e.weibull_modulus) : 1.0;
}

// The dynamic increase factor at a strain rate (1/s); exactly 1 when off.
inline double rate_strength_factor(const RateStrengthEffect& e, double strain_rate_s) {
  return e.on ? 1.0 + std::pow(std::abs(strain_rate_s) / e.reference_rate_s, e.exponent) : 1.0;
}

struct EffectParameter {
  std::string key, unit, meaning;
  double default_value;
};
struct EffectInfo {
  std::string name, where, model, source;
  std::vector<EffectParameter> parameters;
};
// The library, for `crushlab effects`.
const std::vector<EffectInfo>& effect_library();

}  // namespace crushlab::sim
