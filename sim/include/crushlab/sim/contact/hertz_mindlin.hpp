#pragma once
// Hertz-Mindlin (no slip) contact after EDEM's form (EDEM Creator theory reference guide), with the
// normal force clipped at zero and a Coulomb slider in series with the tangential spring-dashpot.
//  normal:      F_n = max(0, 4/3 E* sqrt(R*) d^{3/2} + c sqrt(S_n m*) v_n)     (Hertz 1882; Johnson 1985, eq. 4.22)
//               S_n = 2 E* sqrt(R* d),  v_n the approach speed (> 0 closing)
//  tangential:  dF_s = -S_t v_t dt,  F_t = F_s - c sqrt(S_t m*) v_t,  |F_t| <= mu_s F_n,  S_t = 8 G* sqrt(R* d)
//               (Mindlin & Deresiewicz 1953; EDEM; the forms below)
//  1/E* = (1-nu_a^2)/E_a + (1-nu_b^2)/E_b,  1/G* = (2-nu_a)/G_a + (2-nu_b)/G_b,  1/R* = 1/R_a + 1/R_b,
//  1/m* = 1/m_a + 1/m_b.
//
// No attraction: the damped normal force is clipped at zero, as LIGGGHTS does with limitForce and as
// Thornton, Cummins & Cleary 2013 (Powder Technol. 233:30-46, sec. 3) recommend; without the clip the
// dashpot pulls the bodies together for the last ~19 % of a contact at e = 0.5. With the clip, EDEM's
// damping coefficient c = -2 sqrt(5/6) ln e / sqrt(ln^2 e + pi^2) (Tsuji, Tanaka & Ishida 1992) would
// give a higher restitution than asked (0.325 for 0.2), so c is instead solved from e on the
// dimensionless clipped Hertz oscillator (clipped_damping_coefficient below; e does not depend on
// the impact speed for this law). Thornton et al. 2013's polynomial fit of the same relation agrees
// to 0.11 % for e = 0.1..0.9 (Sim_HertzMindlin.ClippedDampingMatchesThornton2013).
//
// Friction: the no-slip Mindlin-Deresiewicz spring in incremental form, dF_s = -S_t v_t dt, with F_s
// scaled by S_t(now)/S_t(before) while the contact unloads (Thornton, Cummins & Cleary 2011, Powder
// Technol. 210:189-197, their recommended form; LAMMPS's mindlin_rescale/force), a dashpot in
// parallel (EDEM's -c sqrt(S_t m*) v_t), and a Coulomb slider of limit mu_s F_n in series with the
// two (the series model of Luding 2008, Granular Matter 10:235, sec. 2.2.2).
// Why incremental: EDEM's and LIGGGHTS' total-displacement form F = -S_t(d) xi creates energy when
// the overlap grows while xi is held (S_t ~ sqrt(d)); on Chung & Ooi's test 4 at 5 degrees that
// made the net friction work on the slip positive (+1.5e-6 J) half way through the contact. Here a
// held spring force keeps its value as S_t grows (its energy F_s^2/(2 S_t) falls) and shrinks with
// S_t on unloading, so friction never returns more work than it took.
// While the slider holds, F_t = F_s - eta_t v_t. When that trial force exceeds mu_s F_n the slider
// slips: F_t = mu_s F_n along the trial force, and the spring-dashpot carries F_t at its own rate,
// F_t = F_s + eta_t/(S_t dt) (F_s - F_s,old) (backward Euler), so F_s lies between its old value and
// F_t. LAMMPS's and Luding's reset, F_s = F_t + eta_t v_t, puts the slip rate into the dashpot instead:
// where eta_t v_t alone exceeds mu_s F_n (the start of every contact, S_t -> 0) it turns the spring
// along the slip and friction pushes the sliding surfaces on (+0.1 J and a 5 % spin deficit on test 6).
//
// Properties: young_modulus_pa or shear_modulus_pa, poisson_ratio (per material); restitution e in
// (0, 1], static_friction mu_s >= 0, rolling_friction (per pair; the engine applies rolling friction).
// History: the tangential spring force F_s (3 doubles, N), kept in the current tangent plane.
// Failure: none (a contact ends when the overlap does; its history is then dropped).
#include <array>
#include <cmath>
#include <string_view>

#include "crushlab/sim/contact/contact_law.hpp"
#include "crushlab/sim/contact/material.hpp"

