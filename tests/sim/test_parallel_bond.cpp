// The parallel bond (sim/include/crushlab/sim/bond/parallel_bond.hpp) against closed forms.
// Translational modes: axial oscillation, Euler-Bernoulli cantilever, breakage at sigma_c and tau_c,
// energy conservation of an undamped bonded chain.
// Rotational modes against closed forms (Potyondy & Cundall 2004, eqs. 7-9; the
// paper's eqs. 7-9), on verification/bond_break.yaml's pair of kinematic spheres (R_B = 0.6 mm,
// S_n = 6e11, S_t = 3e11 N/m^3, sigma_c = 8, tau_c = 4 MPa):
//  - bending: the spheres spun oppositely about z at w/2 each (no relative velocity at the contact),
//    M_t = S_n (J/2) w t, sigma = 2 M_t R_B / J = S_n R_B w t reaches sigma_c at sigma_c / (S_n R_B w);
//  - twist: spun oppositely about the bond axis, M_n = S_t J w t, tau = M_n R_B / J = S_t R_B w t
//    reaches tau_c at tau_c / (S_t R_B w);
//  - compression relief (eq. 9 as printed): closing at v while bending, sigma = S_n (R_B w - v) t, so
//    the bond breaks at sigma_c / (S_n (R_B w - v)) — and at the bending time without the relief;
//  - a free bonded pair in rigid rotation: no shear force, no bending or twisting moment, only the
//    centripetal tension m w^2 d / 2 of each sphere.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_util.hpp"

using namespace crushlab::sim;

namespace {
double mass_of(const Scenario& s, int i) {
  const double r = s.spheres[i].radius_m;
  return s.materials[s.spheres[i].material].density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}
double distance(const Simulation& sim, int a, int b) {
  const State& st = sim.state();
  const int i = sim.slot_of(a), j = sim.slot_of(b);
  return std::sqrt(std::pow(st.x[i] - st.x[j], 2) + std::pow(st.y[i] - st.y[j], 2) + std::pow(st.z[i] - st.z[j], 2));
}

struct Broken {
  double t_s, sigma_pa, tau_pa;
  BondBreakMode mode;
};

Broken break_of(const std::vector<std::string>& set) {
  const auto f = crushlab::test::run_scenario_file("verification/bond_break.yaml", set);
  EXPECT_EQ(f.sim->bonds_broken(), 1);
  if (f.sim->bonds_broken() != 1) return {0, 0, 0, BondBreakMode::None};
  const BondBreak b = f.sim->bond_breaks().at(0);
  return {b.t_s, b.sigma_pa, b.tau_pa, b.mode};
}

const std::string kNoPull = "spheres.1.velocity_m_s=[0, 0, 0]";

}  // namespace

TEST(Sim_ParallelBond, AxialOscillationFrequency) {
  const auto s = load_scenario(crushlab::test::asset("verification/bond_oscillation.yaml"));
  Simulation sim(s, choose_time_step(s).step_s, 1);
  const double d0 = distance(sim, 0, 1);
  const long steps = static_cast<long>(s.time.duration_s / sim.dt());
  std::vector<double> up;  // times where d - d0 crosses zero upwards (linear interpolation)
  double prev = 0.0, prev_t = 0.0;
  for (long k = 0; k < steps; ++k) {
    sim.step();
    const double e = distance(sim, 0, 1) - d0;
    if (k > 0 && prev < 0.0 && e >= 0.0) up.push_back(prev_t + (sim.time_s() - prev_t) * (-prev / (e - prev)));
    prev = e;
    prev_t = sim.time_s();
  }
  ASSERT_GE(up.size(), 5u);
  const double period = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
  const BondClass& c = s.bond_classes[0];
  const double m1 = mass_of(s, 0), m_eff = m1 * mass_of(s, 1) / (m1 + mass_of(s, 1));
  const double omega = std::sqrt(c.normal_stiffness_n_m3 * ParallelBond::area(c) / m_eff);
  const double measured = 2.0 * std::numbers::pi / period;
  std::printf("[bond oscillation] omega %.6e rad/s (theory %.6e, %+.2e), %zu periods\n", measured, omega, measured / omega - 1,
              up.size() - 1);
  EXPECT_NEAR(measured, omega, 0.01 * omega);
  EXPECT_EQ(sim.bonds_broken(), 0);
}

