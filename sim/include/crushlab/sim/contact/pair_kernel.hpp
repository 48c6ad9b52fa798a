#pragma once
// The sphere-sphere contact loop of one step for one law: over the half pair list, the overlap, the
// normal, the relative velocity of the contact points, the law's force, one record per pair for the
// gather. Called by every thread of the engine's team on its own block of pairs [pair_begin, pair_end) (the
// engine's cost-balanced partition, engine/partition.cpp); pairs are independent, so the result does
// not depend on the partition. Instantiated once per law by ContactLawRegistry::add.
#include <cmath>
#include <cstdint>

#include "crushlab/sim/contact/contact_law.hpp"
#include "crushlab/sim/contact/rolling_friction_cdt.hpp"

namespace crushlab::sim {

// Per-pair results of a step, one record each (the gather reads it as one block). A pair not in
// contact reads all zeros (pair_in_contact clears it as the contact ends, a rebuild starts from zero):
// the gather adds every pair's record without a test.
struct PairOut {
  double f[3];     // force on first (N)
  double t[3];     // n x F_t: torque per unit arm (N)
  double overlap;  // m
  double roll;     // rolling torque per unit arm, mu_r max(F_n, 0) (N)
  double fn;       // total normal force (N), for probes
};

// A particle's velocity and spin estimated at the end of the step, v + (dt/2) F_last/m and
// w + (dt/2) T_last/I (contact_law.hpp): one record, read together by the contact loops.
struct EndVelocity {
  double v[3], w[3];
};

struct PairStepInput {
  const double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz, *radius, *mass, *inv_mass;
  const EndVelocity* end;  // per particle
  const int* material;
  const int *first, *second;  // the half pair list
  int pair_begin, pair_end;   // this thread's block of pairs
  const ContactCoefficients* coeffs;  // nmat x nmat
  int nmat;
  double dt_s;
  std::uint8_t* active;        // in contact last step
  double *hx, *hy, *hz;        // history (the law's, up to three doubles)
  PairOut* out;
};

// Pair k's separation (from its first sphere to its second) and sum of radii; false when the spheres
// are apart, the pair's history then dropped if its contact just ended. The first part of every pair
// loop (pair_kernel, a law's vector loop).
struct PairGap {
  int i, j;
  double dx, dy, dz, d2, rs;
};
[[gnu::always_inline]] inline bool pair_in_contact(const PairStepInput& in, int k, PairGap& g) {
  const int i = in.first[k], j = in.second[k];
  const double dx = in.x[j] - in.x[i], dy = in.y[j] - in.y[i], dz = in.z[j] - in.z[i];
  const double d2 = dx * dx + dy * dy + dz * dz;
  const double rs = in.radius[i] + in.radius[j];
  g = {i, j, dx, dy, dz, d2, rs};
  if (!(d2 >= rs * rs)) return true;  // as the scalar loop always had it (a NaN distance counts as contact)
  if (in.active[k]) {  // contact just ended: forget its history, and its record reads zero (PairOut)
    in.active[k] = 0;
    in.hx[k] = in.hy[k] = in.hz[k] = 0.0;
    in.out[k] = PairOut{};
  }
  return false;
}

template <class Law>
void pair_kernel(const PairStepInput& in) {
  const double *vx = in.vx, *vy = in.vy, *vz = in.vz;
  const double *wx = in.wx, *wy = in.wy, *wz = in.wz, *r = in.radius, *m = in.mass, *im = in.inv_mass;
  const int* mat = in.material;
  for (int k = in.pair_begin; k < in.pair_end; ++k) {
    PairGap g;
    if (!pair_in_contact(in, k, g)) continue;
    const int i = g.i, j = g.j;
    const double dx = g.dx, dy = g.dy, dz = g.dz, rs = g.rs;
    const double d = std::sqrt(g.d2), inv = 1.0 / d;
    const double n[3] = {dx * inv, dy * inv, dz * inv};
    const double ov = rs - d;
    const double arm_i = r[i] - 0.5 * ov, arm_j = r[j] - 0.5 * ov;
    const double inv_sum = im[i] + im[j];
    ContactKinematics kin = contact_kinematics(r[i] * r[j] / rs, inv_sum > 0.0 ? 1.0 / inv_sum : m[i], ov, n, in.dt_s, in.active[k] == 0);
    // Velocity of i's contact point relative to j's: v_i - v_j + (arm_i w_i + arm_j w_j) x n, at the
    // half step (u_step) and estimated at the end of the step (u_end, contact_law.hpp).
    auto relative = [&](const double vi[3], const double wi[3], const double vj[3], const double wj[3], double u[3]) {
      const double s[3] = {arm_i * wi[0] + arm_j * wj[0], arm_i * wi[1] + arm_j * wj[1], arm_i * wi[2] + arm_j * wj[2]};
      contact_point_velocity(vi, vj, s, n, 1.0, u);
    };
    const double vi[3] = {vx[i], vy[i], vz[i]}, wi[3] = {wx[i], wy[i], wz[i]};
    const double vj[3] = {vx[j], vy[j], vz[j]}, wj[3] = {wx[j], wy[j], wz[j]};
    relative(vi, wi, vj, wj, kin.u_step);
    relative(in.end[i].v, in.end[i].w, in.end[j].v, in.end[j].w, kin.u_end);
    const ContactCoefficients& c = in.coeffs[mat[i] * in.nmat + mat[j]];
    double h[3] = {in.hx[k], in.hy[k], in.hz[k]};
    ContactResult res;
    Law::evaluate(c, kin, h, res);
    in.hx[k] = h[0]; in.hy[k] = h[1]; in.hz[k] = h[2];
    PairOut& o = in.out[k];
    for (int a = 0; a < 3; ++a) o.f[a] = -res.fn * n[a] + res.ft[a];
    // Torques: arm_i n x F_t on i, arm_j n x F_t on j (arms from the overlap in the gather).
    o.t[0] = n[1] * res.ft[2] - n[2] * res.ft[1];
    o.t[1] = n[2] * res.ft[0] - n[0] * res.ft[2];
    o.t[2] = n[0] * res.ft[1] - n[1] * res.ft[0];
    o.overlap = ov;
    o.fn = res.fn;
    o.roll = RollingFrictionCDT::magnitude(c.mu_r, res.fn, 1.0);
    in.active[k] = 1;
  }
}

}  // namespace crushlab::sim
