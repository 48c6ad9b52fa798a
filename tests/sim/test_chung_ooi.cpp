// Chung & Ooi 2011 (Granular Matter 13:643-656): the eight benchmark tests of DEM contact models, as
// the scenarios assets/verification/chung_ooi_N_*.yaml, run at the automatic step unless a test says
// otherwise. Gross sliding is checked against rigid-body Coulomb theory (0.5 %; test 5's spin 1 % for
// steel, the lever arm R - d); where the contact sticks there is no closed form here, and the result
// is shown converged with the step (200 against 800 steps per contact, below 1 %). Every run also
// checks that friction never drove the slip on: the running sum of F_t . u_t dt over the contact
// stays at or below zero. Each line printed is "measured (theory, relative error)".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <numbers>
#include <string>
#include <vector>

#include "test_util.hpp"

using namespace crushlab::sim;
using crushlab::test::run_scenario_file;
using crushlab::test::e_star;
using crushlab::test::hertz;
using crushlab::test::HertzTheory;
using crushlab::test::sphere_mass;

namespace {

constexpr double kPi = std::numbers::pi;

double rel(double measured, double theory) { return measured / theory - 1.0; }

std::string spc(double steps) { return fmt::format("time.steps_per_contact={}", steps); }
std::string vec_set(const std::string& key, double x, double y, double z) {
  return fmt::format("{}=[{:.17g}, {:.17g}, {:.17g}]", key, x, y, z);
}

// Friction never drives the slip: the running work of the tangential force on the slip stays <= 0
// (a relative tolerance of the incident kinetic energy for round-off).
void expect_dissipative(const ProbeSummary& p, double kinetic_j, const std::string& what) {
  EXPECT_LE(p.max_friction_work_j, 1e-12 * kinetic_j) << what << ": friction did positive work on the slip";
  EXPECT_LE(p.friction_work_j, 1e-12 * kinetic_j) << what;
}

double kinetic(const Scenario& s) {
  double e = 0.0;
  for (const auto& sp : s.spheres) {
    const double m = sphere_mass(s.materials[sp.material], sp.radius_m);
    e += 0.5 * m * sp.velocity_m_s.squaredNorm() + 0.2 * m * sp.radius_m * sp.radius_m * sp.angular_velocity_rad_s.squaredNorm();
  }
  return e;
}

void expect_hertz(const ProbeSummary& p, const HertzTheory& th, const std::string& what) {
  std::printf("[chung-ooi %s] t_c %.6e s (%.6e, %+.1e)  d_max %.6e m (%.6e, %+.1e)  F_max %.6e N (%.6e, %+.1e)\n", what.c_str(),
              p.contact_duration_s, th.tc, rel(p.contact_duration_s, th.tc), p.max_overlap_m, th.dmax, rel(p.max_overlap_m, th.dmax),
              p.max_normal_force_n, th.fmax, rel(p.max_normal_force_n, th.fmax));
  EXPECT_EQ(p.contacts, 1) << what;
  EXPECT_NEAR(p.contact_duration_s, th.tc, 0.005 * th.tc) << what;
  EXPECT_NEAR(p.max_overlap_m, th.dmax, 0.005 * th.dmax) << what;
  EXPECT_NEAR(p.max_normal_force_n, th.fmax, 0.005 * th.fmax) << what;
}

}  // namespace

// Test 1: elastic normal impact of two identical spheres (glass, limestone).
TEST(Sim_ChungOoi, Test1_TwoIdenticalSpheresElastic) {
  for (const std::string mat : {"glass", "limestone"}) {
    const auto f = run_scenario_file("verification/chung_ooi_1_two_spheres.yaml",
                                     {"spheres.0.material=" + mat, "spheres.1.material=" + mat});
    const auto& s = f.scenario;
    const Material& m = s.materials[s.spheres[0].material];
    const double r = s.spheres[0].radius_m, v = s.spheres[0].velocity_m_s.x() - s.spheres[1].velocity_m_s.x();
    const auto& p = f.sim->probes()[0].summary;
    expect_hertz(p, hertz(e_star(m, m), r / 2, sphere_mass(m, r) / 2, v), "1 " + mat);
    EXPECT_NEAR(p.rebound_velocity[0], -s.spheres[0].velocity_m_s.x(), 1e-4 * v) << mat;
  }
}