TEST(Sim_ParallelBond, CantileverIsAnEulerBernoulliBeam) {
  const auto s = load_scenario(crushlab::test::asset("verification/bond_cantilever.yaml"));
  ASSERT_EQ(s.bonds.size(), 10u) << "nearest neighbours only";
  Simulation sim(s, choose_time_step(s).step_s, 1);
  const int tip = 10;
  const double z0 = sim.state().z[sim.slot_of(tip)];
  const long steps = static_cast<long>(s.time.duration_s / sim.dt());
  double sum = 0.0;
  long n = 0;
  for (long k = 0; k < steps; ++k) {
    sim.step();
    if (sim.time_s() > 0.045) {  // average the small residual oscillation after the ramp
      sum += sim.state().z[sim.slot_of(tip)] - z0;
      ++n;
    }
  }
  const double measured = -sum / static_cast<double>(n);
  const BondClass& c = s.bond_classes[0];
  const double lb = s.spheres[1].position_m.x() - s.spheres[0].position_m.x(), length = 10 * lb;
  const double ei = c.normal_stiffness_n_m3 * std::numbers::pi * std::pow(c.disc_radius_m, 4) / 4.0 * lb;
  const double force = -s.spheres[tip].force_n.z();
  const double theory = force * std::pow(length, 3) / (3.0 * ei);
  std::printf("[bond cantilever] tip deflection %.6e m (Euler-Bernoulli %.6e, %+.2e)\n", measured, theory, measured / theory - 1);
  EXPECT_NEAR(measured, theory, 0.05 * theory);
  EXPECT_EQ(sim.bonds_broken(), 0);
}

TEST(Sim_ParallelBond, QuasiStaticPullAndShearBreakAtStrength) {
  struct Case { const char* name; std::vector<std::string> set; BondBreakMode mode; bool tension; };
  for (const Case& c : {Case{"tension", {}, BondBreakMode::TensionBending, true},
                        Case{"shear", {"spheres.1.velocity_m_s=[0, 0.01, 0]"}, BondBreakMode::ShearTwist, false}}) {
    const auto f = crushlab::test::run_scenario_file("verification/bond_break.yaml", c.set);
    const auto& s = f.scenario;
    const BondClass& bc = s.bond_classes[0];
    ASSERT_EQ(f.sim->bonds_broken(), 1) << c.name;
    const BondBreak b = f.sim->bond_breaks().at(0);
    EXPECT_EQ(b.mode, c.mode) << c.name;
    const double v = s.spheres[1].velocity_m_s.norm();
    const double strength = c.tension ? bc.normal_strength_pa : bc.shear_strength_pa;
    const double stiffness = c.tension ? bc.normal_stiffness_n_m3 : bc.shear_stiffness_n_m3;
    const double t_theory = strength / (stiffness * v);  // stress = S v t
    const double stress = c.tension ? b.sigma_pa : b.tau_pa;
    std::printf("[bond break %s] stress at break %.6e Pa (strength %.6e, %+.2e), time %.6e s (theory %.6e, %+.2e)\n", c.name,
                stress, strength, stress / strength - 1, b.t_s, t_theory, b.t_s / t_theory - 1);
    EXPECT_NEAR(stress, strength, 0.01 * strength) << c.name;
    EXPECT_NEAR(b.t_s, t_theory, 0.01 * t_theory) << c.name;
  }
}

TEST(Sim_ParallelBond, UndampedChainConservesEnergy) {
  const auto s = load_scenario(crushlab::test::asset("verification/bond_chain_energy.yaml"));
  Simulation sim(s, choose_time_step(s).step_s, 1);
  const double e0 = sim.energies().total();
  const long steps = static_cast<long>(s.time.duration_s / sim.dt());
  double worst = 0.0, first = 0.0, last = 0.0;
  int nf = 0, nl = 0;
  double strain_max = 0.0;
  for (long k = 0; k < steps; ++k) {
    sim.step();
    if (k % 10 != 0) continue;
    const Energies e = sim.energies();
    strain_max = std::max(strain_max, e.bond_strain_j);
    const double rel = e.total() / e0 - 1.0;
    worst = std::max(worst, std::abs(rel));
    if (k < steps / 10) { first += rel; ++nf; }
    if (k > steps - steps / 10) { last += rel; ++nl; }
  }
  const double drift = last / nl - first / nf;
  std::printf("[bond chain energy] %ld steps: max |E/E0 - 1| = %.3e, drift of the mean = %.3e, peak strain share %.2f\n",
              steps, worst, drift, strain_max / e0);
  EXPECT_GT(strain_max, 0.1 * e0) << "the bonds must take up a real share of the energy";
  EXPECT_LT(worst, 5e-3);
  EXPECT_LT(std::abs(drift), 1e-3);
}

// A break by opposite spins (w/2 each, w = 20 rad/s): its mode, time t and stress at the closed form,
// the other stress nil. bending: sigma is the breaking stress, tau the other; twist the reverse.
static void expect_spin_break(const char* what, const std::vector<std::string>& spins, bool bending, double t, double strength) {
  std::vector<std::string> set{kNoPull};
  set.insert(set.end(), spins.begin(), spins.end());
  const Broken b = break_of(set);
  const double breaking = bending ? b.sigma_pa : b.tau_pa, other = bending ? b.tau_pa : b.sigma_pa;
  std::printf("[bond %s] break at %.6e s (closed form %.6e, %+.2e), stress %.4e Pa, other %.3e Pa\n", what, b.t_s, t, b.t_s / t - 1,
              breaking, other);
  EXPECT_EQ(b.mode, bending ? BondBreakMode::TensionBending : BondBreakMode::ShearTwist) << what;
  EXPECT_NEAR(b.t_s, t, 0.01 * t) << what;
  EXPECT_NEAR(breaking, strength, 0.01 * strength) << what;
  EXPECT_LT(std::abs(other), 1e-3 * strength) << what << ": the other mode must stay unloaded";
}

