// The parallel bond's loop on vectors (Google Highway, dynamic dispatch: AVX-512, AVX2 or one lane,
// chosen at run time). Bit for bit the scalar loop bond_kernel<ParallelBond> (bond_kernel.hpp with
// ParallelBond::update): each lane does the scalar code's operations in its order (+, -, *, /, sqrt,
// comparisons; no fused multiply-add, the project compiles with -ffp-contract=off), each branch
// becomes a selection between the two results, and what IEEE 754 does not fix in a lane (the rate
// law's log10) stays scalar, per bond. Sim_BondKernelVector checks every target compiled here against
// the scalar loop.
//
// The loop: intact bonds are collected, Lanes() at a time, into lane buffers (their spheres' data
// gathered by index); their kinematics are computed together, the strength factor (rate law, flaws)
// per bond, then the increment and the failure rule together; records and breaks are written back
// per bond. Bonds are independent, so the order in which they are evaluated changes nothing.
#include <cstddef>
#include <cstdint>

#include "crushlab/sim/bond/parallel_bond.hpp"
#include "crushlab/sim/bond/bond_set.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/bond/parallel_bond_vector.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "src/engine/lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace crushlab::sim {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The lane buffers of one block of bonds: one row per quantity.
enum BondRow : int {
  kDx, kDy, kDz, kRi, kRj, kXi, kYi, kZi,
  kVxi, kVyi, kVzi, kVxj, kVyj, kVzj, kWxi, kWyi, kWzi, kWxj, kWyj, kWzj,
  kFn, kFt0, kFt1, kFt2, kMn, kMt0, kMt1, kMt2,     // the bond's force state (in/out)
  kArea, kPolar, kDisc, kSn, kSt, kSigmaC, kTauC, kRelieves, kBeta, kFlaw,
  kInputs,
  kN0 = kInputs, kN1, kN2, kU0, kU1, kU2, kOv, kArmI, kUn, kStrength,  // kinematics, strength factor
  kSigma, kTau, kMode, kOutF0, kOutF1, kOutF2, kOutT0, kOutT1, kOutT2, kOutM0, kOutM1, kOutM2, kRows
};

struct BondBlock {
  HWY_ALIGN double row[kRows][kMaxLanes];
  int bond[kMaxLanes];
};

void gather(const BondSet& b, const BondStepInput& in, int k, int beta_index, size_t l, BondBlock& blk) {
  double(&r)[kRows][kMaxLanes] = blk.row;
  const int i = b.first[k], j = b.second[k];
  blk.bond[l] = k;
  r[kDx][l] = in.x[j] - in.x[i]; r[kDy][l] = in.y[j] - in.y[i]; r[kDz][l] = in.z[j] - in.z[i];
  r[kRi][l] = in.radius[i]; r[kRj][l] = in.radius[j];
  r[kXi][l] = in.x[i]; r[kYi][l] = in.y[i]; r[kZi][l] = in.z[i];
  r[kVxi][l] = in.vx[i]; r[kVyi][l] = in.vy[i]; r[kVzi][l] = in.vz[i];
  r[kVxj][l] = in.vx[j]; r[kVyj][l] = in.vy[j]; r[kVzj][l] = in.vz[j];
  r[kWxi][l] = in.wx[i]; r[kWyi][l] = in.wy[i]; r[kWzi][l] = in.wz[i];
  r[kWxj][l] = in.wx[j]; r[kWyj][l] = in.wy[j]; r[kWzj][l] = in.wz[j];
  const BondForceState& s = b.state[k];
  r[kFn][l] = s.fn; r[kMn][l] = s.mn;
  for (int a = 0; a < 3; ++a) { r[kFt0 + a][l] = s.ft[a]; r[kMt0 + a][l] = s.mt[a]; }
  const BondGeometry& g = b.geometry_of(k);
  r[kArea][l] = g.area_m2; r[kPolar][l] = g.polar_m4; r[kDisc][l] = g.radius_m;
  const BondClass& c = in.classes[b.cls[k]];
  r[kSn][l] = c.normal_stiffness_n_m3; r[kSt][l] = c.shear_stiffness_n_m3;
  r[kSigmaC][l] = c.normal_strength_pa; r[kTauC][l] = c.shear_strength_pa;
  r[kRelieves][l] = c.compression_relieves ? 1.0 : 0.0;
  r[kBeta][l] = c.properties[static_cast<size_t>(beta_index)];
  r[kFlaw][l] = b.flaw.empty() ? 1.0 : b.flaw[k];
}

