// HertzMindlin kernel against closed forms (EDEM theory guide formulas).
#include <gtest/gtest.h>

#include <cstdio>
#include <stdexcept>
#include <cmath>
#include <numbers>

#include "crushlab/sim/contact/hertz_mindlin.hpp"

using namespace crushlab::sim;

namespace {
ContactKinematics kin(double r_eff, double m_eff, double d, const double n[3], const double u[3], double dt) {
  ContactKinematics k;
  k.r_eff_m = r_eff;
  k.m_eff_kg = m_eff;
  k.overlap_m = d;
  k.dt_s = dt;
  for (int a = 0; a < 3; ++a) {
    k.n[a] = n[a];
    k.u_step[a] = k.u_end[a] = u[a];
  }
  return k;
}

Material mat(double e, double nu) {
  Material m;
  m.young_modulus_pa = e;
  m.poisson_ratio = nu;
  m.density_kg_m3 = 1000;
  complete_elastic_constants(m);
  return m;
}
}  // namespace

TEST(Sim_HertzMindlin, EffectiveModuli) {
  const Material a = mat(1e9, 0.25), b = mat(2e11, 0.3);
  const auto c = HertzMindlin::coefficients(a, b, {0.5, 0.3, 0.1});
  // Reference values worked out by hand (Johnson 1985, eqs. 4.22 and 7.32; G = E / 2(1 + nu)):
  // E* = 1 / ((1 - 0.25^2) / 1e9 + (1 - 0.3^2) / 2e11), G* = 1 / ((2 - 0.25) / 4e8 + (2 - 0.3) / 7.6923e10).
  EXPECT_NEAR(c.e_star_pa, 1.0615147815933e9, 1e-9 * 1.0615147815933e9);
  EXPECT_NEAR(c.g_star_pa, 2.2742261945373e8, 1e-9 * 2.2742261945373e8);
  // The damping for e = 0.5 against Thornton, Cummins & Cleary 2013's published polynomial fit of the
  // clipped Hertz oscillator (the one ClippedDampingMatchesThornton2013 uses: gamma = c/2 = 0.23302 at
  // e = 0.5), not against the solver coefficients() calls.
  const double h[10] = {-6.918798, -16.41105, 146.8049, -796.4559, 2928.711, -7206.864, 11494.29, -11342.18, 6276.757, -1489.915};
  double alpha = 0.0;
  for (int k = 9; k >= 0; --k) alpha = 0.5 * (h[k] + alpha);
  const double gamma = std::sqrt(1.0 / (1.0 - 1.5 * 1.5 * std::exp(alpha)) - 1.0);
  EXPECT_NEAR(c.damping / 2.0, gamma, 0.005 * gamma);
  EXPECT_DOUBLE_EQ(HertzMindlin::coefficients(a, b, {1.0, 0.3, 0.1}).damping, 0.0);
}

// Thornton, Cummins & Cleary 2013 (Powder Technol. 233:30-46): their polynomial fit of the damping ratio
// gamma (damping force 2 gamma sqrt(m* S_n) v_n, so gamma = c/2) that gives restitution e for a Hertz
// contact without attraction: gamma = sqrt(1/(1 - (1 + e)^2 exp(alpha)) - 1), alpha a polynomial in e.
// Their fit is meant for the whole range; it is checked here where it is most accurate (e <= 0.9).
TEST(Sim_HertzMindlin, ClippedDampingMatchesThornton2013) {
  const double h[10] = {-6.918798, -16.41105, 146.8049, -796.4559, 2928.711, -7206.864, 11494.29, -11342.18, 6276.757, -1489.915};
  for (double e : {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9}) {
    double alpha = 0.0;
    for (int k = 9; k >= 0; --k) alpha = e * (h[k] + alpha);
    const double gamma = std::sqrt(1.0 / (1.0 - (1.0 + e) * (1.0 + e) * std::exp(alpha)) - 1.0);
    const double c = clipped_damping_coefficient(e);
    std::printf("[clipped damping] e %.1f  c/2 %.5f  Thornton 2013 %.5f (%+.2e)  Tsuji (unclipped) %.5f\n", e, c / 2, gamma,
                c / 2 / gamma - 1, -std::sqrt(5.0 / 6.0) * std::log(e) / std::sqrt(std::log(e) * std::log(e) + std::numbers::pi * std::numbers::pi));
    EXPECT_NEAR(c / 2, gamma, 0.005 * gamma) << e;
    EXPECT_NEAR(clipped_hertz_restitution(c), e, 1e-5) << e;  // the inverse
  }
  EXPECT_THROW(clipped_damping_coefficient(0.0), std::invalid_argument);
  EXPECT_THROW(clipped_damping_coefficient(1.5), std::invalid_argument);
}

