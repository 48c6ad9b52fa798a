#pragma once
// The interface every contact law declares (LAMMPS pair styles; Project Chrono DEM-Engine's declared
// material properties and per-contact history). A law is one class in one file under contact/ with:
//
//   static constexpr std::string_view kName;     // the scenario's pairs[].law
//   static constexpr std::string_view kSource;   // the paper and equation it follows
//   static constexpr std::array<std::string_view, N> kMaterialProperties, kPairProperties;  // what it reads
//   static constexpr int kHistoryDoubles;        // per contact, at most 3 (the engine keeps 3)
//   static ContactCoefficients coefficients(const Material&, const Material&, const PairProperties&);
//   static void evaluate(const ContactCoefficients&, const ContactKinematics&, double history[3], ContactResult&);
//   static double energy(const ContactCoefficients&, double r_eff, double overlap);  // elastic normal energy
//   static ContactTimeScales time_scales(const ContactCoefficients&, double r_eff, double m_eff, double v);
//
// and one line in contact_registry.cpp (`laws.add<NewLaw>();`). The engine finds the pairs and wall
// contacts, computes the geometry and relative velocity, keeps the history, applies the forces and
// the rolling friction (rolling_friction_cdt.hpp); the law owns the force-displacement rule.
// One contact law runs per scenario (the pair loop is compiled per law; wall contacts call the law's
// evaluate through the registry entry). The time step (engine/timestep.cpp) asks the law for its
// collision's duration and stiffest normal response (time_scales): the engine assumes no law.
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

// One contact at one step, as the engine hands it to a law. The engine integrates with velocity
// Verlet: positions (hence the overlap) are at the end of the step, velocities at its middle. Two
// relative velocities of a's contact point with respect to b's are given:
//   u_step: the half-step velocity; u_step dt is exactly the step's relative displacement, so
//           histories (a tangential spring) are advanced with it;
//   u_end:  the end-of-step velocity estimated from the last step's forces,
//           v + (dt/2) F_last / m and w + (dt/2) T_last / I: the rate for velocity-dependent forces
//           (damping), which would otherwise lag the overlap by half a step (a first-order error in
//           the restitution: -1.8 % at e = 0.2 and 50 steps per contact; with u_end and Hertz-Mindlin's first-step
//           dashpot impulse, -0.33 %).
struct ContactKinematics {
  double r_eff_m = 0.0, m_eff_kg = 0.0;  // R* = R_a R_b/(R_a + R_b) (R_a on a wall), m* likewise
  double overlap_m = 0.0;                // > 0
  double n[3] = {0, 0, 1};               // unit normal from a to b
  double u_step[3] = {0, 0, 0};          // m/s
  double u_end[3] = {0, 0, 0};           // m/s
  double dt_s = 0.0;
  bool first_step = false;               // the contact's first step (no contact at the last one)
};

// The kinematics of one contact as the pair and wall loops build it (pair_kernel.hpp,
// wall/wall_contacts.cpp): the geometry, with both relative velocities to be filled by
// contact_point_velocity.
inline ContactKinematics contact_kinematics(double r_eff_m, double m_eff_kg, double overlap_m, const double n[3], double dt_s,
                                            bool first_step) {
  ContactKinematics k;
  k.r_eff_m = r_eff_m;
  k.m_eff_kg = m_eff_kg;
  k.overlap_m = overlap_m;
  k.n[0] = n[0]; k.n[1] = n[1]; k.n[2] = n[2];
  k.dt_s = dt_s;
  k.first_step = first_step;
  return k;
}

// The velocity of a's contact point relative to b's, u = v_a - v_b + lever (s x m). Between two
// spheres s = arm_a w_a + arm_b w_b, m = n (from a to b) and lever = 1; a sphere on a wall has
// s = w, m = the wall's normal towards the sphere and lever = -(its centre's distance), so
// u = v - v_wall - dist (w x m), the contact point lying at -dist m from the centre.
inline void contact_point_velocity(const double va[3], const double vb[3], const double s[3], const double m[3], double lever,
                                   double u[3]) {
  u[0] = va[0] - vb[0] + lever * (s[1] * m[2] - s[2] * m[1]);
  u[1] = va[1] - vb[1] + lever * (s[2] * m[0] - s[0] * m[2]);
  u[2] = va[2] - vb[2] + lever * (s[0] * m[1] - s[1] * m[0]);
}

// What the time step needs of a law (engine/timestep.cpp): for a head-on collision of two bodies of
// effective radius R* and mass m* at approach speed v, its duration (the step resolves it with
// time.steps_per_contact steps) and the highest normal stiffness dF_n/dd reached during it
// (velocity Verlet is stable for dt < 2 sqrt(m* / k)).
struct ContactTimeScales {
  double duration_s = 0.0;
  double max_stiffness_n_m = 0.0;
};

struct ContactResult {
  double fn = 0.0;                 // total normal force on a, positive = repulsive (N)
  std::array<double, 3> ft{};      // tangential force on a (N)
  double energy_n = 0.0;           // elastic normal energy (J)
  bool sliding = false;
};

}  // namespace crushlab::sim