namespace crushlab::sim {

struct PairStepInput;  // pair_kernel.hpp

// Hertz-Mindlin reads the common coefficients and returns the common result (contact_law.hpp).
using HertzMindlinCoefficients = ContactCoefficients;
using HertzMindlinResult = ContactResult;

// The damping coefficient c for which a Hertz contact with the normal force clipped at zero,
// F = max(0, k d^{3/2} + c sqrt(3/2 k sqrt(d) m) v), rebounds with restitution e (0 < e <= 1):
// regula falsi on the dimensionless oscillator, each trial integrated with RK4 (2000 steps per
// contact time; c within 5e-5 of its value at 8000); about 1 ms. Throws std::invalid_argument outside (0, 1].
double clipped_damping_coefficient(double restitution);
// The restitution of that oscillator for a damping coefficient c >= 0 (the inverse; for tests).
double clipped_hertz_restitution(double damping);

// Hertz impact of two bodies (E*, R*, m*) at approach speed v: contact time and max overlap
// (Johnson 1985, eq. 11.47; t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5), d_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)).
double hertz_contact_time(double e_star, double r_eff, double m_eff, double v);
double hertz_max_overlap(double e_star, double r_eff, double m_eff, double v);

class HertzMindlin {
 public:
  static constexpr std::string_view kName = "hertz_mindlin";
  static constexpr std::string_view kSource =
      "Hertz 1882; Mindlin & Deresiewicz 1953; EDEM's form, F_n clipped at zero with the damping solved for e "
      "(Thornton et al. 2013); incremental Mindlin-Deresiewicz spring rescaled on unloading (Thornton et al. 2011) "
      "with a dashpot, in series with a Coulomb slider (Luding 2008)";
  // What the model needs (Chrono DEM-Engine style declaration).
  static constexpr std::array<std::string_view, 2> kMaterialProperties{"young_modulus_pa or shear_modulus_pa",
                                                                       "poisson_ratio"};
  static constexpr std::array<std::string_view, 3> kPairProperties{"restitution", "static_friction", "rolling_friction"};
  static constexpr int kHistoryDoubles = 3;  // tangential spring force F_s (N)

  // extra[0] = sqrt(4 G*/E*) = sqrt(S_t/S_n), the ratio of the two dashpots.
  static HertzMindlinCoefficients coefficients(const Material& a, const Material& b, const PairProperties& p);

  // Elastic normal energy 8/15 E* sqrt(R*) d^{5/2} (J).
  static double energy(const HertzMindlinCoefficients& c, double r_eff, double d) {
    return 8.0 / 15.0 * c.e_star_pa * std::sqrt(r_eff) * d * d * std::sqrt(d);
  }

  // The time step's scales (contact_law.hpp): the Hertz contact time at approach speed v and the
  // normal stiffness at the largest overlap, S_n = dF_n/dd = 2 E* sqrt(R* d_max) (Johnson 1985, eq. 11.47).
  static ContactTimeScales time_scales(const HertzMindlinCoefficients& c, double r_eff, double m_eff, double v) {
    const double dmax = hertz_max_overlap(c.e_star_pa, r_eff, m_eff, v);
    return {hertz_contact_time(c.e_star_pa, r_eff, m_eff, v), 2.0 * c.e_star_pa * std::sqrt(r_eff * dmax)};
  }

  // The pair loop the engine runs for this law (hertz_mindlin_vector.cpp): pair_kernel<HertzMindlin>
  // on vectors, bit for bit the same results on every target (Google Highway, chosen at run time).
  static void vector_pair_kernel(const PairStepInput& in);

