#pragma once
// Parallel bond (Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41, sec. 2.2), in EDEM's
// "Hertz-Mindlin with bonding" form as used by the paper (its eqs. 5-9):
//   dF_n = -v_n S_n A dt,  dF_t = -v_t S_t A dt,  dM_n = -w_n S_t J dt,  dM_t = -w_t S_n (J/2) dt,
//   A = pi R_B^2,  J = 1/2 pi R_B^4  (I = J/2 for bending).
// The paper prints S_t in the bending term; Potyondy & Cundall (eq. 9) and EDEM use S_n, as here.
// Breakage (paper eq. 9; P&C eq. 11): sigma = -F_n/A + 2 |M_t| R_B / J > sigma_c   (tension/bending)
//                                     tau   = |F_t|/A + |M_n| R_B / J     > tau_c     (shear/twist)
// F_n here is positive in compression (as the Hertz force), so -F_n/A is the tensile stress.
// Forces and moments are kept in the rotating bond frame: each step the shear force and the bending
// moment are turned into the new tangent plane and rotated with the pair's mean spin about the
// normal (P&C sec. 2.2, the PFC update), their lengths kept.
//
// Properties (per bond class; bond_law.hpp): normal_stiffness_n_m3 S_n, shear_stiffness_n_m3 S_t,
// normal_strength_pa sigma_c, shear_strength_pa tau_c, disc_radius_m R_B (all required, > 0);
// compression_relieves (default true: eq. 9 as printed, compression lowers sigma; false:
// sigma = max(-F_n/A, 0) + bending); moment_contribution beta in [0, 1], default 1 (PFC's pb_mcf,
// Potyondy 2015, Geosyst. Eng. 18, sec. 2.2: sigma = -F_n/A + beta 2 |M_t| R_B / J; beta < 1 lets the
// bending moment count less towards breakage, which raises a BPM's UCS against its direct tensile
// strength). State: F_n, F_t, M_n, M_t (BondForceState); no other history.
// Failure: tension/bending when sigma > sigma_c, else shear/twist when tau > tau_c; the bond is removed.
#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include "crushlab/sim/bond/bond_law.hpp"

namespace crushlab::sim {

struct BondSet;        // bond_set.hpp
struct BondStepInput;  // bond_set.hpp

class ParallelBond {
 public:
  static constexpr std::string_view kName = "parallel_bond";
  static constexpr std::string_view kSource = "Potyondy & Cundall 2004, sec. 2.2, eqs. 5-11; the paper's eqs. 5-9";
  static constexpr std::array<BondLawProperty, 1> kProperties{
      BondLawProperty{"moment_contribution", 1.0, 0.0, 1.0, "beta: the share of the bending stress in the tension/bending failure rule (PFC's pb_mcf)"}};
  static constexpr int kHistoryDoubles = 0;

  // The bond loop the engine runs for this law (parallel_bond_vector.cpp): bond_kernel<ParallelBond>
  // on vectors, bit for bit the same results on every target (Google Highway, chosen at run time).
  static void vector_kernel(BondSet& b, const BondStepInput& in, int k0, int k1);

  static double area(const BondClass& c) { return BondGeometry::of(c).area_m2; }
  static double polar(const BondClass& c) { return BondGeometry::of(c).polar_m4; }

  // Turns v into the plane normal to n, rotates it by angle `twist` about n, and keeps its length.
  static inline void carry(double v[3], const double n[3], double twist) {
    const double old2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if (old2 == 0.0) return;
    const double vn = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
    double p[3] = {v[0] - vn * n[0], v[1] - vn * n[1], v[2] - vn * n[2]};
    const double nxp[3] = {n[1] * p[2] - n[2] * p[1], n[2] * p[0] - n[0] * p[2], n[0] * p[1] - n[1] * p[0]};
    for (int k = 0; k < 3; ++k) p[k] += twist * nxp[k];
    const double new2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
    const double s = new2 > 0.0 ? std::sqrt(old2 / new2) : 0.0;
    for (int k = 0; k < 3; ++k) v[k] = p[k] * s;
  }

