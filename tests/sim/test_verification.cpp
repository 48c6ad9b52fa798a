// Verification suite: the scenarios in assets/verification against closed-form results.
// Each test prints "measured vs theory" so the figures can be quoted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <numbers>

#include "test_util.hpp"

using namespace crushlab::sim;
using crushlab::test::run_scenario_file;
using crushlab::test::e_star;
using crushlab::test::hertz;
using crushlab::test::HertzTheory;
using crushlab::test::sphere_mass;

TEST(Sim_HertzNormal, SphereOnRigidPlane) {
  const auto f = run_scenario_file("verification/hertz_sphere_plane.yaml");
  const auto& s = f.scenario;
  const double r = s.spheres[0].radius_m, v = -s.spheres[0].velocity_m_s.z();
  const auto th = hertz(e_star(s.materials[0], s.materials[1]), r, sphere_mass(s.materials[0], r), v);
  crushlab::test::expect_hertz(f.sim->probes()[0].summary, th, 0.005, "sphere-plane");
  EXPECT_NEAR(f.sim->probes()[0].summary.rebound_velocity[2], v, 1e-4 * v);  // elastic
}

TEST(Sim_HertzNormal, SphereOnSphere) {
  const auto f = run_scenario_file("verification/hertz_sphere_sphere.yaml");
  const auto& s = f.scenario;
  const double r = s.spheres[0].radius_m, v = s.spheres[0].velocity_m_s.x() - s.spheres[1].velocity_m_s.x();
  const double m = sphere_mass(s.materials[0], r);
  const auto th = hertz(e_star(s.materials[0], s.materials[0]), r / 2, m / 2, v);
  crushlab::test::expect_hertz(f.sim->probes()[0].summary, th, 0.005, "sphere-sphere");
}

class Sim_Restitution : public ::testing::TestWithParam<double> {};

TEST_P(Sim_Restitution, ReboundEqualsInput) {
  const double e = GetParam();
  const auto f = run_scenario_file("verification/restitution.yaml", {"pairs.0.restitution=" + std::to_string(e)});
  const auto& p = f.sim->probes()[0].summary;
  ASSERT_TRUE(p.rebounded);
  const double measured = p.rebound_velocity[2] / -p.incident_velocity[2];
  std::printf("[restitution] input %.3f measured %.6f (%+.2e)\n", e, measured, measured / e - 1);
  EXPECT_NEAR(measured, e, 0.005 * e);
}

INSTANTIATE_TEST_SUITE_P(Inputs, Sim_Restitution, ::testing::Values(0.2, 0.5, 0.8, 0.95));

namespace {
struct Oblique {
  double theta_deg, et, omega, et_theory, omega_theory;
};
// Chung & Ooi's test 4 (chung_ooi_4_oblique.yaml, alumina, e = 0.98, mu = 0.092) at the automatic step.
Oblique oblique(double theta_deg) {
  const double th = theta_deg * std::numbers::pi / 180.0, v = 3.9;
  const auto f = run_scenario_file("verification/chung_ooi_4_oblique.yaml",
                                   {fmt::format("spheres.0.velocity_m_s=[{:.17g}, 0, {:.17g}]", v * std::sin(th), -v * std::cos(th))});
  const auto& s = f.scenario;
  const double mu = s.pairs[0].props.static_friction, e = s.pairs[0].props.restitution, r = s.spheres[0].radius_m;
  const auto& p = f.sim->probes()[0].summary;
  EXPECT_TRUE(p.rebounded);
  Oblique o;
  o.theta_deg = theta_deg;
  o.et = p.rebound_velocity[0] / (v * std::sin(th));
  o.omega = p.rebound_angular_velocity[1];  // +y: the rolling sense for motion along +x
  o.et_theory = 1.0 - mu * (1.0 + e) / std::tan(th);
  o.omega_theory = 2.5 * mu * (1.0 + e) * v * std::cos(th) / r;
  return o;
}
}  // namespace