// Test 2: elastic normal impact of a sphere with a rigid plane (aluminium and magnesium alloys).
TEST(Sim_ChungOoi, Test2_SphereOnRigidPlaneElastic) {
  for (const std::string mat : {"aluminium_alloy", "magnesium_alloy"}) {
    const auto f = run_scenario_file("verification/chung_ooi_2_sphere_plane.yaml", {"spheres.0.material=" + mat});
    const auto& s = f.scenario;
    const double r = s.spheres[0].radius_m, v = -s.spheres[0].velocity_m_s.z();
    const Material& m = s.materials[s.spheres[0].material];
    const auto& p = f.sim->probes()[0].summary;
    expect_hertz(p, hertz(e_star(m, s.materials[s.walls[0].material]), r, sphere_mass(m, r), v), "2 " + mat);
    EXPECT_NEAR(p.rebound_velocity[2], v, 1e-4 * v) << mat;
  }
}

// Test 3: normal impact at restitution 0.2 ... 1.0 (aluminium oxide, cast iron), at the automatic step.
TEST(Sim_ChungOoi, Test3_RestitutionAtTheAutomaticStep) {
  for (const std::string mat : {"aluminium_oxide", "cast_iron"}) {
    for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
      const int pair = mat == "aluminium_oxide" ? 0 : 1;
      const auto f = run_scenario_file("verification/chung_ooi_3_restitution.yaml",
                                       {"spheres.0.material=" + mat, fmt::format("pairs.{}.restitution={}", pair, e)});
      const auto& p = f.sim->probes()[0].summary;
      ASSERT_TRUE(p.rebounded) << mat << " " << e;
      const double measured = p.rebound_velocity[2] / -p.incident_velocity[2];
      std::printf("[chung-ooi 3 %s] e %.2f: measured %.5f (%+.1e), %.0f steps per contact\n", mat.c_str(), e, measured, rel(measured, e),
                  p.contact_duration_s / f.ts.step_s);
      EXPECT_NEAR(measured, e, 0.005 * e) << mat;
      EXPECT_DOUBLE_EQ(p.incident_velocity[2], -3.9) << "the probe must see the initial state";
    }
  }
}

namespace {
struct ObliqueRebound {
  double et, omega;
  ProbeSummary p;
};
ObliqueRebound oblique4(const std::string& mat, double theta_deg, double steps_per_contact) {
  const double th = theta_deg * kPi / 180.0, v = 3.9;
  const auto f = run_scenario_file("verification/chung_ooi_4_oblique.yaml",
                                   {"spheres.0.material=" + mat, vec_set("spheres.0.velocity_m_s", v * std::sin(th), 0, -v * std::cos(th)),
                                    spc(steps_per_contact)});
  const auto& p = f.sim->probes()[0].summary;
  EXPECT_TRUE(p.rebounded);
  expect_dissipative(p, kinetic(f.scenario), fmt::format("test 4 {} {} deg", mat, theta_deg));
  return {p.rebound_velocity[0] / (v * std::sin(th)), p.rebound_angular_velocity[1], p};
}
}  // namespace

