// The step's per-particle loops on vectors (Google Highway, dynamic dispatch as the laws' loops,
// vector_kernels.hpp): the first half kick and drift with the skin tests' extremes (kick_drift), and
// the rolling torque's direction with the second half kick (after the gather). Bit for bit the scalar
// code of integrator.cpp (Engine::kick_particle and the loops around it): each lane does its
// operations in its order (+, -, *, /, sqrt and comparisons, no fused multiply-add: the project
// compiles with -ffp-contract=off), each branch a selection between the lanes' two results. Particles
// are independent; the extremes (min/max) do not depend on the order they are taken in, except for
// the sign of a zero, which the skin tests square away. A block's last particles short of a full
// vector go through the scalar code. Sim_KickVector checks every compiled target against it.
#include <algorithm>
#include <cstddef>

#include "src/engine/kick_vector.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/engine/kick_vector.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "src/engine/lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace crushlab::sim {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

struct Lanes3 {
  Vec3 v, w;
};

HWY_INLINE Vec3 load_at(const double* x, const double* y, const double* z, size_t i) {
  const D d;
  return {hn::LoadU(d, x + i), hn::LoadU(d, y + i), hn::LoadU(d, z + i)};
}
HWY_INLINE void store_at(const Vec3& v, double* x, double* y, double* z, size_t i) {
  const D d;
  hn::StoreU(v.x, d, x + i);
  hn::StoreU(v.y, d, y + i);
  hn::StoreU(v.z, d, z + i);
}

// kick_particle on the lanes at i: the velocity and the spin after a half kick (rolling friction may
// slow the spin down to zero within it, never reverse it).
HWY_INLINE Lanes3 kick(const ParticleArrays& a, size_t i, V half_dt) {
  const D d;
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
  const V im = hn::Mul(hn::LoadU(d, a.inv_mass + i), half_dt), ii = hn::Mul(hn::LoadU(d, a.inv_inertia + i), half_dt);
  const Vec3 v = load_at(a.vx, a.vy, a.vz, i), f = load_at(a.fx, a.fy, a.fz, i);
  const Vec3 w0 = load_at(a.wx, a.wy, a.wz, i), t = load_at(a.tx, a.ty, a.tz, i), r = load_at(a.rx, a.ry, a.rz, i);
  const Vec3 v1{hn::Add(v.x, hn::Mul(f.x, im)), hn::Add(v.y, hn::Mul(f.y, im)), hn::Add(v.z, hn::Mul(f.z, im))};
  const Vec3 w{hn::Add(w0.x, hn::Mul(t.x, ii)), hn::Add(w0.y, hn::Mul(t.y, ii)), hn::Add(w0.z, hn::Mul(t.z, ii))};
  const Vec3 dd{hn::Mul(r.x, ii), hn::Mul(r.y, ii), hn::Mul(r.z, ii)};
  const V d2 = dot(dd, dd);
  const auto rolls = hn::Gt(d2, zero);
  const V dn = hn::Sqrt(d2);
  const V avail = hn::Div(hn::Neg(dot(w, dd)), dn);
  const V s = hn::IfThenElse(hn::Gt(dn, avail), hn::Div(max_of(avail, zero), dn), one);
  auto slow = [&](V wa, V da) HWY_ATTR { return hn::IfThenElse(rolls, hn::Add(wa, hn::Mul(s, da)), wa); };
  return {v1, {slow(w.x, dd.x), slow(w.y, dd.y), slow(w.z, dd.z)}};
}