TEST(Sim_HertzMindlin, NoAttractionWhileSeparating) {
  const auto c = HertzMindlin::coefficients(mat(1e9, 0.25), mat(1e9, 0.25), {0.2, 0.0, 0.0});
  const double n[3] = {0, 0, 1}, away[3] = {0, 0, -10.0};  // separating fast: the dashpot alone would pull
  double xi[3] = {0, 0, 0};
  HertzMindlinResult r;
  HertzMindlin::evaluate(c, kin(1e-3, 1e-6, 1e-9, n, away, 1e-8), xi, r);
  EXPECT_EQ(r.fn, 0.0);
  const double closing[3] = {0, 0, 10.0};
  HertzMindlin::evaluate(c, kin(1e-3, 1e-6, 1e-9, n, closing, 1e-8), xi, r);
  EXPECT_GT(r.fn, 4.0 / 3.0 * c.e_star_pa * std::sqrt(1e-3) * std::pow(1e-9, 1.5));  // the dashpot adds while closing
}

TEST(Sim_HertzMindlin, StaticNormalForceAndEnergy) {
  const auto c = HertzMindlin::coefficients(mat(1e9, 0.25), mat(1e9, 0.25), {1.0, 0.0, 0.0});
  const double n[3] = {0, 0, 1}, u[3] = {0, 0, 0};
  double xi[3] = {0, 0, 0};
  HertzMindlinResult r;
  const double R = 1e-3, d = 1e-6;
  HertzMindlin::evaluate(c, kin(R, 1e-6, d, n, u, 1e-8), xi, r);
  EXPECT_NEAR(r.fn, 4.0 / 3.0 * c.e_star_pa * std::sqrt(R) * std::pow(d, 1.5), 1e-12 * r.fn);
  EXPECT_NEAR(r.energy_n, 8.0 / 15.0 * c.e_star_pa * std::sqrt(R) * std::pow(d, 2.5), 1e-12 * r.energy_n);
}

TEST(Sim_HertzMindlin, TangentialSpringThenCoulombLimit) {
  const auto c = HertzMindlin::coefficients(mat(1e9, 0.25), mat(1e9, 0.25), {1.0, 0.5, 0.0});
  const double n[3] = {0, 0, 1};
  const double R = 1e-3, d = 1e-6, dt = 1e-8;
  const double st = 8.0 * c.g_star_pa * std::sqrt(R * d);
  double xi[3] = {0, 0, 0};
  HertzMindlinResult r;
  const double u[3] = {1e-3, 0, 0};  // slow tangential motion: elastic (sticking) regime
  HertzMindlin::evaluate(c, kin(R, 1e-6, d, n, u, dt), xi, r);
  EXPECT_FALSE(r.sliding);
  EXPECT_NEAR(r.ft[0], -st * 1e-3 * dt, 1e-12);  // F_t = -S_t xi (no damping at e = 1)
  double xi2[3] = {1e6, 0, 0};                   // a spring force far above mu F_n: sliding, |F_t| = mu F_n
  HertzMindlin::evaluate(c, kin(R, 1e-6, d, n, u, dt), xi2, r);
  EXPECT_TRUE(r.sliding);
  EXPECT_NEAR(std::hypot(r.ft[0], r.ft[1]), 0.5 * r.fn, 1e-12 * r.fn);
  EXPECT_NEAR(xi2[0], r.ft[0], 1e-9 * r.fn);  // no dashpot (e = 1): the spring carries the limited force
}

// With a dashpot, at the start of a contact (S_t -> 0) the dashpot alone exceeds mu F_n. The slider
// slips; the spring force then grows between its old value and F_t, against the slip, and never
// turns along it (LAMMPS's reset F_s = F_t + eta_t v_t would point it the other way).
TEST(Sim_HertzMindlin, SlidingSpringFollowsItsDisplacement) {
  const auto c = HertzMindlin::coefficients(mat(7e10, 0.33), mat(1e15, 0.33), {0.5, 0.4, 0.0});
  const double n[3] = {0, 0, 1}, u[3] = {0.5, 0, 0.2};  // slipping along +x while closing
  const double dt = 1e-6;
  double xi[3] = {0, 0, 0};
  HertzMindlinResult r;
  for (int step = 1; step <= 40; ++step) {
    const double d = 1e-8 * step;
    HertzMindlin::evaluate(c, kin(0.1, 11.3, d, n, u, dt), xi, r);
    ASSERT_TRUE(r.sliding) << step;
    EXPECT_NEAR(std::hypot(r.ft[0], r.ft[1]), c.mu_s * r.fn, 1e-9 * r.fn) << step;
    EXPECT_LT(r.ft[0], 0.0) << step;  // against the slip
    EXPECT_LE(xi[0], 0.0) << step;      // the spring's force is against the slip too ...
    EXPECT_GE(xi[0], r.ft[0]) << step;  // ... and never more than the force it carries
  }
}

TEST(Sim_HertzMindlin, HistoryIsRotatedIntoTangentPlane) {
  const auto c = HertzMindlin::coefficients(mat(1e9, 0.25), mat(1e9, 0.25), {1.0, 10.0, 0.0});
  const double n[3] = {0, std::sin(0.1), std::cos(0.1)}, u[3] = {0, 0, 0};
  double xi[3] = {0, 1e-9, 0};
  HertzMindlinResult r;
  HertzMindlin::evaluate(c, kin(1e-3, 1e-6, 1e-6, n, u, 1e-8), xi, r);
  EXPECT_NEAR(xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2], 0.0, 1e-24);
  EXPECT_NEAR(std::sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]), 1e-9, 1e-22);
}
