#pragma once
// Hertz-Mindlin (no slip) contact in EDEM's form (EDEM Creator theory reference guide).
//  normal:      F_n = 4/3 E* sqrt(R*) d^{3/2}                           (Hertz 1882; Johnson 1985, eq. 4.22)
//               S_n = 2 E* sqrt(R* d)
//  tangential:  F_t = -S_t xi,  S_t = 8 G* sqrt(R* d)                   (Mindlin & Deresiewicz 1953)
//  damping:     F_n^d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n,
//               F_t^d = -2 sqrt(5/6) beta sqrt(S_t m*) v_t,
//               beta = ln e / sqrt(ln^2 e + pi^2)                        (Tsuji, Tanaka & Ishida 1992)
//  1/E* = (1-nu_a^2)/E_a + (1-nu_b^2)/E_b,  1/G* = (2-nu_a)/G_a + (2-nu_b)/G_b,  1/R* = 1/R_a + 1/R_b,
//  1/m* = 1/m_a + 1/m_b.
//  Coulomb limit |F_t| <= mu_s max(F_n, 0); while sliding the spring is reset so that it carries
//  the limited force (Luding 2008, "Cohesive, frictional powders", eq. 17).
// The total normal force is not clipped at zero: with that, the damping law gives the input
// restitution exactly (checked in Sim_Restitution); friction only acts on the compressive part.
#include <array>
#include <cmath>
#include <string_view>

#include "crushlab/sim/contact/contact_law.hpp"
#include "crushlab/sim/contact/material.hpp"

namespace crushlab::sim {

// Hertz-Mindlin reads the common coefficients and returns the common result (contact_law.hpp).
using HertzMindlinCoefficients = ContactCoefficients;
using HertzMindlinResult = ContactResult;

class HertzMindlin {
 public:
  static constexpr std::string_view kName = "hertz_mindlin";
  static constexpr std::string_view kSource = "Hertz 1882; Mindlin & Deresiewicz 1953; Tsuji, Tanaka & Ishida 1992 (EDEM's form)";
  // What the model needs (Chrono DEM-Engine style declaration).
  static constexpr std::array<std::string_view, 2> kMaterialProperties{"young_modulus_pa or shear_modulus_pa",
                                                                       "poisson_ratio"};
  static constexpr std::array<std::string_view, 3> kPairProperties{"restitution", "static_friction", "rolling_friction"};
  static constexpr int kHistoryDoubles = 3;  // accumulated tangential displacement xi (m)

  static HertzMindlinCoefficients coefficients(const Material& a, const Material& b, const PairProperties& p);

  // Elastic normal energy 8/15 E* sqrt(R*) d^{5/2} (J).
  static double energy(const HertzMindlinCoefficients& c, double r_eff, double d) {
    return 8.0 / 15.0 * c.e_star_pa * std::sqrt(r_eff) * d * d * std::sqrt(d);
  }

  // One contact evaluation.
  //  r_eff, m_eff: R*, m*;  overlap d > 0;  n: unit normal pointing from a to b;
  //  u: velocity of a's contact point relative to b's (m/s);  dt: time step;
  //  xi: tangential history (in/out), kept in the current tangent plane.
  static inline void evaluate(const HertzMindlinCoefficients& c, double r_eff, double m_eff, double overlap,
                              const double n[3], const double u[3], double dt, double xi[3],
                              HertzMindlinResult& out) {
    const double sqrt_rd = std::sqrt(r_eff * overlap);
    const double s_n = 2.0 * c.e_star_pa * sqrt_rd;
    const double s_t = 8.0 * c.g_star_pa * sqrt_rd;
    const double un = u[0] * n[0] + u[1] * n[1] + u[2] * n[2];  // approach speed (> 0 closing)
    const double fn_el = (2.0 / 3.0) * s_n * overlap;            // = 4/3 E* sqrt(R*) d^{3/2}
    const double fn = fn_el + c.damping * std::sqrt(s_n * m_eff) * un;
    out.fn = fn;
    out.energy_n = 0.4 * fn_el * overlap;  // 8/15 E* sqrt(R*) d^{5/2}
    const double ut[3] = {u[0] - un * n[0], u[1] - un * n[1], u[2] - un * n[2]};
    // Rotate the history into the current tangent plane, keeping its length (LIGGGHTS practice).
    const double xin = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2];
    const double old2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
    double xr[3] = {xi[0] - xin * n[0], xi[1] - xin * n[1], xi[2] - xin * n[2]};
    const double new2 = xr[0] * xr[0] + xr[1] * xr[1] + xr[2] * xr[2];
    if (new2 > 0.0 && old2 > 0.0) {
      const double s = std::sqrt(old2 / new2);
      xr[0] *= s; xr[1] *= s; xr[2] *= s;
    }
    for (int k = 0; k < 3; ++k) xi[k] = xr[k] + ut[k] * dt;
    if (c.g_star_pa <= 0.0 || c.mu_s <= 0.0) {  // frictionless
      out.ft = {0.0, 0.0, 0.0};
      xi[0] = xi[1] = xi[2] = 0.0;
      out.sliding = c.mu_s <= 0.0;
      return;
    }
    const double eta_t = c.damping * std::sqrt(s_t * m_eff);
    double ft[3];
    for (int k = 0; k < 3; ++k) ft[k] = -s_t * xi[k] - eta_t * ut[k];
    const double ft2 = ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2];
    const double limit = c.mu_s * (fn > 0.0 ? fn : 0.0);
    out.sliding = ft2 > limit * limit;
    if (out.sliding) {
      const double s = ft2 > 0.0 ? limit / std::sqrt(ft2) : 0.0;
      for (int k = 0; k < 3; ++k) {
        ft[k] *= s;
        xi[k] = -(ft[k] + eta_t * ut[k]) / s_t;  // spring consistent with the limited force
      }
    }
    out.ft = {ft[0], ft[1], ft[2]};
  }
};

}  // namespace crushlab::sim