void KickDrift(const ParticleArrays& a, const DriftInput& in, int begin, int end, DriftExtremes& out) {
  const D d;
  const size_t lanes = hn::Lanes(d);
  const V half = hn::Set(d, 0.5 * in.dt_s), dt = hn::Set(d, in.dt_s), inf = hn::Set(d, kDriftInf);
  V lo[3] = {inf, inf, inf}, hi[3] = {hn::Neg(inf), hn::Neg(inf), hn::Neg(inf)}, pmax2 = hn::Zero(d), maxd2 = hn::Zero(d);
  HWY_ALIGN double row[6][kMaxLanes];
  size_t i = static_cast<size_t>(begin);
  for (; i + lanes <= static_cast<size_t>(end); i += lanes) {
    const Lanes3 k = kick(a, i, half);
    store_at(k.v, a.vx, a.vy, a.vz, i);
    store_at(k.w, a.wx, a.wy, a.wz, i);
    // The end-of-step estimate for the contacts' dashpots (integrator.cpp, kick_drift).
    const V hm = hn::Mul(half, hn::LoadU(d, a.inv_mass + i)), hii = hn::Mul(half, hn::LoadU(d, a.inv_inertia + i));
    const Vec3 f = load_at(a.fx, a.fy, a.fz, i), t = load_at(a.tx, a.ty, a.tz, i);
    hn::Store(hn::Add(k.v.x, hn::Mul(hm, f.x)), d, row[0]);
    hn::Store(hn::Add(k.v.y, hn::Mul(hm, f.y)), d, row[1]);
    hn::Store(hn::Add(k.v.z, hn::Mul(hm, f.z)), d, row[2]);
    hn::Store(hn::Add(k.w.x, hn::Mul(hii, t.x)), d, row[3]);
    hn::Store(hn::Add(k.w.y, hn::Mul(hii, t.y)), d, row[4]);
    hn::Store(hn::Add(k.w.z, hn::Mul(hii, t.z)), d, row[5]);
    for (size_t l = 0; l < lanes; ++l) {
      EndVelocity& e = in.vend[i + l];
      e.v[0] = row[0][l]; e.v[1] = row[1][l]; e.v[2] = row[2][l];
      e.w[0] = row[3][l]; e.w[1] = row[4][l]; e.w[2] = row[5][l];
    }
    const Vec3 x0 = load_at(a.x, a.y, a.z, i);
    const Vec3 x{hn::Add(x0.x, hn::Mul(k.v.x, dt)), hn::Add(x0.y, hn::Mul(k.v.y, dt)), hn::Add(x0.z, hn::Mul(k.v.z, dt))};
    store_at(x, a.x, a.y, a.z, i);
    const Vec3 ref = load_at(in.ref_x, in.ref_y, in.ref_z, i);
    const V dv[3] = {hn::Sub(x.x, ref.x), hn::Sub(x.y, ref.y), hn::Sub(x.z, ref.z)};
    for (int c = 0; c < 3; ++c) {
      lo[c] = hn::IfThenElse(hn::Lt(dv[c], lo[c]), dv[c], lo[c]);  // std::min(lo, d)
      hi[c] = max_of(hi[c], dv[c]);                                  // std::max(hi, d)
    }
    pmax2 = max_of(pmax2, hn::Add(hn::Add(hn::Mul(dv[0], dv[0]), hn::Mul(dv[1], dv[1])), hn::Mul(dv[2], dv[2])));
    if (in.has_mesh) {
      const Vec3 m = load_at(in.mref_x, in.mref_y, in.mref_z, i);
      const Vec3 md{hn::Sub(x.x, m.x), hn::Sub(x.y, m.y), hn::Sub(x.z, m.z)};
      maxd2 = max_of(maxd2, dot(md, md));
    }
  }
  for (int c = 0; c < 3; ++c) {
    hn::Store(lo[c], d, row[c]);
    hn::Store(hi[c], d, row[3 + c]);
    for (size_t l = 0; l < lanes; ++l) {
      out.lo[c] = std::min(out.lo[c], row[c][l]);
      out.hi[c] = std::max(out.hi[c], row[3 + c][l]);
    }
  }
  hn::Store(pmax2, d, row[0]);
  hn::Store(maxd2, d, row[1]);
  for (size_t l = 0; l < lanes; ++l) out.pair_max2 = std::max(out.pair_max2, row[0][l]), out.mesh_max2 = std::max(out.mesh_max2, row[1][l]);
  out.done = static_cast<int>(i);
}

void FinishParticles(const ParticleArrays& a, int begin, int end, double half_dt_s, bool then_kick, int& done) {
  const D d;
  const size_t lanes = hn::Lanes(d);
  const V zero = hn::Zero(d), half = hn::Set(d, half_dt_s);
  size_t i = static_cast<size_t>(begin);
  for (; i + lanes <= static_cast<size_t>(end); i += lanes) {
    // Rolling torque: -M omega_hat (Ai et al. 2011, model A); none where M is zero.
    const V m = hn::LoadU(d, a.rx + i);
    const Vec3 w = load_at(a.wx, a.wy, a.wz, i);
    const V wn = hn::Sqrt(dot(w, w));
    const V s = hn::IfThenElseZero(hn::Gt(wn, zero), hn::Div(hn::Neg(m), wn));
    const auto rolls = hn::Not(hn::Eq(m, zero));  // M != 0 as C++ has it: true for NaN (x86's Ne is ordered)
    const Vec3 r{hn::IfThenElseZero(rolls, hn::Mul(s, w.x)), hn::IfThenElseZero(rolls, hn::Mul(s, w.y)), hn::IfThenElseZero(rolls, hn::Mul(s, w.z))};
    store_at(r, a.rx, a.ry, a.rz, i);
    if (!then_kick) continue;
    const Lanes3 k = kick(a, i, half);
    store_at(k.v, a.vx, a.vy, a.vz, i);
    store_at(k.w, a.wx, a.wy, a.wz, i);
  }
  done = static_cast<int>(i);
}

}  // namespace HWY_NAMESPACE
}  // namespace crushlab::sim
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace crushlab::sim {

HWY_EXPORT(KickDrift);
HWY_EXPORT(FinishParticles);

void kick_drift_vector(const ParticleArrays& a, const DriftInput& in, int begin, int end, DriftExtremes& out) {
  HWY_DYNAMIC_DISPATCH(KickDrift)(a, in, begin, end, out);
}

int finish_particles_vector(const ParticleArrays& a, int begin, int end, double half_dt_s, bool then_kick) {
  int done = begin;
  HWY_DYNAMIC_DISPATCH(FinishParticles)(a, begin, end, half_dt_s, then_kick, done);
  return done;
}

}  // namespace crushlab::sim
#endif
