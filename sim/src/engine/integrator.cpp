// The step: velocity-Verlet kicks and drift, the per-particle gather of pair, bond, wall and external forces, rolling friction, the team loop.
#include "crushlab/sim/engine/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace crushlab::sim {

void Simulation::particle_forces(bool then_kick) {
  const int n = static_cast<int>(st_.size());
  const bool walls = !sc_.walls.empty();
#pragma omp for schedule(static)
  for (int i = 0; i < n; ++i) {
    double F[3] = {0, 0, 0}, T[3] = {0, 0, 0}, M = 0.0;
    const double ri = st_.radius[i];
    for (int q = pairs_.inc_offsets[i]; q < pairs_.inc_offsets[i + 1]; ++q) {
      const int e = pairs_.inc[q], k = e >> 1;
      if (!pactive_[k]) continue;
      const double sign = (e & 1) == 0 ? 1.0 : -1.0;  // force on first, reaction on second
      const PairOut& o = pout_[k];
      F[0] += sign * o.f[0]; F[1] += sign * o.f[1]; F[2] += sign * o.f[2];
      const double arm = ri - 0.5 * o.overlap;
      T[0] += arm * o.t[0]; T[1] += arm * o.t[1]; T[2] += arm * o.t[2];
      M += o.roll * arm;  // RollingFrictionCDT: mu_r F_n per unit arm, from pair_forces
    }
    for (int q = bonds_.inc_offsets[i]; q < bonds_.inc_offsets[i + 1]; ++q) {
      const int e = bonds_.inc[q], k = e >> 1;
      if (!bonds_.intact[k]) continue;
      const double sign = (e & 1) == 0 ? 1.0 : -1.0;
      const BondSet::Out& o = bonds_.out[k];
      F[0] += sign * o.f[0]; F[1] += sign * o.f[1]; F[2] += sign * o.f[2];
      const double arm = ri - 0.5 * o.overlap;
      T[0] += arm * o.t[0] + sign * o.m[0];
      T[1] += arm * o.t[1] + sign * o.m[1];
      T[2] += arm * o.t[2] + sign * o.m[2];
    }
    if (has_external_) {
      const double ramp = ext_ramp_[i] > 0.0 ? std::min(t_ / ext_ramp_[i], 1.0) : 1.0;
      F[0] += ramp * ext_x_[i]; F[1] += ramp * ext_y_[i]; F[2] += ramp * ext_z_[i];
    }
    const double m = st_.mass[i];
    st_.fx[i] = F[0] + m * g_.x(); st_.fy[i] = F[1] + m * g_.y(); st_.fz[i] = F[2] + m * g_.z();
    st_.tx[i] = T[0]; st_.ty[i] = T[1]; st_.tz[i] = T[2];
    st_.rx[i] = M;
    cur_.count[i] = walls ? wall_contacts(i, i * kMaxWallContacts, vend_[i].v, vend_[i].w) : 0;
    if (walls) {  // loading energy: the increases of the wall contacts' strain energy
      double e = 0.0;
      for (int q = 0; q < cur_.count[i]; ++q) e += cur_.energy[i * kMaxWallContacts + q];
      if (e > wall_energy_prev_[i]) wall_work_[i] += e - wall_energy_prev_[i];
      wall_energy_prev_[i] = e;
    }
    // Rolling torque: -M omega_hat (Ai et al. 2011, model A).
    M = st_.rx[i];
    const double wn = std::sqrt(st_.wx[i] * st_.wx[i] + st_.wy[i] * st_.wy[i] + st_.wz[i] * st_.wz[i]);
    const double s = wn > 0.0 ? -M / wn : 0.0;
    st_.rx[i] = s * st_.wx[i]; st_.ry[i] = s * st_.wy[i]; st_.rz[i] = s * st_.wz[i];
    if (then_kick) kick_particle(i, 0.5 * dt_);  // second half kick needs only this particle's force
  }
}

