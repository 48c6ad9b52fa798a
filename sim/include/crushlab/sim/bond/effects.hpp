#pragma once
// Candidate effects the base model lacks (the model-measurement loop's library). Each is off by
// default, has one or two parameters in the scenario's `effects:` section, and a cited source.
//   size_strength  Weibull size effect on the bond strengths: sigma_c(D) = sigma_c (D / D_ref)^(-3/m)
//                  (Weibull 1951; for rock, e.g. Bazant & Planas 1998, ch. 12). Limestone data suggest
//                  strength ~ D^-0.54, i.e. m ~ 5.6.
//   rate_strength  Strain-rate dependent strength, bounded: each bond's strengths times a dynamic increase
//                  factor that is 1 up to a threshold rate, rises log-linearly above it and saturates:
//                  DIF = min(DIF_max, 1 + a log10(eps_dot / eps_dot_t)) for eps_dot > eps_dot_t, else 1,
//                  eps_dot = |closing speed| / (r_a + r_b) (the log-linear rock fits reviewed by Zhang &
//                  Zhao 2014, Rock Mech. Rock Eng. 47, 1411; rock data: DIF ~ 1-2 up to a few
//                  hundred 1/s, 2-4 at 1e3-1e4 1/s). It replaces the unbounded DIF = 1 + eps_dot / eps_dot_0.
//                  eps_dot may be averaged over a time tau per bond (averaging_time_s).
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
//   material_scale  The particle's material calibrated by one factor k: stiffness_scale k and
//                  strength_scale k together (kept for the loop's one-factor calibration).
//   stiffness_scale The particle's stiffness by a factor k_E: the bulk material's moduli (Hertz-Mindlin
//                  contacts between sub-spheres and with walls) and every bond class's stiffness per
//                  area. A bonded-particle material's macro modulus scales with its contact and bond
//                  moduli at fixed ratios (Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41,
//                  1329, sec. 3.1: the deformability calibration); its strengths do not move.
//   strength_scale  Every bond class's strengths (sigma_c, tau_c) by a factor k_s: the macro strengths
//                  scale with the bond strengths (Potyondy & Cundall 2004, sec. 3.1: the strength
//                  calibration, done after the deformability one); the stiffness does not move.
//   bond_strength_ratio  Every bond class's shear strength set to tau_c = r sigma_c: the ratio that sets
//                  a BPM's UCS against its tensile strength (Potyondy & Cundall 2004, sec. 4;
//                  Scholtes & Donze 2013: UCS / sigma_t of 10-20 needs cohesion well above tension).
//   bond_stiffness_ratio  Every bond class's shear stiffness set to S_t = S_n / r: the ratio that
//                  sets a BPM's Poisson's ratio (Potyondy & Cundall 2004, sec. 3.1: nu rises with
//                  k_n / k_s).
//   bond_flaws     Flaws: each bond's strengths times its own factor drawn once from a Weibull
//                  distribution of modulus m and mean 1 (Weibull 1951; PFC's bonded-particle model
//                  draws each bond's strengths from a distribution too, Potyondy & Cundall 2004: a
//                  mean and a standard deviation). Seeded by the scenario's seed, drawn in the order of the scenario's bonds
//                  (reproducible whatever the threads). Not the size effect: the strengths' scatter
//                  between bonds, at any particle size.
#include <cmath>
#include <cstdint>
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
  double threshold_rate_s = 10.0;        // eps_dot_t (1/s): no increase below it
  double slope_per_decade = 0.5;         // a: DIF rises by a per decade of rate above the threshold
  double max_factor = 4.0;               // DIF_max: the bound
  // tau (s): the law's rate is each bond's normal strain rate averaged over tau (exponential, per bond:
  // r += min(1, dt / tau) (eps_dot - r)); 0: the rate of the step. A bond under vibration reaches its
  // peak stress where its elongation turns (rate ~ 0): the averaged rate is the loading's.
  double averaging_time_s = 0.0;
  // Physical rate per simulated rate: 1 for a run in real time (impacts, SHPB); a quasi-static material
  // test run faster than the lab test it stands for sets it to physical / simulated rate
  // (loading.physical_rate_s), so the law sees the lab's rates. Not a scenario key.
  double rate_scale = 1.0;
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

struct ScaleEffect {                     // stiffness_scale, strength_scale
  bool on = false;
  double factor = 1.0;
};

struct BondRatioEffect {                 // bond_strength_ratio (tau_c / sigma_c), bond_stiffness_ratio (S_n / S_t)
  bool on = false;
  double ratio = 1.0;
};

struct BondFlawsEffect {
  bool on = false;
  double weibull_modulus = 6.0;          // m (the strengths' coefficient of variation ~ 1.2 / m)
};

struct EffectsSpec {
  SizeStrengthEffect size_strength;
  RateStrengthEffect rate_strength;
  ComminutionEffect comminution;
  BondFrictionEffect bond_friction;
  InteractionRangeEffect interaction_range;
  MaterialScaleEffect material_scale;
  ScaleEffect stiffness_scale, strength_scale;
  BondRatioEffect bond_strength_ratio, bond_stiffness_ratio;
  BondFlawsEffect bond_flaws;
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

// The dynamic increase factor at a simulated strain rate (1/s); exactly 1 when off (Zhang & Zhao 2014's
// log-linear form above the threshold, bounded by DIF_max).
inline double rate_strength_factor(const RateStrengthEffect& e, double strain_rate_s) {
  const double rate = std::abs(strain_rate_s) * e.rate_scale;  // the physical rate (x 1 in real time)
  if (!e.on || !(rate > e.threshold_rate_s)) return 1.0;
  const double dif = 1.0 + e.slope_per_decade * std::log10(rate / e.threshold_rate_s);
  return dif < e.max_factor ? dif : e.max_factor;
}

// Each bond's flaw factor (bond_flaws), in the order of `bond_count` bonds: Weibull of modulus m
// scaled to mean 1, f = (-ln(1 - U))^(1/m) / Gamma(1 + 1/m), U uniform from the seed's Flaws stream.
std::vector<double> bond_flaw_factors(const BondFlawsEffect& e, std::uint64_t seed, size_t bond_count);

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
