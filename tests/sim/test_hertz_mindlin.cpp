// HertzMindlin kernel against closed forms (EDEM theory guide formulas).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "crushlab/sim/contact/hertz_mindlin.hpp"
#include "crushlab/sim/contact/rolling_friction_cdt.hpp"

using namespace crushlab::sim;

namespace {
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
  EXPECT_NEAR(c.e_star_pa, 1.0 / ((1 - 0.0625) / 1e9 + (1 - 0.09) / 2e11), 1e-6 * c.e_star_pa);
  EXPECT_NEAR(c.g_star_pa, 1.0 / ((2 - 0.25) / a.shear_modulus_pa + (2 - 0.3) / b.shear_modulus_pa), 1e-6 * c.g_star_pa);
  const double beta = std::log(0.5) / std::sqrt(std::log(0.5) * std::log(0.5) + std::numbers::pi * std::numbers::pi);
  EXPECT_NEAR(c.damping, -2.0 * std::sqrt(5.0 / 6.0) * beta, 1e-12);
  EXPECT_DOUBLE_EQ(HertzMindlin::coefficients(a, b, {1.0, 0.3, 0.1}).damping, 0.0);
}

TEST(Sim_HertzMindlin, StaticNormalForceAndEnergy) {
  const auto c = HertzMindlin::coefficients(mat(1e9, 0.25), mat(1e9, 0.25), {1.0, 0.0, 0.0});
  const double n[3] = {0, 0, 1}, u[3] = {0, 0, 0};
  double xi[3] = {0, 0, 0};
  HertzMindlinResult r;
  const double R = 1e-3, d = 1e-6;
  HertzMindlin::evaluate(c, R, 1e-6, d, n, u, 1e-8, xi, r);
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
  HertzMindlin::evaluate(c, R, 1e-6, d, n, u, dt, xi, r);
  EXPECT_FALSE(r.sliding);
  EXPECT_NEAR(r.ft[0], -st * 1e-3 * dt, 1e-12);  // F_t = -S_t xi (no damping at e = 1)
  double xi2[3] = {1.0, 0, 0};                   // huge displacement: sliding, |F_t| = mu F_n
  HertzMindlin::evaluate(c, R, 1e-6, d, n, u, dt, xi2, r);
  EXPECT_TRUE(r.sliding);
  EXPECT_NEAR(std::hypot(r.ft[0], r.ft[1]), 0.5 * r.fn, 1e-12 * r.fn);
  EXPECT_NEAR(-st * xi2[0], r.ft[0], 1e-9 * r.fn);  // spring reset to the limited force
}

TEST(Sim_HertzMindlin, HistoryIsRotatedIntoTangentPlane) {
  const auto c = HertzMindlin::coefficients(mat(1e9, 0.25), mat(1e9, 0.25), {1.0, 10.0, 0.0});
  const double n[3] = {0, std::sin(0.1), std::cos(0.1)}, u[3] = {0, 0, 0};
  double xi[3] = {0, 1e-9, 0};
  HertzMindlinResult r;
  HertzMindlin::evaluate(c, 1e-3, 1e-6, 1e-6, n, u, 1e-8, xi, r);
  EXPECT_NEAR(xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2], 0.0, 1e-24);
  EXPECT_NEAR(std::sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]), 1e-9, 1e-22);
}

TEST(Sim_RollingFrictionCDT, Magnitude) {
  EXPECT_DOUBLE_EQ(RollingFrictionCDT::magnitude(0.1, 10.0, 0.002), 0.1 * 10.0 * 0.002);
  EXPECT_DOUBLE_EQ(RollingFrictionCDT::magnitude(0.1, -1.0, 0.002), 0.0);  // no torque without compression
}