  // One contact evaluation (contact_law.hpp: ContactKinematics); xi: the history F_s (in/out).
  [[gnu::always_inline]] static inline void evaluate(const HertzMindlinCoefficients& c, const ContactKinematics& k, double xi[3],
                              HertzMindlinResult& out) {
    const double* n = k.n;
    const double d = k.overlap_m;
    const double sqrt_rd = std::sqrt(k.r_eff_m * d);
    const double s_n = 2.0 * c.e_star_pa * sqrt_rd;
    const double s_t = 8.0 * c.g_star_pa * sqrt_rd;
    const double fn_el = (2.0 / 3.0) * s_n * d;  // = 4/3 E* sqrt(R*) d^{3/2}
    const double un_end = k.u_end[0] * n[0] + k.u_end[1] * n[1] + k.u_end[2] * n[2];  // > 0 closing
    // The dashpots go as d^{1/4} (sqrt(S m*)), steepest where a contact starts. At its first step the
    // dashpot's impulse is the whole one from the contact's start to the end of this kick interval,
    // t + dt/2, the overlap growing linearly from zero: the factor d^{1/4} becomes
    // (4/5) d_+^{5/4} / (v_n dt), d_+ = d + v_n dt/2 (so the part the last kick, made before the
    // contact, could not apply is applied here). Sampled at t instead, the first impulse depends on
    // where in the step the contact began (+-1.3 % in e at e = 0.2 and 50 steps per contact); this
    // way e is within 0.35 % whatever that phase.
    double eta_n = c.damping > 0.0 ? c.damping * std::sqrt(s_n * k.m_eff_kg) : 0.0;  // c sqrt(S_n m*)
    if (k.first_step && eta_n > 0.0 && un_end > 0.0 && k.dt_s > 0.0) {
      const double dp = d + 0.5 * un_end * k.dt_s;
      eta_n *= 0.8 * dp * std::sqrt(std::sqrt(dp) / std::sqrt(d)) / (un_end * k.dt_s);  // mean d^{1/4} / d^{1/4}
    }
    const double fn = std::max(0.0, fn_el + eta_n * un_end);
    out.fn = fn;
    out.energy_n = 0.4 * fn_el * d;  // 8/15 E* sqrt(R*) d^{5/2}
    if (c.g_star_pa <= 0.0 || c.mu_s <= 0.0) {  // frictionless
      out.ft = {0.0, 0.0, 0.0};
      xi[0] = xi[1] = xi[2] = 0.0;
      out.sliding = c.mu_s <= 0.0;
      return;
    }
    const double un_step = k.u_step[0] * n[0] + k.u_step[1] * n[1] + k.u_step[2] * n[2];
    // The spring's force F_s (the history) turned into the current tangent plane, its length kept
    // (LIGGGHTS practice), and scaled with S_t while the contact unloads (Thornton et al. 2011).
    double fs[3] = {xi[0], xi[1], xi[2]};
    {
      const double fsn = fs[0] * n[0] + fs[1] * n[1] + fs[2] * n[2];
      const double old2 = fs[0] * fs[0] + fs[1] * fs[1] + fs[2] * fs[2];
      for (int a = 0; a < 3; ++a) fs[a] -= fsn * n[a];
      const double new2 = fs[0] * fs[0] + fs[1] * fs[1] + fs[2] * fs[2];
      double scale = new2 > 0.0 && old2 > 0.0 ? std::sqrt(old2 / new2) : 1.0;
      const double d_last = d - un_step * k.dt_s;  // the overlap a step ago
      if (un_step < 0.0 && d_last > 0.0) scale *= sqrt_rd / std::sqrt(k.r_eff_m * d_last);  // S_t(now)/S_t(then)
      for (int a = 0; a < 3; ++a) fs[a] *= scale;
    }
    const double eta_t = eta_n * c.extra[0];  // c sqrt(S_t m*) = c sqrt(S_n m*) sqrt(4 G*/E*)
    // The increment's stiffness at the middle of the step (S_t changes over it: at its end, the
    // sticking contact's spin converges with the step only to first order).
    const double s_t_mid = 8.0 * c.g_star_pa * std::sqrt(k.r_eff_m * std::max(d - 0.5 * un_step * k.dt_s, 0.0));
    double ft[3], fs_old[3];
    for (int a = 0; a < 3; ++a) {
      fs_old[a] = fs[a];
      fs[a] -= s_t_mid * (k.u_step[a] - un_step * n[a]) * k.dt_s;  // the slider holds: dF_s = -S_t v_t dt
      ft[a] = fs[a] - eta_t * (k.u_end[a] - un_end * n[a]);
    }
    const double ft2 = ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2];
    const double limit = c.mu_s * fn;
    out.sliding = ft2 > limit * limit;
    if (out.sliding) {
      // The slider slips: |F_t| = mu_s F_n along the trial force, and the element carries it at its
      // own rate: F_t = F_s + (eta_t/(S_t dt)) (F_s - F_s,old) (backward Euler), so F_s lies between
      // F_s,old and F_t (with no dashpot, F_s = F_t: the Coulomb limit).
      const double s = ft2 > 0.0 ? limit / std::sqrt(ft2) : 0.0;
      const double g = k.dt_s > 0.0 && s_t > 0.0 ? eta_t / (s_t * k.dt_s) : 0.0;
      for (int a = 0; a < 3; ++a) {
        ft[a] *= s;
        fs[a] = (ft[a] + g * fs_old[a]) / (1.0 + g);
      }
    }
    xi[0] = fs[0]; xi[1] = fs[1]; xi[2] = fs[2];
    out.ft = {ft[0], ft[1], ft[2]};
  }
};

}  // namespace crushlab::sim