// bond_kernel's kinematics: the normal, the overlap and arm, the contact point's relative velocity
// and its normal part (the rate law's input).
void kinematics(BondBlock& b) {
  const D d;
  auto row = [&](int r) HWY_ATTR { return hn::Load(d, b.row[r]); };
  const Vec3 dv = load3(b, kDx);
  const V dist = hn::Sqrt(dot(dv, dv)), inv = hn::Div(hn::Set(d, 1.0), dist);
  const Vec3 n{hn::Mul(dv.x, inv), hn::Mul(dv.y, inv), hn::Mul(dv.z, inv)};
  const V ri = row(kRi), rj = row(kRj), half = hn::Set(d, 0.5);
  const V ov = hn::Sub(hn::Add(ri, rj), dist);
  const V arm_i = hn::Sub(ri, hn::Mul(half, ov)), arm_j = hn::Sub(rj, hn::Mul(half, ov));
  const Vec3 wi = load3(b, kWxi), wj = load3(b, kWxj), vi = load3(b, kVxi), vj = load3(b, kVxj);
  const Vec3 u = point_velocity(vi, vj, wi, wj, arm_i, arm_j, n);
  store3(n, b, kN0);
  store3(u, b, kU0);
  hn::Store(ov, d, b.row[kOv]);
  hn::Store(arm_i, d, b.row[kArmI]);
  hn::Store(dot(u, n), d, b.row[kUn]);
}

// ParallelBond::carry: v turned into the plane normal to n, rotated by `twist` about n, its length kept.
HWY_INLINE Vec3 carry(const Vec3& v, const Vec3& n, V twist) {
  const D d;
  const V zero = hn::Zero(d);
  const V old2 = dot(v, v), vn = dot(v, n);
  Vec3 p{hn::Sub(v.x, hn::Mul(vn, n.x)), hn::Sub(v.y, hn::Mul(vn, n.y)), hn::Sub(v.z, hn::Mul(vn, n.z))};
  const Vec3 nxp = cross(n, p);
  p = {hn::Add(p.x, hn::Mul(twist, nxp.x)), hn::Add(p.y, hn::Mul(twist, nxp.y)), hn::Add(p.z, hn::Mul(twist, nxp.z))};
  const V new2 = dot(p, p);
  const V s = hn::IfThenElse(hn::Gt(new2, zero), hn::Sqrt(hn::Div(old2, new2)), zero);
  const auto held = hn::Eq(old2, zero);  // a zero vector stays as it is
  return {hn::IfThenElse(held, v.x, hn::Mul(p.x, s)), hn::IfThenElse(held, v.y, hn::Mul(p.y, s)),
          hn::IfThenElse(held, v.z, hn::Mul(p.z, s))};
}

