// The scenario's candidate effects (`effects:`, sim/bond/effects.hpp), read after the bond classes and
// the cohesive particle (scenario_parts.hpp).
#include <fmt/format.h>

#include "crushlab/sim/bond/mohr_coulomb_bond.hpp"
#include "scenario_parts.hpp"

namespace crushlab::sim::scenario_parts {

namespace {

using core::kNonNegative;
using core::kPositive;

// material_scale (effects.hpp): the particle's bulk and sub-sphere moduli, every bond class's stiffness
// per area and strengths x k (Potyondy & Cundall 2004, sec. 3.1).
void scale_particle_material(Scenario& s, double k) {
  std::vector<int> mats{s.particle.bulk_material};
  if (s.particle.sub_material != s.particle.bulk_material && s.particle.sub_material > 0) mats.push_back(s.particle.sub_material);
  for (int m : mats) {
    s.materials[m].young_modulus_pa *= k;
    s.materials[m].shear_modulus_pa *= k;
  }
  for (auto& c : s.bond_classes) {
    c.normal_stiffness_n_m3 *= k;
    c.shear_stiffness_n_m3 *= k;
    c.normal_strength_pa *= k;
    c.shear_strength_pa *= k;
  }
}

// Candidate effects (effects.hpp): a sub-map turns an effect on.
}  // namespace

void read_effects(const Reader& r, const YAML::Node& root, Scenario& s) {
  YAML::Node e = root["effects"];
  if (!e.IsDefined() || e.IsNull()) return;
  r.require_map(e, "effects");
  r.keys(e, "effects", {"size_strength", "rate_strength", "comminution", "bond_friction", "interaction_range", "material_scale"});
  if (YAML::Node n = e["material_scale"]; n.IsDefined() && !n.IsNull()) {
    r.keys(n, "effects.material_scale", {"factor"});
    auto& x = s.effects.material_scale;
    x.on = true;
    x.factor = r.number(n, "effects.material_scale", "factor", 1.0, [](double v) { return v >= 0.01 && v <= 1000.0; }, "in [0.01, 1000]");
    if (!s.particle.present) r.fail(n, "effects.material_scale", "expected a cohesive_particle (its material is what is scaled)");
    scale_particle_material(s, x.factor);
  }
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
      c.law = std::string(MohrCoulombBond::kName);
      c.properties = mc.default_values();
      c.properties[static_cast<size_t>(mc.property_index("friction_angle_deg"))] = x.friction_angle_deg;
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
    r.keys(n, "effects.rate_strength", {"reference_rate_s", "exponent"});
    auto& x = s.effects.rate_strength;
    x.on = true;
    x.reference_rate_s = r.number(n, "effects.rate_strength", "reference_rate_s", 200.0, kPositive, "> 0 (1/s)");
    x.exponent = r.number(n, "effects.rate_strength", "exponent", 1.0, kPositive, "> 0");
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
