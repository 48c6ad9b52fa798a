// Rolling friction (sim/contact/rolling_friction_cdt.hpp: EDEM's constant directional torque, Ai et
// al. 2011 model A) against closed forms, through the engine.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "test_util.hpp"

using namespace crushlab::sim;
using crushlab::test::run_scenario_file;

TEST(Sim_RollingFrictionCDT, RollingSphereDeceleratesAtFiveSeventhsMuRG) {
  const auto f = run_scenario_file("verification/rolling_friction.yaml");
  const auto& s = f.scenario;
  const double mu_r = s.pairs[0].props.rolling_friction, g = 9.81;
  // Least-squares slope of v_x(t) over the rolling phase.
  double st = 0, sv = 0, stt = 0, stv = 0;
  int n = 0;
  for (const auto& smp : f.sim->probes()[0].samples) {
    if (smp.t_s < 0.1 || smp.t_s > 0.95) continue;
    st += smp.t_s; sv += smp.v[0]; stt += smp.t_s * smp.t_s; stv += smp.t_s * smp.v[0]; ++n;
  }
  ASSERT_GT(n, 100);
  const double slope = (n * stv - st * sv) / (n * stt - st * st);
  const double theory = -5.0 / 7.0 * mu_r * g;  // a = -mu_r g / (1 + I/(m R^2))
  std::printf("[rolling] deceleration %.6f m/s^2 (theory %.6f, %+.2e)\n", slope, theory, slope / theory - 1);
  EXPECT_NEAR(slope, theory, 0.02 * std::abs(theory));
  EXPECT_EQ(f.sim->probes()[0].summary.contacts, 1) << "the sphere must stay on the plane";
}

TEST(Sim_RollingFrictionCDT, StopsTheSpinWithoutReversingIt) {
  // A sphere spinning about the vertical on the floor: only rolling friction (no tangential slip
  // resistance about the normal in this model) slows it; it must come to rest, never spin back.
  const auto f = run_scenario_file("verification/rolling_friction.yaml",
                                   {"spheres.0.velocity_m_s=[0, 0, 0]", "spheres.0.angular_velocity_rad_s=[0, 0, 3]",
                                    "time.duration_s=0.5"});
  const auto& samples = f.sim->probes()[0].samples;
  ASSERT_GT(samples.size(), 100u);
  const double mu_r = f.scenario.pairs[0].props.rolling_friction, r = f.scenario.spheres[0].radius_m;
  // Spin decays at mu_r F_n R / I = mu_r m g R / (2/5 m R^2) = 2.5 mu_r g / R until it stops.
  const double decay = 2.5 * mu_r * 9.81 / r, t_stop = 3.0 / decay;
  double prev = 3.0;
  for (const auto& s : samples) {
    EXPECT_GE(s.w[2], -1e-12) << "spin reversed at t = " << s.t_s;
    EXPECT_LE(s.w[2], prev + 1e-9) << "spin grew at t = " << s.t_s;
    prev = s.w[2];
    if (s.t_s < 0.8 * t_stop) {
      EXPECT_NEAR(s.w[2], 3.0 - decay * s.t_s, 0.02 * 3.0) << s.t_s;
    }
  }
  EXPECT_EQ(samples.back().w[2], 0.0) << "at rest after t_stop = " << t_stop << " s";
  std::printf("[rolling spin] decays at %.3f rad/s^2 (theory %.3f), stops at %.3f s, ends at %.3g rad/s\n",
              (3.0 - samples[samples.size() / 10].w[2]) / samples[samples.size() / 10].t_s, decay, t_stop, samples.back().w[2]);
}