// Test 4: oblique impact at constant speed and incident angles 5..85 degrees.
TEST(Sim_ChungOoi, Test4_ObliqueImpactConstantSpeed) {
  const double mu = 0.092, e = 0.98, r = 0.0025, v = 3.9;
  for (const std::string mat : {"aluminium_oxide", "aluminium_alloy"}) {
    for (double theta = 5.0; theta <= 85.0; theta += 5.0) {
      const double th = theta * kPi / 180.0;
      const ObliqueRebound o = oblique4(mat, theta, 50);
      const bool sliding = std::tan(th) > 3.5 * mu * (1 + e) * 1.05;  // clear of the transition
      if (sliding) {
        const double et = 1.0 - mu * (1.0 + e) / std::tan(th), om = 2.5 * mu * (1.0 + e) * v * std::cos(th) / r;
        std::printf("[chung-ooi 4 %s] theta %4.1f  e_t %.5f (%.5f, %+.1e)  omega' %.3f rad/s (%.3f, %+.1e)\n", mat.c_str(), theta, o.et,
                    et, rel(o.et, et), o.omega, om, rel(o.omega, om));
        EXPECT_NEAR(o.et, et, 0.005 * std::abs(et)) << theta;
        EXPECT_NEAR(o.omega, om, 0.005 * om) << theta;
      } else {
        const ObliqueRebound a = oblique4(mat, theta, 200), b = oblique4(mat, theta, 800);
        std::printf("[chung-ooi 4 %s] theta %4.1f  sticking: e_t %.5f / %.5f / %.5f, omega' %.3f / %.3f / %.3f rad/s at 50 / 200 / 800 "
                    "steps per contact (200 -> 800: %+.1e)\n", mat.c_str(), theta, o.et, a.et, b.et, o.omega, a.omega, b.omega,
                    rel(a.omega, b.omega));
        EXPECT_NEAR(a.omega, b.omega, 0.01 * std::abs(b.omega)) << theta;
        EXPECT_NEAR(a.et, b.et, 0.01 * std::abs(b.et)) << theta;
      }
    }
  }
}

namespace {
struct Tangential5 {
  double psi2, spin, et;
  double arm_ratio;  // the model's mean lever arm over the friction impulse, (R - d_bar)/R
  ProbeSummary p;
};
// Normalised rebound angle psi_2 = v_st'/(mu v_n') and spin R omega'/(mu v_n) of test 5.
Tangential5 tangential5(const std::string& mat, double psi1, double steps_per_contact) {
  const double mu = 0.3, vn = 5.0;
  const auto f = run_scenario_file("verification/chung_ooi_5_tangential.yaml",
                                   {"spheres.0.material=" + mat, vec_set("spheres.0.velocity_m_s", psi1 * mu * vn, 0, -vn),
                                    spc(steps_per_contact)});
  const auto& p = f.sim->probes()[0].summary;
  const double r = f.scenario.spheres[0].radius_m;
  EXPECT_TRUE(p.rebounded);
  expect_dissipative(p, kinetic(f.scenario), fmt::format("test 5 {} psi_1 {}", mat, psi1));
  double fd = 0.0, ft = 0.0;  // the overlap weighted by the tangential force, over the contact
  for (const auto& smp : f.sim->probes()[0].samples) {
    fd += smp.tangential_force_n * smp.overlap_m;
    ft += smp.tangential_force_n;
  }
  // The contact point's velocity after: v + w x (-R z); its x component is v_x - R w_y.
  const double vst = p.rebound_velocity[0] - r * p.rebound_angular_velocity[1];
  return {vst / (mu * p.rebound_velocity[2]), r * p.rebound_angular_velocity[1] / (mu * vn), p.rebound_velocity[0] / (psi1 * mu * vn),
          ft > 0.0 ? 1.0 - fd / ft / r : 1.0, p};
}
}  // namespace