  // One increment of the bond's force and moments (eqs. 5-8), in the rotating bond frame.
  static inline void advance(const BondClass& c, const BondGeometry& g, const BondKinematics& q, BondForceState& s) {
    const double* n = q.n;
    const double dt = q.dt_s, a = g.area_m2, j = g.polar_m4;
    const double twist = (q.w_mean[0] * n[0] + q.w_mean[1] * n[1] + q.w_mean[2] * n[2]) * dt;
    carry(s.ft.data(), n, twist);
    carry(s.mt.data(), n, twist);
    const double un = q.u[0] * n[0] + q.u[1] * n[1] + q.u[2] * n[2];  // closing speed (> 0 compresses)
    const double wn = q.w_rel[0] * n[0] + q.w_rel[1] * n[1] + q.w_rel[2] * n[2];
    const double kn = c.normal_stiffness_n_m3, kt = c.shear_stiffness_n_m3;
    s.fn += kn * a * un * dt;                                         // eq. 5
    for (int k = 0; k < 3; ++k) {
      s.ft[k] -= kt * a * (q.u[k] - un * n[k]) * dt;                  // eq. 6
      s.mt[k] -= kn * 0.5 * j * (q.w_rel[k] - wn * n[k]) * dt;        // eq. 8 (S_n, I = J/2)
    }
    s.mn -= kt * j * wn * dt;                                         // eq. 7
  }

  // The stresses of the failure rule (eq. 9): sigma (tension + beta x bending) and tau (shear + twist).
  static inline void stresses(const BondClass& c, const BondGeometry& g, const BondForceState& s, double beta, BondStresses& out) {
    const double a = g.area_m2, j = g.polar_m4;
    const double ft = std::sqrt(s.ft[0] * s.ft[0] + s.ft[1] * s.ft[1] + s.ft[2] * s.ft[2]);
    const double mt = std::sqrt(s.mt[0] * s.mt[0] + s.mt[1] * s.mt[1] + s.mt[2] * s.mt[2]);
    const double normal = c.compression_relieves ? -s.fn / a : std::max(-s.fn / a, 0.0);
    out.sigma_pa = normal + beta * (2.0 * mt * g.radius_m / j);       // eq. 9 (beta = 1 as printed)
    out.tau_pa = ft / a + std::abs(s.mn) * g.radius_m / j;
  }

  // One increment (eqs. 5-8), then the failure rule (eq. 9).
  static inline BondBreakMode update(const BondClass& c, const BondGeometry& g, const BondKinematics& q, BondForceState& s,
                                     double* /*history*/, BondStresses& out) {
    advance(c, g, q, s);
    stresses(c, g, s, c.properties[property_index(kProperties, "moment_contribution")], out);
    if (out.sigma_pa > c.normal_strength_pa * q.strength_factor) return BondBreakMode::TensionBending;
    if (out.tau_pa > c.shear_strength_pa * q.strength_factor) return BondBreakMode::ShearTwist;
    return BondBreakMode::None;
  }

  // The four modes' stiffnesses (eqs. 5-8): k_n = S_n A, k_s = S_t A, k_b = S_n J/2, k_t = S_t J.
  static BondStiffness stiffness(const BondClass& c, const BondGeometry& g) {
    const double a = g.area_m2, j = g.polar_m4;
    return {c.normal_stiffness_n_m3 * a, c.shear_stiffness_n_m3 * a, c.normal_stiffness_n_m3 * 0.5 * j, c.shear_stiffness_n_m3 * j};
  }

  // Elastic energy stored in the bond (J).
  static double energy(const BondClass& c, const BondGeometry& g, const BondForceState& s, const double* /*history*/) {
    const double kn = c.normal_stiffness_n_m3, kt = c.shear_stiffness_n_m3, a = g.area_m2, j = g.polar_m4;
    const double ft2 = s.ft[0] * s.ft[0] + s.ft[1] * s.ft[1] + s.ft[2] * s.ft[2];
    const double mt2 = s.mt[0] * s.mt[0] + s.mt[1] * s.mt[1] + s.mt[2] * s.mt[2];
    return s.fn * s.fn / (2 * kn * a) + ft2 / (2 * kt * a) + s.mn * s.mn / (2 * kt * j) + mt2 / (kn * j);
  }
};

}  // namespace crushlab::sim
