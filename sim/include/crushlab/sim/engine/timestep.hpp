#pragma once
// Time-step selection: Rayleigh time (Li, Xu & Thornton 2005; EDEM's rule), the contact law's own
// collision time and stiffness at the scenario's fastest approach (ContactTimeScales: Hertz's for
// hertz_mindlin, Johnson 1985, eq. 11.47), and the bonded network's bound from each bond law's
// stiffness (BondStiffness). The engine asks the laws; it assumes none.
#include <vector>

#include "crushlab/sim/scenario/scenario.hpp"

namespace crushlab::sim {

struct TimeStepReport {
  double step_s = 0.0;
  bool automatic = true;
  double rayleigh_time_s = 0.0;       // min over spheres of pi R sqrt(rho/G) / (0.1631 nu + 0.8766)
  double contact_time_s = 0.0;        // the law's collision time, min over contact kinds at the fastest approach
                                      // (summary.json's hertz_contact_time_s, the name it had when Hertz was the only law)
  double stability_bound_s = 0.0;     // min(T_R, 2 sqrt(m*/k_max), bond bound)
  double bond_bound_s = 0.0;          // 2 / omega_max of the bonded network, a safe per-sphere bound (infinite without bonds)
  double bond_network_bound_s = 0.0;  // 2 / omega_max of the bonded network, its true value (Lanczos; infinite without bonds)
  double approach_speed_m_s = 0.0;    // fastest approach assumed: 2 (max |v| + |g| duration) for pairs
};

// Rayleigh wave time for a sphere (Li, Xu & Thornton 2005, Powder Technol. 160, eq. 22).
double rayleigh_time(double radius_m, double density_kg_m3, double shear_modulus_pa, double poisson_ratio);
// Each bond class's law in the scenario's registry (throws std::invalid_argument for a name it lacks).
std::vector<const BondLawEntry*> bond_class_laws(const Scenario& s);

// omega^2 of a bonded pair's stiffest mode for a bond of stiffness k (its law's stiffness(); for
// the parallel bond k_n = S_n A, k_s = S_t A, bending S_n J/2, twist S_t J): stretch
// k_n (1/m_a + 1/m_b), twist k_t (1/I_a + 1/I_b), and per transverse direction shear coupled with
// bending through the spins (for equal spheres the shear mode is 7 k_s / m); arms from the centres
// to the bond's contact point; a fixed sphere has no mass term.
double bonded_pair_omega2(const BondStiffness& k, double m_a, double i_a, double arm_a, double m_b, double i_b, double arm_b,
                          bool fixed_a = false, bool fixed_b = false);
// Velocity-Verlet bound of the bonded network, dt < 2 / omega_max, with omega_max^2 bounded by the
// largest per-sphere sum of its bonds' pair eigenvalues (exact for one pair; infinite without bonds).
double bond_time_step_bound(const Scenario& s);

// The bonded network's own omega_max^2 (engine/bond_network.cpp): the largest eigenvalue of the
// mass-normalised parallel-bond stiffness, by `lanczos_steps` Lanczos steps from a fixed start (a
// lower bound that converges fast; within 1e-3 of the exact value on the tests' networks). 0 without bonds.
double bond_network_omega2(const Scenario& s, int lanczos_steps = 60);
// Velocity Verlet's true bound for the bonded network, 2 / omega_max (infinite without bonds).
double bond_network_time_step_bound(const Scenario& s);

// Chooses (or checks) the time step; throws InputError if a fixed step exceeds the stability bound.
TimeStepReport choose_time_step(const Scenario& s);

}  // namespace crushlab::sim