// Test 5: oblique impact at constant normal velocity and tangential velocities (steel, polyethylene).
// Rigid-body theory puts the friction force at the distance R from the centre; the model puts it at
// the contact point, R - d (d_max/R = 0.65 % for steel, 2.7 % for polyethylene). The spin is checked
// against the rigid-body value within 1 % for steel, and for both against the rigid-body value with
// the model's mean lever arm (the overlap weighted by the friction force over the contact).
TEST(Sim_ChungOoi, Test5_ObliqueImpactConstantNormalVelocity) {
  const double e = 1.0, mu = 0.3;
  for (const std::string mat : {"steel", "polyethylene"}) {
    for (double psi1 : {0.5, 1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 14.0, 20.0}) {
      const Tangential5 t = tangential5(mat, psi1, 50);
      if (psi1 > 3.5 * (1 + e) * 1.15) {
        const double psi2 = (psi1 - 3.5 * (1 + e)) / e, spin = 2.5 * (1 + e), et = 1.0 - mu * (1 + e) * 5.0 / (psi1 * mu * 5.0);
        const double spin_arm = spin * t.arm_ratio, psi2_arm = (psi1 - (1 + e) - spin_arm) / e;
        std::printf("[chung-ooi 5 %s] psi_1 %5.1f  e_t %.5f (%.5f, %+.1e)  psi_2 %.4f (%.4f, %+.1e; lever arm R - d: %.4f, %+.1e)  "
                    "R omega'/(mu v_n) %.4f (%.4f, %+.1e; lever arm: %.4f, %+.1e)\n",
                    mat.c_str(), psi1, t.et, et, rel(t.et, et), t.psi2, psi2, rel(t.psi2, psi2), psi2_arm, rel(t.psi2, psi2_arm), t.spin,
                    spin, rel(t.spin, spin), spin_arm, rel(t.spin, spin_arm));
        EXPECT_NEAR(t.et, et, 0.005 * std::abs(et)) << psi1;
        EXPECT_NEAR(t.spin, spin_arm, 0.005 * spin_arm) << psi1;
        EXPECT_NEAR(t.psi2, psi2_arm, 0.005 * std::abs(psi2_arm)) << psi1;
        if (mat == "steel") {
          EXPECT_NEAR(t.spin, spin, 0.01 * spin) << psi1;
        }
      } else {
        const Tangential5 a = tangential5(mat, psi1, 200), b = tangential5(mat, psi1, 800);
        std::printf("[chung-ooi 5 %s] psi_1 %5.1f  sticking: psi_2 %.4f / %.4f / %.4f, spin %.4f / %.4f / %.4f at 50 / 200 / 800 steps "
                    "per contact\n", mat.c_str(), psi1, t.psi2, a.psi2, b.psi2, t.spin, a.spin, b.spin);
        EXPECT_NEAR(a.psi2, b.psi2, 0.01 * std::abs(b.psi2) + 1e-3) << psi1;
        EXPECT_NEAR(a.spin, b.spin, 0.01 * std::abs(b.spin)) << psi1;
      }
    }
  }
}

namespace {
struct Spin6 {
  double beta, vt;
  ProbeSummary p;
};
// beta = -v_c'/v_c of a sphere dropped with spin omega_0 about y (contact point velocity -R omega_0 along x).
Spin6 spin6(const std::string& mat, double omega0, double steps_per_contact) {
  const auto f = run_scenario_file("verification/chung_ooi_6_spin_plane.yaml",
                                   {"spheres.0.material=" + mat, vec_set("spheres.0.angular_velocity_rad_s", 0, omega0, 0),
                                    spc(steps_per_contact)});
  const auto& p = f.sim->probes()[0].summary;
  const double r = f.scenario.spheres[0].radius_m;
  EXPECT_TRUE(p.rebounded);
  expect_dissipative(p, kinetic(f.scenario), fmt::format("test 6 {} omega_0 {}", mat, omega0));
  const double vc_after = p.rebound_velocity[0] - r * p.rebound_angular_velocity[1];
  return {vc_after / (r * omega0), p.rebound_velocity[0], p};
}
}  // namespace

