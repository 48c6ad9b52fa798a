// Wall contacts (sim/src/wall/wall_contacts.cpp): a sphere on a triangle-mesh plate at a face, an
// edge and a vertex against the analytic plane's Hertz impact, and a moving wall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "test_util.hpp"

using namespace crushlab::sim;
using crushlab::test::e_star;
using crushlab::test::hertz;
using crushlab::test::run_scenario_file;
using crushlab::test::sphere_mass;

TEST(Sim_MeshPlate, FaceEdgeVertexMatchAnalyticPlane) {
  struct Spot { const char* name; double x, y; };
  const auto base = run_scenario_file("verification/mesh_plate.yaml");
  const auto& s = base.scenario;
  const double r = s.spheres[0].radius_m, v = -s.spheres[0].velocity_m_s.z();
  const auto th = hertz(e_star(s.materials[0], s.materials[1]), r, sphere_mass(s.materials[0], r), v);
  for (const Spot& sp : {Spot{"face", 0.008, 0.016}, Spot{"grid edge", 0.0125, 0.0}, Spot{"diagonal edge", 0.0125, 0.0125},
                         Spot{"vertex (8 triangles)", 0.0, 0.0}, Spot{"vertex (6 triangles)", 0.025, 0.025}}) {
    const auto f = run_scenario_file("verification/mesh_plate.yaml",
                                     {fmt::format("spheres.0.position_m=[{}, {}, 0.00501]", sp.x, sp.y)});
    const auto& p = f.sim->probes()[0].summary;
    crushlab::test::expect_hertz(p, th, 0.005, sp.name);
    EXPECT_EQ(p.max_contact_points, 1) << sp.name << ": double contact";
    EXPECT_NEAR(p.contact_duration_s, base.sim->probes()[0].summary.contact_duration_s, 1e-9) << sp.name;
    EXPECT_NEAR(p.max_normal_force_n, base.sim->probes()[0].summary.max_normal_force_n,
                1e-9 * p.max_normal_force_n) << sp.name;
  }
}

// A plane wall moving at v onto a free sphere at rest is, in the wall's frame, Hertz's impact at v:
// the contact lasts t_c (Johnson 1985, eq. 11.47) and the sphere leaves at (1 + e) v (e = 1 here).
TEST(Sim_MovingWall, PushesASphereAwayAtTwiceItsSpeedAfterTheHertzContactTime) {
  const std::string yaml = R"(schema: 1
materials:
  sphere: {young_modulus_pa: 4.8e10, poisson_ratio: 0.2, density_kg_m3: 2800}
  plane:  {young_modulus_pa: 4.8e16, poisson_ratio: 0.2, density_kg_m3: 7800}
pairs:
  - {materials: [sphere, plane], restitution: 1.0, static_friction: 0.0}
  - {materials: [sphere, sphere], restitution: 1.0, static_friction: 0.0}
gravity_m_s2: [0, 0, 0]
time: {duration_s: 1.0e-3, steps_per_contact: 200}
spheres:
  - {position_m: [0, 0, 0.10001], radius_m: 0.1, material: sphere}
walls:
  - {type: plane, name: piston, point_m: [0, 0, 0], normal: [0, 0, 1], material: plane, velocity_m_s: [0, 0, 0.2]}
)";
  const Scenario s = load_scenario_text(yaml, "moving_wall.yaml", ".");
  const TimeStepReport ts = choose_time_step(s);
  Simulation sim(s, ts.step_s, 1);
  const double v = 0.2, r = 0.1;
  const double es = crushlab::test::e_star(s.materials[0], s.materials[1]);
  const double m = crushlab::test::sphere_mass(s.materials[0], r);
  const auto theory = crushlab::test::hertz(es, r, m, v);
  double start = -1.0, end = -1.0, fmax = 0.0;
  while (sim.time_s() < s.time.duration_s) {
    sim.step();
    const double f = sim.wall_force_n(0).norm();
    fmax = std::max(fmax, f);
    if (f > 0.0 && start < 0.0) start = sim.time_s();
    if (f == 0.0 && start > 0.0 && end < 0.0) end = sim.time_s();
  }
  ASSERT_GT(end, 0.0);
  EXPECT_NEAR(end - start, theory.tc, 0.01 * theory.tc);
  EXPECT_NEAR(fmax, theory.fmax, 0.01 * theory.fmax);
  EXPECT_NEAR(sim.state().vz[0], 2.0 * v, 1e-3 * v);
  EXPECT_NEAR(sim.wall_offset_m(0).z(), v * sim.time_s(), 1e-12);
  // With damping (e = 0.5) the dashpot sees the velocity relative to the wall: the sphere leaves at 1.5 v.
  const Scenario d = load_scenario_text(yaml, "moving_wall.yaml", ".", {"pairs.0.restitution=0.5"});
  Simulation damped(d, choose_time_step(d).step_s, 1);
  while (damped.time_s() < d.time.duration_s) damped.step();
  EXPECT_NEAR(damped.state().vz[0], 1.5 * v, 0.01 * v);
}
