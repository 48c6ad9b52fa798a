// The step: velocity-Verlet kicks and drift, the per-particle gather of pair, bond, wall and external forces, rolling friction, the team loop.
#include "engine.hpp"
#include "kick_vector.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace crushlab::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

// Called by every thread of the team on the particles of its block; the caller closes it with a barrier.
void Engine::particle_forces(bool then_kick) {
  const int tid = omp_get_thread_num();
  const bool walls = !sc_.walls.empty();
  for (int i = part_[tid]; i < part_[tid + 1]; ++i) {
    double F[3] = {0, 0, 0}, T[3] = {0, 0, 0}, M = 0.0;
    const double ri = st_.radius[i];
    for (int q = pairs_.inc_offsets[i]; q < pairs_.inc_offsets[i + 1]; ++q) {
      // No test of pactive_: a pair not in contact has a zero record (PairOut), and F, T and M, which
      // start at +0 and so never hold -0, are left bit for bit as they are by adding +-0.
      const int e = pairs_.inc[q], k = e >> 1;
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
  }
  // Then, each particle on its own force alone: the rolling torque's direction and the second half
  // kick, on vectors (kick_vector.cpp) and the block's last few here.
  const int done = vector_loops_ ? finish_particles_vector(arrays(), part_[tid], part_[tid + 1], 0.5 * dt_, then_kick) : part_[tid];
  for (int i = done; i < part_[tid + 1]; ++i) {
    finish_rolling(i);
    if (then_kick) kick_particle(i, 0.5 * dt_);
  }
}

// Rolling torque: -M omega_hat (Ai et al. 2011, model A), M the magnitude the gather left in rx.
inline void Engine::finish_rolling(int i) {
  const double M = st_.rx[i];
  if (M != 0.0) {
    const double wn = std::sqrt(st_.wx[i] * st_.wx[i] + st_.wy[i] * st_.wy[i] + st_.wz[i] * st_.wz[i]);
    const double s = wn > 0.0 ? -M / wn : 0.0;
    st_.rx[i] = s * st_.wx[i]; st_.ry[i] = s * st_.wy[i]; st_.rz[i] = s * st_.wz[i];
  } else {
    st_.rx[i] = st_.ry[i] = st_.rz[i] = 0.0;  // no rolling friction on it (the kick skips a zero torque)
  }
}

ParticleArrays Engine::arrays() {
  return {st_.x.data(), st_.y.data(), st_.z.data(), st_.vx.data(), st_.vy.data(), st_.vz.data(), st_.wx.data(), st_.wy.data(), st_.wz.data(),
          st_.fx.data(), st_.fy.data(), st_.fz.data(), st_.tx.data(), st_.ty.data(), st_.tz.data(), st_.rx.data(), st_.ry.data(), st_.rz.data(),
          st_.inv_mass.data(), st_.inv_inertia.data()};
}

// Velocity-Verlet half kick of particle i, translation and rotation.
inline void Engine::kick_particle(int i, double half_dt) {
  const double im = st_.inv_mass[i] * half_dt, ii = st_.inv_inertia[i] * half_dt;
  st_.vx[i] += st_.fx[i] * im; st_.vy[i] += st_.fy[i] * im; st_.vz[i] += st_.fz[i] * im;
  double w[3] = {st_.wx[i] + st_.tx[i] * ii, st_.wy[i] + st_.ty[i] * ii, st_.wz[i] + st_.tz[i] * ii};
  // Rolling friction may slow the spin down to zero within a step, never reverse it.
  const double d[3] = {st_.rx[i] * ii, st_.ry[i] * ii, st_.rz[i] * ii};
  const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  if (d2 > 0.0) {
    const double dn = std::sqrt(d2);
    const double avail = -(w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / dn;  // spin component that d opposes
    const double s = dn > avail ? std::max(avail, 0.0) / dn : 1.0;
    for (int a = 0; a < 3; ++a) w[a] += s * d[a];
  }
  st_.wx[i] = w[0]; st_.wy[i] = w[1]; st_.wz[i] = w[2];
}

// First half kick and drift; each thread records its displacements' bounding box and largest
// displacement since the pair list was built, and its largest since the mesh candidates were found.
void Engine::kick_drift() {
  const int tid = omp_get_thread_num();
  const double half = 0.5 * dt_;
  DriftExtremes v;  // the vector loop's particles (kick_vector.cpp), the block's last few here
  v.done = part_[tid];
  if (vector_loops_)
    kick_drift_vector(arrays(), {vend_.data(), ref_x_.data(), ref_y_.data(), ref_z_.data(), mref_x_.data(), mref_y_.data(), mref_z_.data(), has_mesh_, dt_},
                      part_[tid], part_[tid + 1], v);
  double maxd2 = v.mesh_max2, pmax2 = v.pair_max2;
  double dlo[3] = {v.lo[0], v.lo[1], v.lo[2]}, dhi[3] = {v.hi[0], v.hi[1], v.hi[2]};
  for (int i = v.done; i < part_[tid + 1]; ++i) {
    kick_particle(i, half);
    // The end-of-step estimate for the contacts' dashpots: the second half kick with this force (the
    // rolling-friction torque, applied separately in the kick, is left out: a small spin excess).
    const double hm = half * st_.inv_mass[i], hi = half * st_.inv_inertia[i];
    EndVelocity& e = vend_[i];
    e.v[0] = st_.vx[i] + hm * st_.fx[i]; e.v[1] = st_.vy[i] + hm * st_.fy[i]; e.v[2] = st_.vz[i] + hm * st_.fz[i];
    e.w[0] = st_.wx[i] + hi * st_.tx[i]; e.w[1] = st_.wy[i] + hi * st_.ty[i]; e.w[2] = st_.wz[i] + hi * st_.tz[i];
    st_.x[i] += st_.vx[i] * dt_; st_.y[i] += st_.vy[i] * dt_; st_.z[i] += st_.vz[i] * dt_;
    const double d[3] = {st_.x[i] - ref_x_[i], st_.y[i] - ref_y_[i], st_.z[i] - ref_z_[i]};
    for (int a = 0; a < 3; ++a) {
      dlo[a] = std::min(dlo[a], d[a]);
      dhi[a] = std::max(dhi[a], d[a]);
    }
    pmax2 = std::max(pmax2, d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (has_mesh_) {
      const double mx = st_.x[i] - mref_x_[i], my = st_.y[i] - mref_y_[i], mz = st_.z[i] - mref_z_[i];
      maxd2 = std::max(maxd2, mx * mx + my * my + mz * mz);
    }
  }
  ThreadSlot& slot = slots_[tid];
  slot.mesh_max2 = maxd2;
  slot.pair_max2 = pmax2;
  for (int a = 0; a < 3; ++a) {
    slot.pair_lo[a] = dlo[a];
    slot.pair_hi[a] = dhi[a];
  }
}

// One step, executed by every thread of the team: three barriers (the single's, the end of the force
// phase, the end of the gather: the next step's single swaps the wall contacts the gather writes),
// more only at a neighbour rebuild. Each thread times its own work (busy_s) for the next partition.
void Engine::step_in_team() {
  double& busy = slots_[omp_get_thread_num()].busy_s;  // partition() resets it in place
  double c0 = omp_get_wtime();
  kick_drift();
  busy += omp_get_wtime() - c0;
#pragma omp single
  {
    t_ += dt_;
    ++steps_;
    std::swap(cur_, prev_);  // wall contacts of the last step become the history source
    move_walls();
  }
  // The same decisions on every thread (rebuild.cpp): the pair list is stale when both the diagonal of
  // the displacements' bounding box and twice the largest displacement exceed the skin (each bounds
  // |d_i - d_j|), the mesh candidates when a sphere moved by more than the skin relative to a mesh wall.
  double maxd2 = 0.0, pmax2 = 0.0, lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
  for (const ThreadSlot& slot : slots_) {
    maxd2 = std::max(maxd2, slot.mesh_max2);
    pmax2 = std::max(pmax2, slot.pair_max2);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], slot.pair_lo[a]);
      hi[a] = std::max(hi[a], slot.pair_hi[a]);
    }
  }
  double diag2 = 0.0;
  for (int a = 0; a < 3; ++a) diag2 += hi[a] > lo[a] ? (hi[a] - lo[a]) * (hi[a] - lo[a]) : 0.0;
  const bool pairs_stale = std::min(diag2, 4.0 * pmax2) > skin_ * skin_;
  const bool mesh_stale = has_mesh_ && std::sqrt(maxd2) + wall_shift_ > skin_;
  if (pairs_stale || mesh_stale) rebuild(pairs_stale, mesh_stale);
  c0 = omp_get_wtime();
  pair_forces();
  bond_forces();
  busy += omp_get_wtime() - c0;
#pragma omp barrier
  c0 = omp_get_wtime();
  particle_forces(true);
  busy += omp_get_wtime() - c0;
#pragma omp barrier
  if (!probes_.empty()) {
#pragma omp single
    update_probes();
  }
}

void Engine::run_steps(long n) {
  // Small systems run on one thread: the result is the same, the barriers are not worth it.
  const int team = st_.size() > static_cast<size_t>(kSerialBelow) ? threads_ : 1;
  if (team != team_) partition(team);
  // Always a region of our own (also for one thread): orphaned work-sharing must not bind to a caller's team.
#pragma omp parallel num_threads(team)
  for (long k = 0; k < n; ++k) step_in_team();
}

}  // namespace crushlab::sim