// Test 6: a spinning sphere dropped on a rigid plane (aluminium alloy, nylon).
TEST(Sim_ChungOoi, Test6_SpinningSphereOnRigidPlane) {
  const double mu = 0.4, e = 0.5, vn = 0.2, r = 0.1;
  for (const std::string mat : {"aluminium_alloy", "nylon"}) {
    for (double omega0 : {0.35, 0.7, 1.4, 2.8, 4.2, 7.46, 12.0, 22.86}) {
      const Spin6 s = spin6(mat, omega0, 50);
      const double x = r * omega0 / vn;
      if (r * omega0 > 3.5 * mu * (1 + e) * vn * 1.5) {
        const double beta = 3.5 * mu * (1 + e) * vn / (r * omega0) - 1.0, vt = mu * (1 + e) * vn;
        std::printf("[chung-ooi 6 %s] X %6.3f  beta %.5f (%.5f, %+.1e)  v_t' %.5f m/s (%.5f, %+.1e)\n", mat.c_str(), x, s.beta, beta,
                    rel(s.beta, beta), s.vt, vt, rel(s.vt, vt));
        EXPECT_NEAR(s.beta, beta, 0.005 * std::abs(beta)) << omega0;
        EXPECT_NEAR(s.vt, vt, 0.005 * vt) << omega0;
      } else {
        const Spin6 a = spin6(mat, omega0, 200), b = spin6(mat, omega0, 800);
        std::printf("[chung-ooi 6 %s] X %6.3f  sticking: beta %.5f / %.5f / %.5f at 50 / 200 / 800 steps per contact (200 -> 800: %+.1e)\n",
                    mat.c_str(), x, s.beta, a.beta, b.beta, a.beta - b.beta);
        // beta crosses zero in this range: compared against the contact point's incident velocity.
        EXPECT_NEAR(a.beta, b.beta, 0.01) << omega0;
      }
    }
  }
}

// Test 7: two identical spheres with spins (aluminium alloy, copper).
TEST(Sim_ChungOoi, Test7_TwoSpinningSpheres) {
  const double mu = 0.4, e = 0.5, vn = 0.2, r = 0.1;
  for (const std::string mat : {"aluminium_alloy", "copper"}) {
    for (double omega : {0.5, 2.0, 10.0, 22.0}) {
      // Opposite spins: the contact points move together, nothing slips.
      const auto f = run_scenario_file("verification/chung_ooi_7_two_spheres_spin.yaml",
                                       {"spheres.0.material=" + mat, "spheres.1.material=" + mat,
                                        vec_set("spheres.0.angular_velocity_rad_s", 0, 0, omega),
                                        vec_set("spheres.1.angular_velocity_rad_s", 0, 0, -omega)});
      const auto& p = f.sim->probes()[0].summary;
      std::printf("[chung-ooi 7 %s] opposite spins %.1f rad/s: omega' %.9f rad/s, v_t' %.2e m/s\n", mat.c_str(), omega,
                  p.rebound_angular_velocity[2], p.rebound_velocity[1]);
      EXPECT_NEAR(p.rebound_angular_velocity[2], omega, 1e-9 * omega) << mat;
      EXPECT_NEAR(p.rebound_velocity[1], 0.0, 1e-12) << mat;
      expect_dissipative(p, kinetic(f.scenario), "test 7 opposite");
    }
    for (double omega : {7.0, 12.0, 22.0}) {  // equal spins: gross sliding for R omega > 3.5 mu (1 + e) v_n
      const auto f = run_scenario_file("verification/chung_ooi_7_two_spheres_spin.yaml",
                                       {"spheres.0.material=" + mat, "spheres.1.material=" + mat,
                                        vec_set("spheres.0.angular_velocity_rad_s", 0, 0, omega),
                                        vec_set("spheres.1.angular_velocity_rad_s", 0, 0, omega)});
      const auto& p = f.sim->probes()[0].summary;
      const double vt = mu * (1 + e) * vn, om = omega - 2.5 * mu * (1 + e) * vn / r;
      // Sphere 0's contact point (+x) moves along +y: friction pushes it along -y.
      std::printf("[chung-ooi 7 %s] equal spins %.1f rad/s: v_t' %.5f m/s (%.5f, %+.1e)  omega' %.4f rad/s (%.4f, %+.1e)\n", mat.c_str(),
                  omega, -p.rebound_velocity[1], vt, rel(-p.rebound_velocity[1], vt), p.rebound_angular_velocity[2], om,
                  rel(p.rebound_angular_velocity[2], om));
      EXPECT_NEAR(-p.rebound_velocity[1], vt, 0.005 * vt) << omega;
      EXPECT_NEAR(p.rebound_angular_velocity[2], om, 0.005 * om) << omega;
      expect_dissipative(p, kinetic(f.scenario), "test 7 equal");
    }
  }
}

