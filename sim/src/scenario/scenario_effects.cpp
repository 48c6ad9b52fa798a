// The scenario's candidate effects (`effects:`, sim/bond/effects.hpp), read after the bond classes and
// the cohesive particle (scenario_parts.hpp).
#include <fmt/format.h>

#include <optional>

#include "crushlab/sim/bond/mohr_coulomb_bond.hpp"
#include "scenario_parts.hpp"

namespace crushlab::sim::scenario_parts {

namespace {

using core::kNonNegative;
using core::kPositive;

// stiffness_scale (effects.hpp): the particle's bulk and sub-sphere moduli and every bond class's
// stiffness per area x k (Potyondy & Cundall 2004, sec. 3.1).
void scale_particle_stiffness(Scenario& s, double k) {
  std::vector<int> mats{s.particle.bulk_material};
  if (s.particle.sub_material != s.particle.bulk_material && s.particle.sub_material > 0) mats.push_back(s.particle.sub_material);
  for (int m : mats) {
    s.materials[m].young_modulus_pa *= k;
    s.materials[m].shear_modulus_pa *= k;
  }
  for (auto& c : s.bond_classes) {
    c.normal_stiffness_n_m3 *= k;
    c.shear_stiffness_n_m3 *= k;
  }
}

// strength_scale (effects.hpp): every bond class's strengths x k.
void scale_bond_strengths(Scenario& s, double k) {
  for (auto& c : s.bond_classes) {
    c.normal_strength_pa *= k;
    c.shear_strength_pa *= k;
  }
}

// A factor effect ({factor: k}): on, its factor read and checked.
double read_factor(const Reader& r, const YAML::Node& n, const std::string& path, ScaleEffect& x) {
  r.keys(n, path, {"factor"});
  x.on = true;
  x.factor = r.number(n, path, "factor", 1.0, [](double v) { return v >= 0.01 && v <= 1000.0; }, "in [0.01, 1000]");
  return x.factor;
}

// The effect's sub-map when the scenario names it (an absent or empty entry leaves it off).
std::optional<YAML::Node> given(const YAML::Node& e, const char* name) {
  YAML::Node n = e[name];
  if (!n.IsDefined() || n.IsNull()) return std::nullopt;
  return n;
}

// The material's calibration (effects.hpp): ratios first, then the factors (they commute).
void read_calibration(const Reader& r, const YAML::Node& e, Scenario& s) {
  if (const auto g = given(e, "bond_strength_ratio")) {
    r.keys(*g, "effects.bond_strength_ratio", {"shear_to_normal"});
    auto& x = s.effects.bond_strength_ratio;
    x.on = true;
    x.ratio = r.number(*g, "effects.bond_strength_ratio", "shear_to_normal", 0.5, [](double v) { return v >= 0.05 && v <= 20.0; }, "in [0.05, 20] (tau_c / sigma_c)");
    for (auto& c : s.bond_classes) c.shear_strength_pa = x.ratio * c.normal_strength_pa;
  }
  if (const auto g = given(e, "bond_stiffness_ratio")) {
    r.keys(*g, "effects.bond_stiffness_ratio", {"normal_to_shear"});
    auto& x = s.effects.bond_stiffness_ratio;
    x.on = true;
    x.ratio = r.number(*g, "effects.bond_stiffness_ratio", "normal_to_shear", 2.0, [](double v) { return v >= 0.5 && v <= 20.0; }, "in [0.5, 20] (S_n / S_t)");
    for (auto& c : s.bond_classes) c.shear_stiffness_n_m3 = c.normal_stiffness_n_m3 / x.ratio;
  }
  double k_stiff = 1.0, k_strength = 1.0;
  if (const auto g = given(e, "material_scale")) {
    ScaleEffect both;
    const double k = read_factor(r, *g, "effects.material_scale", both);
    s.effects.material_scale = {true, k};
    k_stiff *= k;
    k_strength *= k;
  }
  if (const auto g = given(e, "stiffness_scale")) k_stiff *= read_factor(r, *g, "effects.stiffness_scale", s.effects.stiffness_scale);
  if (const auto g = given(e, "strength_scale")) k_strength *= read_factor(r, *g, "effects.strength_scale", s.effects.strength_scale);
  const bool any = s.effects.material_scale.on || s.effects.stiffness_scale.on || s.effects.strength_scale.on ||
                   s.effects.bond_strength_ratio.on || s.effects.bond_stiffness_ratio.on;
  if (any && !s.particle.present) r.fail(e, "effects", "expected a cohesive_particle (the calibration effects act on its material)");
  if (k_stiff != 1.0) scale_particle_stiffness(s, k_stiff);
  if (k_strength != 1.0) scale_bond_strengths(s, k_strength);
  if (const auto g = given(e, "bond_flaws")) {
    r.keys(*g, "effects.bond_flaws", {"weibull_modulus"});
    auto& x = s.effects.bond_flaws;
    x.on = true;
    x.weibull_modulus = r.number(*g, "effects.bond_flaws", "weibull_modulus", 6.0, [](double v) { return v >= 1.0 && v <= 100.0; }, "in [1, 100]");
  }
}

// Candidate effects (effects.hpp): a sub-map turns an effect on.
}  // namespace

void read_effects(const Reader& r, const YAML::Node& root, Scenario& s) {
  YAML::Node e = root["effects"];
  if (!e.IsDefined() || e.IsNull()) return;
  r.require_map(e, "effects");
  r.keys(e, "effects", {"size_strength", "rate_strength", "comminution", "bond_friction", "interaction_range", "material_scale", "stiffness_scale",
                        "strength_scale", "bond_strength_ratio", "bond_stiffness_ratio", "bond_flaws"});
  read_calibration(r, e, s);
  if (YAML::Node n = e["bond_friction"]; n.IsDefined() && !n.IsNull()) {
    r.keys(n, "effects.bond_friction", {"friction_angle_deg"});
    auto& x = s.effects.bond_friction;
    x.on = true;
    x.friction_angle_deg = r.number(n, "effects.bond_friction", "friction_angle_deg", 30.0, [](double v) { return v >= 0.0 && v <= 89.0; }, "in [0, 89] (deg)");
    // The effect turns parallel bonds into their Mohr-Coulomb extension (the same force law with a
    // confinement-dependent shear strength), its other properties at their declared defaults.
    const BondLawRegistry& laws = *s.laws.bond;
    const int to = laws.index_of(MohrCoulombBond::kName);
    if (to < 0) r.fail(n, "effects.bond_friction", fmt::format("expected the bond law {} in the registry", MohrCoulombBond::kName));
    const BondLawEntry& mc = laws.at(to);
    for (auto& c : s.bond_classes) {
      if (c.law == MohrCoulombBond::kName) continue;  // already has its own phi_b
      if (c.law != MohrCoulombBond::kExtends)
        r.fail(n, "effects.bond_friction", fmt::format("expected {} classes, {} is {}", MohrCoulombBond::kExtends, c.name, c.law));
      const double beta = c.properties[property_index(ParallelBond::kProperties, "moment_contribution")];  // kept
      c.law = std::string(MohrCoulombBond::kName);
      c.properties = mc.default_values();
      c.properties[static_cast<size_t>(mc.property_index("friction_angle_deg"))] = x.friction_angle_deg;
      c.properties[static_cast<size_t>(mc.property_index("moment_contribution"))] = beta;
    }
  }
  if (YAML::Node n = e["interaction_range"]; n.IsDefined() && !n.IsNull()) {
    r.keys(n, "effects.interaction_range", {"increase"});  // read (and applied) with the cohesive particle, before its bonds
    if (!s.particle.present) r.fail(n, "effects.interaction_range", "expected a cohesive_particle (its bonding rule is what the range widens)");
  }
  if (YAML::Node n = e["size_strength"]; n.IsDefined() && !n.IsNull()) {
    r.keys(n, "effects.size_strength", {"weibull_modulus", "reference_diameter_m"});
    auto& x = s.effects.size_strength;
    x.on = true;
    x.weibull_modulus = r.number(n, "effects.size_strength", "weibull_modulus", 5.6, kPositive, "> 0");
    x.reference_diameter_m = r.number(n, "effects.size_strength", "reference_diameter_m", 0.015, kPositive, "> 0 (m)");
    if (!s.particle.present) r.fail(n, "effects.size_strength", "expected a cohesive_particle (the size is its diameter)");
    const double f = size_strength_factor(x, s.particle.spec.diameter_m);
    for (auto& c : s.bond_classes) {  // after the build: the defect ordering by strength is unchanged by one factor
      c.normal_strength_pa *= f;
      c.shear_strength_pa *= f;
    }
  }
  if (YAML::Node n = e["rate_strength"]; n.IsDefined() && !n.IsNull()) {
    r.keys(n, "effects.rate_strength", {"threshold_rate_s", "slope_per_decade", "max_factor", "averaging_time_s"});
    auto& x = s.effects.rate_strength;
    x.on = true;
    x.threshold_rate_s = r.number(n, "effects.rate_strength", "threshold_rate_s", 10.0, kPositive, "> 0 (1/s)");
    x.slope_per_decade = r.number(n, "effects.rate_strength", "slope_per_decade", 0.5, kNonNegative, ">= 0 (DIF per decade of rate)");
    x.max_factor = r.number(n, "effects.rate_strength", "max_factor", 4.0, [](double v) { return v >= 1.0 && v <= 100.0; }, "in [1, 100]");
    x.averaging_time_s = r.number(n, "effects.rate_strength", "averaging_time_s", 0.0, [](double v) { return v >= 0.0 && v <= 1.0; },
                                  "in [0, 1] (s; 0: the step's own rate)");
  }
  if (YAML::Node n = e["comminution"]; n.IsDefined() && !n.IsNull()) {
    r.keys(n, "effects.comminution", {"threshold_j_kg", "energy_scale_j_kg", "t10"});
    auto& x = s.effects.comminution;
    x.on = true;
    x.threshold_j_kg = r.number(n, "effects.comminution", "threshold_j_kg", 0.0, kNonNegative, ">= 0 (J/kg)");
    x.energy_scale_j_kg = r.number(n, "effects.comminution", "energy_scale_j_kg", 2000.0, kPositive, "> 0 (J/kg)");
    x.t10 = r.number(n, "effects.comminution", "t10", 0.3, [](double v) { return v > 0.0 && v < 1.0; }, "in (0, 1)");
  }
}

}  // namespace crushlab::sim::scenario_parts
