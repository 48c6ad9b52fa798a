#pragma once
// The interface every contact law declares (LAMMPS pair styles; Project Chrono DEM-Engine's declared
// material properties and per-contact history). A law is one class in one file under contact/ with:
//
//   static constexpr std::string_view kName;     // the scenario's pairs[].law
//   static constexpr std::string_view kSource;   // the paper and equation it follows
//   static constexpr std::array<std::string_view, N> kMaterialProperties, kPairProperties;  // what it reads
//   static constexpr int kHistoryDoubles;        // per contact, at most 3 (the engine keeps 3)
//   static ContactCoefficients coefficients(const Material&, const Material&, const PairProperties&);
//   static void evaluate(const ContactCoefficients&, double r_eff, double m_eff, double overlap,
//                        const double n[3], const double u[3], double dt, double history[3], ContactResult&);
//   static double energy(const ContactCoefficients&, double r_eff, double overlap);  // elastic normal energy
//
// and one line in contact_registry.cpp (`laws.add<NewLaw>();`). The engine finds the pairs and wall
// contacts, computes the geometry and relative velocity, keeps the history, applies the forces and
// the rolling friction (rolling_friction_cdt.hpp); the law owns the force-displacement rule.
// One contact law runs per scenario (the pair loop is compiled per law; wall contacts call the law's
// evaluate through the registry entry). The automatic time step is estimated with Hertz theory
// (engine/timestep.cpp) whatever the law: a law much stiffer than Hertz at the same E* wants a fixed
// time.step_s.
#include <array>

namespace crushlab::sim {

// Per pair of materials: what the laws read, computed once by the law's coefficients().
struct ContactCoefficients {
  double e_star_pa = 0.0;     // effective Young's modulus E*
  double g_star_pa = 0.0;     // effective shear modulus G*
  double damping = 0.0;       // -2 sqrt(5/6) beta  (>= 0)
  double mu_s = 0.0;          // static friction
  double mu_r = 0.0;          // rolling friction (used by RollingFrictionCDT)
  double restitution = 1.0;
  std::array<double, 4> extra{};  // a law's own coefficients
};

struct ContactResult {
  double fn = 0.0;                 // total normal force on a, positive = repulsive (N)
  std::array<double, 3> ft{};      // tangential force on a (N)
  double energy_n = 0.0;           // elastic normal energy (J)
  bool sliding = false;
};

}  // namespace crushlab::sim
