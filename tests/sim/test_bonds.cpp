// Parallel bonds against closed forms: axial oscillation, Euler-Bernoulli cantilever, breakage at
// sigma_c and tau_c, energy conservation of an undamped bonded chain.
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