// Velocity-Verlet half kick of particle i, translation and rotation.
inline void Simulation::kick_particle(int i, double half_dt) {
  const double im = st_.inv_mass[i] * half_dt, ii = st_.inv_inertia[i] * half_dt;
  st_.vx[i] += st_.fx[i] * im; st_.vy[i] += st_.fy[i] * im; st_.vz[i] += st_.fz[i] * im;
  double w[3] = {st_.wx[i] + st_.tx[i] * ii, st_.wy[i] + st_.ty[i] * ii, st_.wz[i] + st_.tz[i] * ii};
  // Rolling friction may slow the spin down to zero within a step, never reverse it.
  const double d[3] = {st_.rx[i] * ii, st_.ry[i] * ii, st_.rz[i] * ii};
  const double dn = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (dn > 0.0) {
    const double avail = -(w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / dn;  // spin component that d opposes
    const double s = dn > avail ? std::max(avail, 0.0) / dn : 1.0;
    for (int a = 0; a < 3; ++a) w[a] += s * d[a];
  }
  st_.wx[i] = w[0]; st_.wy[i] = w[1]; st_.wz[i] = w[2];
}

// First half kick and drift; each thread records its largest displacement since the last rebuild.
void Simulation::kick_drift() {
  const int n = static_cast<int>(st_.size());
  const double half = 0.5 * dt_;
  double maxd2 = 0.0;
#pragma omp for schedule(static) nowait
  for (int i = 0; i < n; ++i) {
    kick_particle(i, half);
    // The end-of-step estimate for the contacts' dashpots: the second half kick with this force (the
    // rolling-friction torque, applied separately in the kick, is left out: a small spin excess).
    const double hm = half * st_.inv_mass[i], hi = half * st_.inv_inertia[i];
    EndVelocity& e = vend_[i];
    e.v[0] = st_.vx[i] + hm * st_.fx[i]; e.v[1] = st_.vy[i] + hm * st_.fy[i]; e.v[2] = st_.vz[i] + hm * st_.fz[i];
    e.w[0] = st_.wx[i] + hi * st_.tx[i]; e.w[1] = st_.wy[i] + hi * st_.ty[i]; e.w[2] = st_.wz[i] + hi * st_.tz[i];
    st_.x[i] += st_.vx[i] * dt_; st_.y[i] += st_.vy[i] * dt_; st_.z[i] += st_.vz[i] * dt_;
    const double dx = st_.x[i] - ref_x_[i], dy = st_.y[i] - ref_y_[i], dz = st_.z[i] - ref_z_[i];
    maxd2 = std::max(maxd2, dx * dx + dy * dy + dz * dz);
  }
  thread_max_[static_cast<size_t>(omp_get_thread_num()) * kPad] = maxd2;
}

// One step, executed by every thread of the team: three barriers (single, pair loop, particle loop).
void Simulation::step_in_team() {
  kick_drift();
#pragma omp single
  {
    t_ += dt_;
    ++steps_;
    std::swap(cur_, prev_);  // wall contacts of the last step become the history source
    move_walls();
  }
  double maxd2 = 0.0;
  for (size_t t = 0; t < thread_max_.size(); t += kPad) maxd2 = std::max(maxd2, thread_max_[t]);
  // The same decision on every thread; a moving wall's travel counts against the skin too.
  const bool stale = moving_walls_ ? std::sqrt(maxd2) + wall_shift_ > 0.5 * skin_ : maxd2 > 0.25 * skin_ * skin_;
  if (stale) rebuild();
  pair_forces();
  bond_forces();
  particle_forces(true);
  if (!probes_.empty()) {
#pragma omp single
    update_probes();
  }
}

void Simulation::run_steps(long n) {
  // Small systems run on one thread: the result is the same, the barriers are not worth it.
  const int team = st_.size() > static_cast<size_t>(kSerialBelow) ? threads_ : 1;
  thread_max_.assign(static_cast<size_t>(team) * kPad, 0.0);
  // Always a region of our own (also for one thread): orphaned work-sharing must not bind to a caller's team.
#pragma omp parallel num_threads(team)
  for (long k = 0; k < n; ++k) step_in_team();
}

}  // namespace crushlab::sim