namespace {
struct Spin8 {
  double beta, beta_theory, sliding_bound, vc0, x;  // vc0 = R omega_0, x = R omega_0 / v_n
  ProbeSummary p;
};
Spin8 spin8(const std::string& mat, double omega0, double steps_per_contact) {
  const std::string big = mat + "_5r";
  const auto f = run_scenario_file("verification/chung_ooi_8_unequal_spheres.yaml",
                                   {"spheres.0.material=" + mat, "spheres.1.material=" + big,
                                    vec_set("spheres.0.angular_velocity_rad_s", 0, 0, omega0), spc(steps_per_contact)});
  const auto& s = f.scenario;
  const auto& p = f.sim->probes()[0].summary;
  const auto& st = f.sim->state();
  EXPECT_TRUE(p.rebounded);
  expect_dissipative(p, kinetic(s), fmt::format("test 8 {} omega_0 {}", mat, omega0));
  const double r1 = s.spheres[0].radius_m, r2 = s.spheres[1].radius_m, vn = s.spheres[0].velocity_m_s.x();
  const double m1 = sphere_mass(s.materials[s.spheres[0].material], r1), m2 = sphere_mass(s.materials[s.spheres[1].material], r2);
  const PairProperties& pp = *s.pair(s.spheres[0].material, s.spheres[1].material);
  const double i1 = 0.4 * m1 * r1 * r1, i2 = 0.4 * m2 * r2 * r2, e = pp.restitution, mu = pp.static_friction;
  // Contact points: sphere 0's at +x (velocity R1 w1 along +y), sphere 1's at -x (-R2 w2 along y).
  int big_slot = 0;
  for (size_t i = 0; i < st.size(); ++i)
    if (st.id[i] == 1) big_slot = static_cast<int>(i);
  const double vc0 = r1 * omega0;
  const double vc1 = p.rebound_velocity[1] + r1 * p.rebound_angular_velocity[2] -
                     (st.vy[big_slot] - r2 * st.wz[big_slot]);
  const double jn = m1 * m2 / (m1 + m2) * (1 + e) * vn;
  const double k = 1 / m1 + 1 / m2 + r1 * r1 / i1 + r2 * r2 / i2;
  return {-vc1 / vc0, mu * jn * k / vc0 - 1.0, mu * jn * k, vc0, vc0 / vn, p};
}
}  // namespace

// Test 8: a spinning sphere onto a sphere of 5R, 1000 times denser (aluminium alloy, nylon).
TEST(Sim_ChungOoi, Test8_SpinningSphereOnLargerSphere) {
  for (const std::string mat : {"aluminium_alloy", "nylon"}) {
    for (double omega0 : {0.7, 1.4, 2.8, 7.46, 12.0, 22.86}) {
      const Spin8 s = spin8(mat, omega0, 50);
      if (s.vc0 > 1.5 * s.sliding_bound) {  // the slip, R omega_0, well above what friction can stop
        std::printf("[chung-ooi 8 %s] X %6.3f  beta %.5f (%.5f, %+.1e)\n", mat.c_str(), s.x, s.beta, s.beta_theory,
                    rel(s.beta, s.beta_theory));
        EXPECT_NEAR(s.beta, s.beta_theory, 0.005 * std::abs(s.beta_theory)) << omega0;
      } else {
        const Spin8 a = spin8(mat, omega0, 200), b = spin8(mat, omega0, 800);
        std::printf("[chung-ooi 8 %s] X %6.3f  sticking: beta %.5f / %.5f / %.5f at 50 / 200 / 800 steps per contact\n", mat.c_str(),
                    s.x, s.beta, a.beta, b.beta);
        EXPECT_NEAR(a.beta, b.beta, 0.01) << omega0;
      }
    }
  }
}
