// Sphere-sphere contacts of one step: the contact law per active pair (half list), one record per pair for the gather.
#include "crushlab/sim/engine/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "crushlab/sim/contact/rolling_friction_cdt.hpp"
#include "vector_ops.hpp"

namespace crushlab::sim {

void Simulation::pair_forces() {
  const int np = static_cast<int>(pairs_.size());
  const double* x = st_.x.data(); const double* y = st_.y.data(); const double* z = st_.z.data();
  const double* vx = st_.vx.data(); const double* vy = st_.vy.data(); const double* vz = st_.vz.data();
  const double* wx = st_.wx.data(); const double* wy = st_.wy.data(); const double* wz = st_.wz.data();
  const double* r = st_.radius.data(); const double* m = st_.mass.data(); const double* im = st_.inv_mass.data();
  const int* mat = st_.material.data();
  const int* fi = pairs_.first.data(); const int* se = pairs_.second.data();
#pragma omp for schedule(static) nowait  // the bond loop's barrier (or the one below) closes it
  for (int k = 0; k < np; ++k) {
    const int i = fi[k], j = se[k];
    const double dx = x[j] - x[i], dy = y[j] - y[i], dz = z[j] - z[i];
    const double d2 = dx * dx + dy * dy + dz * dz;
    const double rs = r[i] + r[j];
    if (d2 >= rs * rs) {
      if (pactive_[k]) {  // contact just ended: forget its history
        pactive_[k] = 0;
        hx_[k] = hy_[k] = hz_[k] = 0.0;
      }
      continue;
    }
    const double d = std::sqrt(d2), inv = 1.0 / d;
    const double n[3] = {dx * inv, dy * inv, dz * inv};
    const double ov = rs - d;
    const double arm_i = r[i] - 0.5 * ov, arm_j = r[j] - 0.5 * ov;
    // Velocity of i's contact point relative to j's: v_i - v_j + (arm_i w_i + arm_j w_j) x n.
    const double sx = arm_i * wx[i] + arm_j * wx[j], sy = arm_i * wy[i] + arm_j * wy[j], sz = arm_i * wz[i] + arm_j * wz[j];
    const double u[3] = {vx[i] - vx[j] + (sy * n[2] - sz * n[1]), vy[i] - vy[j] + (sz * n[0] - sx * n[2]),
                         vz[i] - vz[j] + (sx * n[1] - sy * n[0])};
    const double inv_sum = im[i] + im[j];
    const double r_eff = r[i] * r[j] / rs, m_eff = inv_sum > 0.0 ? 1.0 / inv_sum : m[i];
    const HertzMindlinCoefficients& c = coeff(mat[i], mat[j]);
    double h[3] = {hx_[k], hy_[k], hz_[k]};
    HertzMindlinResult res;
    HertzMindlin::evaluate(c, r_eff, m_eff, ov, n, u, dt_, h, res);
    hx_[k] = h[0]; hy_[k] = h[1]; hz_[k] = h[2];
    PairOut& o = pout_[k];  // one 64-byte record per pair: the gather reads one cache line
    for (int a = 0; a < 3; ++a) o.f[a] = -res.fn * n[a] + res.ft[a];
    double nxf[3];
    cross(n, res.ft.data(), nxf);
    // Torques: arm_i n x F_t on i, arm_j n x F_t on j (arms from the overlap in the gather).
    o.t[0] = nxf[0]; o.t[1] = nxf[1]; o.t[2] = nxf[2];
    o.overlap = ov;
    o.fn = res.fn;
    o.roll = RollingFrictionCDT::magnitude(c.mu_r, res.fn, 1.0);
    pactive_[k] = 1;
  }
}

}  // namespace crushlab::sim