TEST(Sim_ParallelBond, BendingBreaksAtTheClosedForm) {
  const double w = 20.0, sn = 6.0e11, rb = 6.0e-4, sigma_c = 8.0e6;  // opposite spins about z leave no shear at the contact
  expect_spin_break("bending", {"spheres.0.angular_velocity_rad_s=[0, 0, -10]", "spheres.1.angular_velocity_rad_s=[0, 0, 10]"}, true,
                    sigma_c / (sn * rb * w), sigma_c);
}

TEST(Sim_ParallelBond, TwistBreaksAtTheClosedForm) {
  const double w = 20.0, st = 3.0e11, rb = 6.0e-4, tau_c = 4.0e6;  // a twist bends nothing
  expect_spin_break("twist", {"spheres.0.angular_velocity_rad_s=[-10, 0, 0]", "spheres.1.angular_velocity_rad_s=[10, 0, 0]"}, false,
                    tau_c / (st * rb * w), tau_c);
}

TEST(Sim_ParallelBond, CompressionRelievesBendingAsEquationNinePrints) {
  const double w = 20.0, v = 0.006, sn = 6.0e11, rb = 6.0e-4, sigma_c = 8.0e6;
  const std::vector<std::string> set{"spheres.1.velocity_m_s=[-0.006, 0, 0]", "spheres.0.angular_velocity_rad_s=[0, 0, -10]",
                                     "spheres.1.angular_velocity_rad_s=[0, 0, 10]", "time.duration_s=4e-3"};
  const Broken relieved = break_of(set);
  std::vector<std::string> plain = set;
  plain.push_back("bond_classes.red_dark_green.compression_relieves=false");
  const Broken unrelieved = break_of(plain);
  const double t_relief = sigma_c / (sn * (rb * w - v)), t_plain = sigma_c / (sn * rb * w);
  std::printf("[bond compression relief] break at %.6e s (closed form %.6e, %+.2e); without the relief %.6e s (%.6e, %+.2e)\n", relieved.t_s,
              t_relief, relieved.t_s / t_relief - 1, unrelieved.t_s, t_plain, unrelieved.t_s / t_plain - 1);
  EXPECT_EQ(relieved.mode, BondBreakMode::TensionBending);
  EXPECT_NEAR(relieved.t_s, t_relief, 0.01 * t_relief);
  EXPECT_NEAR(unrelieved.t_s, t_plain, 0.01 * t_plain);
}

TEST(Sim_ParallelBond, RigidRotationOfAPairLoadsOnlyTheCentripetalTension) {
  // Free spheres 2.001 mm apart turning together about z at w: v = w x r, the same spin.
  const double w = 50.0, d = 2.001e-3;
  const std::string v = std::to_string(0.5 * w * d);
  const auto s = load_scenario(crushlab::test::asset("verification/bond_break.yaml"),
                               {"spheres.0.fixed=false", "spheres.1.fixed=false", "spheres.0.velocity_m_s=[0, -" + v + ", 0]",
                                "spheres.1.velocity_m_s=[0, " + v + ", 0]", "spheres.0.angular_velocity_rad_s=[0, 0, 50]",
                                "spheres.1.angular_velocity_rad_s=[0, 0, 50]", "time.duration_s=0.0628"});
  Simulation sim(s, choose_time_step(s).step_s, 1);
  const long steps = static_cast<long>(std::ceil(0.5 * std::numbers::pi / w / sim.dt()));  // a quarter turn
  double tension = 0.0;  // the bond's axial oscillation (it starts unstretched) averaged out
  for (long k = 0; k < steps; ++k) {
    sim.step();
    tension -= sim.bond_state(0).fn / static_cast<double>(steps);
  }
  const double r = s.spheres[0].radius_m, m = s.materials[s.spheres[0].material].density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double centripetal = m * w * w * 0.5 * d;
  const BondForceState& b = sim.bond_state(0);
  const double ft = std::hypot(b.ft[0], b.ft[1], b.ft[2]), mt = std::hypot(b.mt[0], b.mt[1], b.mt[2]);
  const double rb = s.bond_classes[0].disc_radius_m;
  std::printf("[bond rigid rotation] quarter turn: mean tension %.4e N (centripetal %.4e), |F_t| %.3e N, |M_t|/R_B %.3e N, |M_n|/R_B %.3e N\n",
              tension, centripetal, ft, mt / rb, std::abs(b.mn) / rb);
  EXPECT_EQ(sim.bonds_broken(), 0);
  EXPECT_NEAR(tension, centripetal, 0.05 * centripetal) << "the bond holds the pair on its circle";
  EXPECT_LT(ft, 0.02 * centripetal) << "a rigid rotation shears nothing";
  EXPECT_LT(mt / rb, 0.02 * centripetal) << "a rigid rotation bends nothing";
  EXPECT_LT(std::abs(b.mn) / rb, 0.02 * centripetal) << "a rigid rotation twists nothing";
}
