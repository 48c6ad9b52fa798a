#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../test_assets.hpp"
#include "crushlab/sim.hpp"

namespace crushlab::test {

using test_assets::asset;  // ../test_assets.hpp

// Closed forms the verification tests share: E*, a sphere's mass, and Hertz's impact (t_c, d_max, F_max).
inline double e_star(const sim::Material& a, const sim::Material& b) {
  return 1.0 / ((1 - a.poisson_ratio * a.poisson_ratio) / a.young_modulus_pa + (1 - b.poisson_ratio * b.poisson_ratio) / b.young_modulus_pa);
}
inline double sphere_mass(const sim::Material& m, double r) { return m.density_kg_m3 * 4.0 / 3.0 * 3.14159265358979323846 * r * r * r; }
struct HertzTheory {
  double tc, dmax, fmax;
};
inline HertzTheory hertz(double es, double r_eff, double m_eff, double v) {
  const double dmax = sim::hertz_max_overlap(es, r_eff, m_eff, v);
  return {sim::hertz_contact_time(es, r_eff, m_eff, v), dmax, 4.0 / 3.0 * es * std::sqrt(r_eff) * std::pow(dmax, 1.5)};
}

// The probe summary of one impact against Hertz theory, within tol (relative), printed for quoting.
inline void expect_hertz(const sim::ProbeSummary& p, const HertzTheory& th, double tol, const char* what) {
  std::printf("[%s] t_c %.7e s (theory %.7e, %+.2e)  d_max %.7e m (%.7e, %+.2e)  F_max %.7e N (%.7e, %+.2e)\n", what,
              p.contact_duration_s, th.tc, p.contact_duration_s / th.tc - 1, p.max_overlap_m, th.dmax,
              p.max_overlap_m / th.dmax - 1, p.max_normal_force_n, th.fmax, p.max_normal_force_n / th.fmax - 1);
  EXPECT_EQ(p.contacts, 1);
  EXPECT_NEAR(p.contact_duration_s, th.tc, tol * th.tc) << what;
  EXPECT_NEAR(p.max_overlap_m, th.dmax, tol * th.dmax) << what;
  EXPECT_NEAR(p.max_normal_force_n, th.fmax, tol * th.fmax) << what;
}



// Runs a scenario to its duration in-process and returns the simulation.
struct Finished {
  sim::Scenario scenario;
  sim::TimeStepReport ts;
  std::unique_ptr<sim::Simulation> sim;
};

inline Finished run_scenario_file(const std::string& rel, const std::vector<std::string>& overrides = {},
                                  int threads = 1) {
  Finished f;
  f.scenario = sim::load_scenario(asset(rel), overrides);
  f.ts = sim::choose_time_step(f.scenario);
  f.sim = std::make_unique<sim::Simulation>(f.scenario, f.ts.step_s, threads);
  const long steps = static_cast<long>(std::ceil(f.scenario.time.duration_s / f.ts.step_s - 1e-9));
  f.sim->run_steps(steps);
  return f;
}

}  // namespace crushlab::test