TEST(Sim_ObliqueImpact, SmoothTransitionToSticking) {
  std::vector<double> spin;  // normalised spin omega' R / (mu (1 + e) v cos theta): 2.5 when sliding
  for (double th = 5.0; th <= 85.0; th += 1.0) {
    const Oblique o = oblique(th);
    spin.push_back(2.5 * o.omega / o.omega_theory);
    if (static_cast<int>(th) % 5 == 0)
      std::printf("[oblique sweep] theta %4.1f  e_t %.5f  normalised spin %.4f\n", th, o.et, spin.back());
    // The friction impulse is at most mu times the normal one, so e_t >= 1 - mu (1 + e) / tan(theta)
    // (equality while sliding throughout, Maw et al. 1976); it removes tangential speed, never adds.
    EXPECT_GE(o.et, o.et_theory - 2e-3) << "friction impulse above mu x normal impulse at " << th;
    if (spin.back() > 2.5 * 0.995) {
      EXPECT_NEAR(o.et, o.et_theory, 2e-3) << "gross sliding at " << th;
    }
    EXPECT_LE(o.et, 1.0 + 1e-9);
    EXPECT_LE(spin.back(), 2.5 * 1.01) << "friction impulse above mu x normal impulse at " << th;
  }
  EXPECT_LT(spin.front(), 2.0) << "small angles must stick, not slide";
  // Continuous (no jump between 1-degree steps) and non-decreasing towards the sliding plateau.
  for (size_t k = 1; k < spin.size(); ++k) EXPECT_LT(std::abs(spin[k] - spin[k - 1]), 0.25) << "jump at " << 5 + k;
  for (size_t k = 1; k < spin.size(); ++k) EXPECT_GE(spin[k], spin[k - 1] - 1e-3) << "spin must grow towards sliding";
}

TEST(Sim_EnergyConservation, UndampedFrictionlessCloud) {
  const auto s = load_scenario(crushlab::test::asset("verification/energy_cloud.yaml"));
  const auto ts = choose_time_step(s);
  Simulation sim(s, ts.step_s, 1);
  const double e0 = sim.energies().total();
  double worst = 0.0;
  bool elastic_seen = false;
  for (int k = 0; k < 100; ++k) {
    sim.run_steps(1000);
    const Energies e = sim.energies();
    elastic_seen = elastic_seen || e.elastic_normal_j > 0.0;
    worst = std::max(worst, std::abs(e.total() / e0 - 1.0));
  }
  int changed = 0;
  for (size_t i = 0; i < s.spheres.size(); ++i)
    changed += std::abs(sim.state().vx[i] - s.spheres[sim.state().id[i]].velocity_m_s.x()) > 1e-6;
  std::printf("[energy] %ld steps, %d of %zu spheres deflected, max |E/E0 - 1| = %.3e\n", sim.steps(), changed, s.spheres.size(), worst);
  EXPECT_EQ(sim.steps(), 100000);
  EXPECT_GT(changed, static_cast<int>(s.spheres.size()) / 2) << "too few collisions to test anything";
  EXPECT_LE(worst, 1e-4);
}

TEST(Sim_Threads, OneAndTwoThreadsBitIdentical) {
  auto run = [](int threads) {
    auto s = load_scenario(crushlab::test::asset("scenarios/default.yaml"), {"time.duration_s=6.0e-5"});
    Simulation sim(s, choose_time_step(s).step_s, threads);
    sim.run_steps(600);
    return std::make_pair(sim.state(), sim.energies());
  };
  const auto [a, ea] = run(1);
  const auto [b, eb] = run(2);
  ASSERT_EQ(a.size(), b.size());
  using Member = std::vector<double> State::*;
  for (const Member member : {&State::x, &State::y, &State::z, &State::vx, &State::vy, &State::vz, &State::wx, &State::wy,
                              &State::wz, &State::fx, &State::fy, &State::fz}) {
    const auto& va = a.*member;
    const auto& vb = b.*member;
    EXPECT_EQ(0, std::memcmp(va.data(), vb.data(), va.size() * sizeof(double)));
  }
  EXPECT_EQ(ea.total(), eb.total());
  EXPECT_GT(ea.elastic_normal_j, 0.0) << "the ball must be in contact with the plate";
}

// The probe's incident state is the initial one when the contact starts within the first step
// (0.1 nm gap, 3.9 m/s, steps of ~0.2 us): it used to read [0, 0, 0].
TEST(Sim_Probes, IncidentStateWhenContactStartsInTheFirstStep) {
  const auto f = run_scenario_file("verification/chung_ooi_3_restitution.yaml", {"spheres.0.position_m=[0, 0, 0.0025000001]"});
  const auto& p = f.sim->probes()[0].summary;
  ASSERT_EQ(p.contacts, 1);
  EXPECT_LT(p.contact_start_s, f.ts.step_s) << "the contact must start within the first step";
  EXPECT_EQ(p.incident_velocity[2], -3.9);
  EXPECT_NEAR(p.rebound_velocity[2] / 3.9, 0.2, 0.005 * 0.2);
}