// ParallelBond::update: the increment (eqs. 5-8), the stresses and the failure rule (eq. 9), and
// bond_kernel's record.
void update(BondBlock& b, double dt_s) {
  const D d;
  auto row = [&](int r) HWY_ATTR { return hn::Load(d, b.row[r]); };
  const V zero = hn::Zero(d), half = hn::Set(d, 0.5), dt = hn::Set(d, dt_s);
  const Vec3 n = load3(b, kN0), u = load3(b, kU0), wi = load3(b, kWxi), wj = load3(b, kWxj);
  const Vec3 w_rel{hn::Sub(wi.x, wj.x), hn::Sub(wi.y, wj.y), hn::Sub(wi.z, wj.z)};
  const Vec3 w_mean{hn::Mul(half, hn::Add(wi.x, wj.x)), hn::Mul(half, hn::Add(wi.y, wj.y)), hn::Mul(half, hn::Add(wi.z, wj.z))};
  const V a = row(kArea), j = row(kPolar), kn = row(kSn), kt = row(kSt);
  const V twist = hn::Mul(dot(w_mean, n), dt);
  Vec3 ft = carry(load3(b, kFt0), n, twist), mt = carry(load3(b, kMt0), n, twist);
  const V un = row(kUn), wn = dot(w_rel, n);
  const V fn = hn::Add(row(kFn), hn::Mul(hn::Mul(hn::Mul(kn, a), un), dt));  // eq. 5
  const V kta = hn::Mul(kt, a), knj = hn::Mul(hn::Mul(kn, half), j);
  auto shear = [&](V f, V ua, V na) HWY_ATTR { return hn::Sub(f, hn::Mul(hn::Mul(kta, hn::Sub(ua, hn::Mul(un, na))), dt)); };
  auto bend = [&](V m, V wa, V na) HWY_ATTR { return hn::Sub(m, hn::Mul(hn::Mul(knj, hn::Sub(wa, hn::Mul(wn, na))), dt)); };
  ft = {shear(ft.x, u.x, n.x), shear(ft.y, u.y, n.y), shear(ft.z, u.z, n.z)};        // eq. 6
  mt = {bend(mt.x, w_rel.x, n.x), bend(mt.y, w_rel.y, n.y), bend(mt.z, w_rel.z, n.z)};  // eq. 8
  const V mn = hn::Sub(row(kMn), hn::Mul(hn::Mul(hn::Mul(kt, j), wn), dt));           // eq. 7
  hn::Store(fn, d, b.row[kFn]);
  store3(ft, b, kFt0);
  hn::Store(mn, d, b.row[kMn]);
  store3(mt, b, kMt0);
  // Eq. 9.
  const V rb = row(kDisc);
  const V ftl = hn::Sqrt(dot(ft, ft)), mtl = hn::Sqrt(dot(mt, mt));
  const V tension = hn::Div(hn::Neg(fn), a);
  const V normal = hn::IfThenElse(hn::Gt(row(kRelieves), zero), tension, hn::IfThenElse(hn::Lt(tension, zero), zero, tension));
  const V sigma = hn::Add(normal, hn::Mul(row(kBeta), hn::Div(hn::Mul(hn::Mul(hn::Set(d, 2.0), mtl), rb), j)));
  const V tau = hn::Add(hn::Div(ftl, a), hn::Div(hn::Mul(hn::Abs(mn), rb), j));
  const V sf = row(kStrength);
  const auto tb = hn::Gt(sigma, hn::Mul(row(kSigmaC), sf));
  const auto st = hn::Gt(tau, hn::Mul(row(kTauC), sf));
  const V mode = hn::IfThenElse(tb, hn::Set(d, 1.0), hn::IfThenElseZero(st, hn::Set(d, 2.0)));
  hn::Store(sigma, d, b.row[kSigma]);
  hn::Store(tau, d, b.row[kTau]);
  hn::Store(mode, d, b.row[kMode]);
  // The record (bond_kernel): force and moment on the first sphere, n x F_t.
  const V mfn = hn::Neg(fn);
  store3({hn::Add(hn::Mul(mfn, n.x), ft.x), hn::Add(hn::Mul(mfn, n.y), ft.y), hn::Add(hn::Mul(mfn, n.z), ft.z)}, b, kOutF0);
  store3({hn::Add(hn::Mul(mn, n.x), mt.x), hn::Add(hn::Mul(mn, n.y), mt.y), hn::Add(hn::Mul(mn, n.z), mt.z)}, b, kOutM0);
  store3(cross(n, ft), b, kOutT0);
}

