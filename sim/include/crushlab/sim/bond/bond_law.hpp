#pragma once
// The interface every bond law declares (LAMMPS bond styles; Project Chrono DEM-Engine's declared
// material properties and per-contact history). A law is one class in one file under bond/ with:
//
//   static constexpr std::string_view kName;      // the scenario's bond_classes.NAME.law
//   static constexpr std::string_view kSource;    // the paper and equation it follows
//   static constexpr std::array<BondLawProperty, N> kProperties;  // class keys beyond the common ones
//   static constexpr int kHistoryDoubles;         // per-bond history beyond BondForceState
//   static BondBreakMode update(const BondClass&, const BondGeometry&, const BondKinematics&,
//                               BondForceState&, double* history, BondStresses&);
//   static double energy(const BondClass&, const BondGeometry&, const BondForceState&, const double* history);
//   static BondStiffness stiffness(const BondClass&, const BondGeometry&);  // for the time step
//
// and one line in bond_registry.cpp (`laws.add<NewLaw>();`). The engine keeps every bond's force and
// moment on its first sphere (BondForceState), applies them, and records breaks; the law owns the
// force-displacement rule, its history, its failure rule and its stiffness (the time step and the
// bonded network's bound, engine/timestep.cpp and engine/bond_network.cpp, ask the law for it).
// A law reads its own properties by name: BondClass::properties[property_index(kProperties, "key")].
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

namespace crushlab::sim {

// A strength class of bonds: the keys every law reads (the bonded disc and its stiffness and
// strength, as in PFC's bonded-particle models) and the law's own properties.
struct BondClass {
  std::string name;
  std::string law;                     // a name in the bond-law registry (its default_name() if unnamed)
  double normal_stiffness_n_m3 = 0.0;  // S_n, stiffness per unit area (N/m^3)
  double shear_stiffness_n_m3 = 0.0;   // S_t (N/m^3)
  double normal_strength_pa = 0.0;     // sigma_c (Pa)
  double shear_strength_pa = 0.0;      // tau_c (Pa)
  double disc_radius_m = 0.0;          // bonded-disc radius R_B (m), as printed ...
  double radius_multiplier = 0.0;      // ... or, when > 0, R_B = lambda min(r_a, r_b) per bond (PFC's pb_rmul)
  bool compression_relieves = true;    // parallel bond: eq. 9 as printed (see parallel_bond.hpp)
  std::vector<double> properties;      // the law's kProperties' values (index them with property_index)
};

// A property a law reads from its class beyond the common keys.
struct BondLawProperty {
  std::string_view key;      // scenario key, units in the name
  double default_value;      // NaN: required
  double min_value, max_value;  // accepted closed range
  std::string_view meaning;
};

// The index of the property `key` in a law's kProperties, found at compile time (a name the law
// does not declare does not compile): a law reads c.properties[property_index(kProperties, "key")].
template <size_t N>
consteval size_t property_index(const std::array<BondLawProperty, N>& declared, std::string_view key) {
  for (size_t i = 0; i < N; ++i)
    if (declared[i].key == key) return i;
  throw "property_index: the law declares no such property";  // not a constant expression: a compile error
}

// A bond's linearised stiffness in its four modes, as the time step needs it (engine/timestep.cpp,
// engine/bond_network.cpp): the force per relative displacement of the two contact points along the
// normal and across it, and the moment per relative rotation in bending and twist.
struct BondStiffness {
  double normal_n_m = 0.0;         // k_n
  double shear_n_m = 0.0;          // k_s (per transverse direction)
  double bending_n_m_rad = 0.0;    // k_b
  double twist_n_m_rad = 0.0;      // k_t
};

// The bonded disc: area A = pi R_B^2 and polar moment J = 1/2 pi R_B^4 (I = J/2 for bending).
struct BondGeometry {
  double area_m2 = 0.0, polar_m4 = 0.0, radius_m = 0.0;
  static BondGeometry of_radius(double rb) {
    const double r2 = rb * rb;
    return {std::numbers::pi * rb * rb, 0.5 * std::numbers::pi * r2 * r2, rb};
  }
  // The class's disc (disc_radius_m), for classes without a radius multiplier.
  static BondGeometry of(const BondClass& c) { return of_radius(c.disc_radius_m); }
  // The disc of a bond between spheres of radii r_a and r_b: R_B = lambda min(r_a, r_b) when the
  // class has a multiplier (PFC's linear parallel bond convention; Potyondy 2015), else disc_radius_m.
  static BondGeometry of(const BondClass& c, double r_a, double r_b) {
    return c.radius_multiplier > 0.0 ? of_radius(c.radius_multiplier * (r_a < r_b ? r_a : r_b)) : of(c);
  }
};

// The relative motion of the bonded pair over one step.
struct BondKinematics {
  double n[3];            // unit normal from the first sphere to the second
  double u[3];            // velocity of the first sphere's contact point relative to the second's (m/s)
  double w_rel[3];        // w_first - w_second (rad/s)
  double w_mean[3];       // (w_first + w_second) / 2 (rad/s)
  double dt_s;
  double strength_factor; // multiplies the strengths (the rate effect, effects.hpp); 1 without it
};

// Force and moment a bond carries, on its first sphere (the second feels the opposite).
struct BondForceState {
  double fn = 0.0;                 // normal force, + compressive (N)
  std::array<double, 3> ft{};      // shear force (N)
  double mn = 0.0;                 // twisting moment about n (N m)
  std::array<double, 3> mt{};      // bending moment (N m)
};

struct BondStresses {
  double sigma_pa = 0.0;  // the law's normal (tension/bending) stress after the update
  double tau_pa = 0.0;    // its shear (shear/twist) stress
};

enum class BondBreakMode : int { None = 0, TensionBending = 1, ShearTwist = 2 };

}  // namespace crushlab::sim
