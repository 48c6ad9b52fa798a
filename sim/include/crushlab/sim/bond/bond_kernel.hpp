#pragma once
// The bond loop of one step for one law: the pair's relative motion (BondKinematics), the law's
// update and failure rule, the break record, the force and moment for the gather. Called by every
// thread of the engine's team on its own block [k0, k1) of a law's bonds (the engine's cost-balanced
// partition, engine/partition.cpp); bonds are independent, so the result does not depend on the
// partition. Instantiated once per law by BondLawRegistry::add.
#include <algorithm>
#include <cmath>

#include "crushlab/sim/bond/bond_set.hpp"

namespace crushlab::sim {

template <class Law>
void bond_kernel(BondSet& b, const BondStepInput& in, int k0, int k1) {
  const double *x = in.x, *y = in.y, *z = in.z, *vx = in.vx, *vy = in.vy, *vz = in.vz;
  const double *wx = in.wx, *wy = in.wy, *wz = in.wz, *r = in.radius;
  const bool rate_on = in.rate->on;
  const double* const flaw = b.flaw.empty() ? nullptr : b.flaw.data();  // bond_flaws: each bond's own factor
  double* const rate_avg = b.rate_avg.empty() ? nullptr : b.rate_avg.data();  // rate_strength averaged over its time
  const double rate_alpha = rate_avg ? std::min(1.0, in.dt_s / in.rate->averaging_time_s) : 1.0;
  double* const hist = b.history.data();
  for (int k = k0; k < k1; ++k) {
    if (!b.intact[k]) continue;
    const int i = b.first[k], j = b.second[k];
    const double dx = x[j] - x[i], dy = y[j] - y[i], dz = z[j] - z[i];
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz), inv = 1.0 / d;
    BondKinematics q;
    q.n[0] = dx * inv; q.n[1] = dy * inv; q.n[2] = dz * inv;
    const double* n = q.n;
    const double ov = r[i] + r[j] - d;  // negative across a gap
    const double arm_i = r[i] - 0.5 * ov, arm_j = r[j] - 0.5 * ov;
    const double sx = arm_i * wx[i] + arm_j * wx[j], sy = arm_i * wy[i] + arm_j * wy[j], sz = arm_i * wz[i] + arm_j * wz[j];
    q.u[0] = vx[i] - vx[j] + (sy * n[2] - sz * n[1]);
    q.u[1] = vy[i] - vy[j] + (sz * n[0] - sx * n[2]);
    q.u[2] = vz[i] - vz[j] + (sx * n[1] - sy * n[0]);
    q.w_rel[0] = wx[i] - wx[j]; q.w_rel[1] = wy[i] - wy[j]; q.w_rel[2] = wz[i] - wz[j];
    q.w_mean[0] = 0.5 * (wx[i] + wx[j]); q.w_mean[1] = 0.5 * (wy[i] + wy[j]); q.w_mean[2] = 0.5 * (wz[i] + wz[j]);
    q.dt_s = in.dt_s;
    if (rate_on) {
      double rate_s = (q.u[0] * n[0] + q.u[1] * n[1] + q.u[2] * n[2]) / (r[i] + r[j]);
      if (rate_avg) rate_s = rate_avg[k] += rate_alpha * (rate_s - rate_avg[k]);
      q.strength_factor = rate_strength_factor(*in.rate, rate_s);
    } else {
      q.strength_factor = 1.0;
    }
    if (flaw) q.strength_factor *= flaw[k];
    const int c = b.cls[k];
    BondForceState& st = b.state[k];
    BondStresses stress;
    const BondBreakMode mode = Law::update(in.classes[c], b.geometry_of(k), q, st, hist + static_cast<size_t>(k) * b.history_stride, stress);
    if (mode != BondBreakMode::None) {
      b.intact[k] = 0;
      b.break_t[k] = in.t_s;
      b.break_mode[k] = static_cast<int>(mode);
      b.break_x[k] = x[i] + arm_i * n[0]; b.break_y[k] = y[i] + arm_i * n[1]; b.break_z[k] = z[i] + arm_i * n[2];
      b.break_sigma[k] = stress.sigma_pa;
      b.break_tau[k] = stress.tau_pa;
      continue;
    }
    BondSet::Out& o = b.out[k];  // one record per bond: the gather reads it as one block
    for (int a = 0; a < 3; ++a) {
      o.f[a] = -st.fn * n[a] + st.ft[a];
      o.m[a] = st.mn * n[a] + st.mt[a];
    }
    o.t[0] = n[1] * st.ft[2] - n[2] * st.ft[1];
    o.t[1] = n[2] * st.ft[0] - n[0] * st.ft[2];
    o.t[2] = n[0] * st.ft[1] - n[1] * st.ft[0];
    o.overlap = ov;
  }
}

}  // namespace crushlab::sim
