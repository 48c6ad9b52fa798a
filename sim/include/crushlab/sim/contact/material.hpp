#pragma once
// Materials and pair (interaction) properties, as given in scenario files. SI units.
#include <cmath>
#include <numbers>
#include <string>

namespace crushlab::sim {

struct Material {
  std::string name;
  double young_modulus_pa = 0.0;   // Pa
  double shear_modulus_pa = 0.0;   // Pa; E = 2 G (1 + nu) for an isotropic solid
  double poisson_ratio = 0.0;      // -
  double density_kg_m3 = 0.0;      // kg/m^3
};

// Properties of one unordered pair of materials.
struct PairProperties {
  double restitution = 1.0;       // coefficient of restitution e in (0, 1]
  double static_friction = 0.0;   // Coulomb coefficient mu_s >= 0
  double rolling_friction = 0.0;  // EDEM constant-directional-torque coefficient mu_r >= 0
};

// Volume of a sphere of radius r (m^3).
inline double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }
// A sub-sphere's mass as the engine gives it (kg), the one expression every reader of a state uses
// (engine, bonded-network bound, a run's end read back), so their masses agree to the bit.
inline double sphere_mass_kg(double density_kg_m3, double radius_m) {
  return density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * std::pow(radius_m, 3);
}

// Completes an isotropic material from Poisson's ratio and one of E or G.
void complete_elastic_constants(Material& m);

}  // namespace crushlab::sim
