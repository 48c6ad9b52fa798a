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
#include <array>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <string_view>

namespace crushlab::sim {

struct BondClass {
  std::string name;
  double normal_stiffness_n_m3 = 0.0;  // S_n, stiffness per unit area (N/m^3)
  double shear_stiffness_n_m3 = 0.0;   // S_t (N/m^3)
  double normal_strength_pa = 0.0;     // sigma_c (Pa)
  double shear_strength_pa = 0.0;      // tau_c (Pa)
  double disc_radius_m = 0.0;          // bonded-disc radius R_B (m)
  bool compression_relieves = true;    // eq. 9 as printed: compression lowers sigma; false: sigma = max(-F_n/A, 0) + bending
};

// Per-bond state carried from step to step (force on the first sphere, moment on the first sphere).
struct ParallelBondState {
  double fn = 0.0;                 // normal force, + compressive (N)
  std::array<double, 3> ft{};      // shear force on the first sphere (N)
  double mn = 0.0;                 // twisting moment on the first sphere about n (N m)
  std::array<double, 3> mt{};      // bending moment on the first sphere (N m)
};

enum class BondBreakMode : int { None = 0, TensionBending = 1, ShearTwist = 2 };

class ParallelBond {
 public:
  static constexpr std::array<std::string_view, 5> kClassProperties{
      "normal_stiffness_n_m3", "shear_stiffness_n_m3", "normal_strength_pa", "shear_strength_pa", "disc_radius_m"};
  static constexpr int kHistoryDoubles = 8;  // fn, ft[3], mn, mt[3]

  static double area(const BondClass& c) { return std::numbers::pi * c.disc_radius_m * c.disc_radius_m; }
  static double polar(const BondClass& c) {
    const double r2 = c.disc_radius_m * c.disc_radius_m;
    return 0.5 * std::numbers::pi * r2 * r2;
  }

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

  // One increment. n: unit normal from the first to the second sphere; u: velocity of the first
  // sphere's contact point relative to the second's; w_rel = w_first - w_second; w_mean = (w_a + w_b)/2.
  // Returns the break mode (None while intact); sigma and tau are the stresses after the update.
  static inline BondBreakMode update(const BondClass& c, double a, double j, const double n[3], const double u[3],
                                     const double w_rel[3], const double w_mean[3], double dt, ParallelBondState& s,
                                     double& sigma, double& tau, double strength_factor = 1.0) {
    const double twist = (w_mean[0] * n[0] + w_mean[1] * n[1] + w_mean[2] * n[2]) * dt;
    carry(s.ft.data(), n, twist);
    carry(s.mt.data(), n, twist);
    const double un = u[0] * n[0] + u[1] * n[1] + u[2] * n[2];  // closing speed (> 0 compresses)
    const double wn = w_rel[0] * n[0] + w_rel[1] * n[1] + w_rel[2] * n[2];
    const double kn = c.normal_stiffness_n_m3, kt = c.shear_stiffness_n_m3;
    s.fn += kn * a * un * dt;                                       // eq. 5
    for (int k = 0; k < 3; ++k) {
      s.ft[k] -= kt * a * (u[k] - un * n[k]) * dt;                  // eq. 6
      s.mt[k] -= kn * 0.5 * j * (w_rel[k] - wn * n[k]) * dt;        // eq. 8 (S_n, I = J/2)
    }
    s.mn -= kt * j * wn * dt;                                       // eq. 7
    const double ft = std::sqrt(s.ft[0] * s.ft[0] + s.ft[1] * s.ft[1] + s.ft[2] * s.ft[2]);
    const double mt = std::sqrt(s.mt[0] * s.mt[0] + s.mt[1] * s.mt[1] + s.mt[2] * s.mt[2]);
    const double normal = c.compression_relieves ? -s.fn / a : std::max(-s.fn / a, 0.0);
    sigma = normal + 2.0 * mt * c.disc_radius_m / j;                // eq. 9
    tau = ft / a + std::abs(s.mn) * c.disc_radius_m / j;
    if (sigma > c.normal_strength_pa * strength_factor) return BondBreakMode::TensionBending;  // factor: rate effect (effects.hpp)
    if (tau > c.shear_strength_pa * strength_factor) return BondBreakMode::ShearTwist;
    return BondBreakMode::None;
  }

  // Elastic energy stored in the bond (J).
  static double energy(const BondClass& c, double a, double j, const ParallelBondState& s) {
    const double kn = c.normal_stiffness_n_m3, kt = c.shear_stiffness_n_m3;
    const double ft2 = s.ft[0] * s.ft[0] + s.ft[1] * s.ft[1] + s.ft[2] * s.ft[2];
    const double mt2 = s.mt[0] * s.mt[0] + s.mt[1] * s.mt[1] + s.mt[2] * s.mt[2];
    return s.fn * s.fn / (2 * kn * a) + ft2 / (2 * kt * a) + s.mn * s.mn / (2 * kt * j) + mt2 / (kn * j);
  }
};

}  // namespace crushlab::sim