// bond_kernel's strength factor, per bond: the rate law (its log10 is not a lane operation) on the
// averaged normal strain rate, times the bond's flaw.
void strength(BondSet& s, const BondStepInput& in, double rate_alpha, BondBlock& b, size_t n) {
  double(&r)[kRows][kMaxLanes] = b.row;
  for (size_t l = 0; l < n; ++l) {
    double f = 1.0;
    if (in.rate->on) {
      double rate_s = r[kUn][l] / (r[kRi][l] + r[kRj][l]);
      if (!s.rate_avg.empty()) rate_s = s.rate_avg[b.bond[l]] += rate_alpha * (rate_s - s.rate_avg[b.bond[l]]);
      f = rate_strength_factor(*in.rate, rate_s);
    }
    if (!s.flaw.empty()) f *= r[kFlaw][l];
    r[kStrength][l] = f;
  }
}

void scatter(BondSet& s, const BondStepInput& in, const BondBlock& b, size_t n) {
  const double(&r)[kRows][kMaxLanes] = b.row;
  for (size_t l = 0; l < n; ++l) {
    const int k = b.bond[l];
    BondForceState& st = s.state[k];
    st.fn = r[kFn][l]; st.mn = r[kMn][l];
    for (int a = 0; a < 3; ++a) { st.ft[a] = r[kFt0 + a][l]; st.mt[a] = r[kMt0 + a][l]; }
    const int mode = static_cast<int>(r[kMode][l]);
    if (mode != 0) {
      s.intact[k] = 0;
      s.break_t[k] = in.t_s;
      s.break_mode[k] = mode;
      const double arm = r[kArmI][l];
      s.break_x[k] = r[kXi][l] + arm * r[kN0][l]; s.break_y[k] = r[kYi][l] + arm * r[kN1][l]; s.break_z[k] = r[kZi][l] + arm * r[kN2][l];
      s.break_sigma[k] = r[kSigma][l];
      s.break_tau[k] = r[kTau][l];
      continue;
    }
    BondSet::Out& o = s.out[k];
    for (int a = 0; a < 3; ++a) { o.f[a] = r[kOutF0 + a][l]; o.m[a] = r[kOutM0 + a][l]; o.t[a] = r[kOutT0 + a][l]; }
    o.overlap = r[kOv][l];
  }
}

void run_block(BondSet& s, const BondStepInput& in, double rate_alpha, BondBlock& b, size_t n) {
  kinematics(b);
  strength(s, in, rate_alpha, b, n);
  update(b, in.dt_s);
  scatter(s, in, b, n);
}

void ParallelBonds(BondSet& s, const BondStepInput& in, int k0, int k1) {
  const D d;
  const size_t lanes = hn::Lanes(d);
  const int beta_index = property_index(ParallelBond::kProperties, "moment_contribution");
  const double rate_alpha = s.rate_avg.empty() ? 1.0 : std::min(1.0, in.dt_s / in.rate->averaging_time_s);
  BondBlock b;
  size_t n = 0;
  for (int k = k0; k < k1; ++k) {
    if (!s.intact[k]) continue;
    gather(s, in, k, beta_index, n, b);
    if (++n == lanes) {
      run_block(s, in, rate_alpha, b, n);
      n = 0;
    }
  }
  if (n == 0) return;
  for (size_t l = n; l < lanes; ++l)  // the last block's empty lanes repeat its first bond
    for (int row = 0; row < kInputs; ++row) b.row[row][l] = b.row[row][0];
  run_block(s, in, rate_alpha, b, n);
}

}  // namespace HWY_NAMESPACE
}  // namespace crushlab::sim
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace crushlab::sim {

HWY_EXPORT(ParallelBonds);

void ParallelBond::vector_kernel(BondSet& b, const BondStepInput& in, int k0, int k1) { HWY_DYNAMIC_DISPATCH(ParallelBonds)(b, in, k0, k1); }

}  // namespace crushlab::sim
#endif
