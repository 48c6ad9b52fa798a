// Hertz-Mindlin's pair loop on vectors (Google Highway, dynamic dispatch: AVX-512, AVX2 or one lane,
// chosen at run time). Bit for bit the scalar loop pair_kernel<HertzMindlin>
// (pair_kernel.hpp with HertzMindlin::evaluate): each lane does the scalar code's operations in its
// order (+, -, *, /, sqrt and comparisons only, which IEEE 754 rounds the same in a lane as in a
// scalar register; no fused multiply-add: the project compiles with -ffp-contract=off), and each
// branch of the scalar code becomes a selection between the lanes' two results. So the results do not
// depend on the target, and a change of machine or of Highway's choice moves no bit
// (Sim_PairKernelVector checks every target compiled here against the scalar loop).
//
// The loop: pairs not in contact are handled one by one as the scalar loop does (their history
// dropped when the contact just ended); pairs in contact are collected, Lanes() at a time, into lane
// buffers (their particles' data gathered by index), evaluated together, and their records written
// back per pair. Pairs are independent, so the order in which they are evaluated changes nothing.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "crushlab/sim/contact/hertz_mindlin.hpp"
#include "crushlab/sim/contact/pair_kernel.hpp"
#include "crushlab/sim/vector_kernels.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/contact/hertz_mindlin_vector.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "src/engine/lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace crushlab::sim {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The lane buffers of one block of contacts: one row per quantity the evaluation reads or writes.
enum Row : int {
  kDx, kDy, kDz, kD2, kRs, kRi, kRj, kMi, kImi, kImj,
  kVxi, kVyi, kVzi, kVxj, kVyj, kVzj, kWxi, kWyi, kWzi, kWxj, kWyj, kWzj,
  kEvxi, kEvyi, kEvzi, kEwxi, kEwyi, kEwzi, kEvxj, kEvyj, kEvzj, kEwxj, kEwyj, kEwzj,
  kEstar, kGstar, kDamping, kMuS, kMuR, kExtra0, kFirst, kHx, kHy, kHz,
  kInputs,
  // outputs
  kFx = kInputs, kFy, kFz, kTx, kTy, kTz, kOverlap, kRoll, kFn, kRows
};

struct LaneBlock {
  HWY_ALIGN double row[kRows][kMaxLanes];
  int pair[kMaxLanes];
};

// Lane l of the block: contact k between particles i and j, as the scalar loop reads it.
void gather(const PairStepInput& in, int k, const PairGap& g, size_t l, LaneBlock& b) {
  const int i = g.i, j = g.j;
  double(&r)[kRows][kMaxLanes] = b.row;
  b.pair[l] = k;
  r[kDx][l] = g.dx; r[kDy][l] = g.dy; r[kDz][l] = g.dz; r[kD2][l] = g.d2; r[kRs][l] = g.rs;
  r[kRi][l] = in.radius[i]; r[kRj][l] = in.radius[j]; r[kMi][l] = in.mass[i];
  r[kImi][l] = in.inv_mass[i]; r[kImj][l] = in.inv_mass[j];
  r[kVxi][l] = in.vx[i]; r[kVyi][l] = in.vy[i]; r[kVzi][l] = in.vz[i];
  r[kVxj][l] = in.vx[j]; r[kVyj][l] = in.vy[j]; r[kVzj][l] = in.vz[j];
  r[kWxi][l] = in.wx[i]; r[kWyi][l] = in.wy[i]; r[kWzi][l] = in.wz[i];
  r[kWxj][l] = in.wx[j]; r[kWyj][l] = in.wy[j]; r[kWzj][l] = in.wz[j];
  const EndVelocity &ei = in.end[i], &ej = in.end[j];
  for (int a = 0; a < 3; ++a) {
    r[kEvxi + a][l] = ei.v[a]; r[kEwxi + a][l] = ei.w[a];
    r[kEvxj + a][l] = ej.v[a]; r[kEwxj + a][l] = ej.w[a];
  }
  const ContactCoefficients& c = in.coeffs[in.material[i] * in.nmat + in.material[j]];
  r[kEstar][l] = c.e_star_pa; r[kGstar][l] = c.g_star_pa; r[kDamping][l] = c.damping;
  r[kMuS][l] = c.mu_s; r[kMuR][l] = c.mu_r; r[kExtra0][l] = c.extra[0];
  r[kFirst][l] = in.active[k] == 0 ? 1.0 : 0.0;
  r[kHx][l] = in.hx[k]; r[kHy][l] = in.hy[k]; r[kHz][l] = in.hz[k];
}

// The block's lanes [0, n) written back as the scalar loop writes one pair.
void scatter(const PairStepInput& in, const LaneBlock& b, size_t n) {
  const double(&r)[kRows][kMaxLanes] = b.row;
  for (size_t l = 0; l < n; ++l) {
    const int k = b.pair[l];
    PairOut& o = in.out[k];
    o.f[0] = r[kFx][l]; o.f[1] = r[kFy][l]; o.f[2] = r[kFz][l];
    o.t[0] = r[kTx][l]; o.t[1] = r[kTy][l]; o.t[2] = r[kTz][l];
    o.overlap = r[kOverlap][l];
    o.fn = r[kFn][l];
    o.roll = r[kRoll][l];
    in.hx[k] = r[kHx][l]; in.hy[k] = r[kHy][l]; in.hz[k] = r[kHz][l];
    in.active[k] = 1;
  }
}

// The tangential force (HertzMindlin::evaluate's friction part) and the spring's new force, written
// to the block's history rows.
HWY_INLINE Vec3 friction(LaneBlock& b, const Vec3& n, V d, V sqrt_rd, V r_eff, V s_t, V eta_n, V fn, V un_end, V dt,
                         const Vec3& u_step, const Vec3& u_end) {
  const D dd;
  const V zero = hn::Zero(dd), one = hn::Set(dd, 1.0), half = hn::Set(dd, 0.5);
  const V g_star = hn::Load(dd, b.row[kGstar]), mu_s = hn::Load(dd, b.row[kMuS]);
  const V un_step = dot(u_step, n);
  Vec3 fs = load3(b, kHx);
  {
    const V fsn = dot(fs, n), old2 = dot(fs, fs);
    fs = {hn::Sub(fs.x, hn::Mul(fsn, n.x)), hn::Sub(fs.y, hn::Mul(fsn, n.y)), hn::Sub(fs.z, hn::Mul(fsn, n.z))};
    const V new2 = dot(fs, fs);
    V scale = hn::IfThenElse(hn::And(hn::Gt(new2, zero), hn::Gt(old2, zero)), hn::Sqrt(hn::Div(old2, new2)), one);
    const V d_last = hn::Sub(d, hn::Mul(un_step, dt));
    const auto unloading = hn::And(hn::Lt(un_step, zero), hn::Gt(d_last, zero));
    scale = hn::IfThenElse(unloading, hn::Mul(scale, hn::Div(sqrt_rd, hn::Sqrt(hn::Mul(r_eff, d_last)))), scale);
    fs = {hn::Mul(fs.x, scale), hn::Mul(fs.y, scale), hn::Mul(fs.z, scale)};
  }
  const V eta_t = hn::Mul(eta_n, hn::Load(dd, b.row[kExtra0]));
  const V mid = max_of(hn::Sub(d, hn::Mul(hn::Mul(half, un_step), dt)), zero);
  const V s_t_mid = hn::Mul(hn::Mul(hn::Set(dd, 8.0), g_star), hn::Sqrt(hn::Mul(r_eff, mid)));
  const Vec3 fs_old = fs;
  auto advance = [&](V f, V us, V na) HWY_ATTR {
    return hn::Sub(f, hn::Mul(hn::Mul(s_t_mid, hn::Sub(us, hn::Mul(un_step, na))), dt));
  };
  fs = {advance(fs.x, u_step.x, n.x), advance(fs.y, u_step.y, n.y), advance(fs.z, u_step.z, n.z)};
  auto trial = [&](V f, V ue, V na) HWY_ATTR { return hn::Sub(f, hn::Mul(eta_t, hn::Sub(ue, hn::Mul(un_end, na)))); };
  Vec3 ft{trial(fs.x, u_end.x, n.x), trial(fs.y, u_end.y, n.y), trial(fs.z, u_end.z, n.z)};
  const V ft2 = dot(ft, ft);
  const V limit = hn::Mul(mu_s, fn);
  const auto sliding = hn::Gt(ft2, hn::Mul(limit, limit));
  const V s = hn::IfThenElse(hn::Gt(ft2, zero), hn::Div(limit, hn::Sqrt(ft2)), zero);
  const V g = hn::IfThenElse(hn::And(hn::Gt(dt, zero), hn::Gt(s_t, zero)), hn::Div(eta_t, hn::Mul(s_t, dt)), zero);
  const V one_g = hn::Add(one, g);
  auto slip = [&](V& fta, V& fsa, V olda) HWY_ATTR {
    const V fta_s = hn::Mul(fta, s);
    fsa = hn::IfThenElse(sliding, hn::Div(hn::Add(fta_s, hn::Mul(g, olda)), one_g), fsa);
    fta = hn::IfThenElse(sliding, fta_s, fta);
  };
  slip(ft.x, fs.x, fs_old.x);
  slip(ft.y, fs.y, fs_old.y);
  slip(ft.z, fs.z, fs_old.z);
  // Frictionless pairs: no tangential force, no spring.
  const auto frictionless = hn::Or(hn::Le(g_star, zero), hn::Le(mu_s, zero));
  hn::Store(hn::IfThenZeroElse(frictionless, fs.x), dd, b.row[kHx]);
  hn::Store(hn::IfThenZeroElse(frictionless, fs.y), dd, b.row[kHy]);
  hn::Store(hn::IfThenZeroElse(frictionless, fs.z), dd, b.row[kHz]);
  return {hn::IfThenZeroElse(frictionless, ft.x), hn::IfThenZeroElse(frictionless, ft.y), hn::IfThenZeroElse(frictionless, ft.z)};
}

// The block's contacts evaluated together (pair_kernel<HertzMindlin>'s body, HertzMindlin::evaluate).
void evaluate(LaneBlock& b, double dt_s) {
  const D dd;
  const V zero = hn::Zero(dd), one = hn::Set(dd, 1.0), half = hn::Set(dd, 0.5), dt = hn::Set(dd, dt_s);
  auto row = [&](int r) HWY_ATTR { return hn::Load(dd, b.row[r]); };
  const V rs = row(kRs), ri = row(kRi), rj = row(kRj);
  const V dist = hn::Sqrt(row(kD2)), inv = hn::Div(one, dist);
  const Vec3 n{hn::Mul(row(kDx), inv), hn::Mul(row(kDy), inv), hn::Mul(row(kDz), inv)};
  const V ov = hn::Sub(rs, dist);
  const V arm_i = hn::Sub(ri, hn::Mul(half, ov)), arm_j = hn::Sub(rj, hn::Mul(half, ov));
  const V inv_sum = hn::Add(row(kImi), row(kImj));
  const V m_eff = hn::IfThenElse(hn::Gt(inv_sum, zero), hn::Div(one, inv_sum), row(kMi));
  const V r_eff = hn::Div(hn::Mul(ri, rj), rs);
  const Vec3 u_step = point_velocity(load3(b, kVxi), load3(b, kVxj), load3(b, kWxi), load3(b, kWxj), arm_i, arm_j, n);
  const Vec3 u_end = point_velocity(load3(b, kEvxi), load3(b, kEvxj), load3(b, kEwxi), load3(b, kEwxj), arm_i, arm_j, n);
  // HertzMindlin::evaluate, normal part.
  const V d = ov, damping = row(kDamping);
  const V sqrt_rd = hn::Sqrt(hn::Mul(r_eff, d));
  const V s_n = hn::Mul(hn::Mul(hn::Set(dd, 2.0), row(kEstar)), sqrt_rd);
  const V s_t = hn::Mul(hn::Mul(hn::Set(dd, 8.0), row(kGstar)), sqrt_rd);
  const V fn_el = hn::Mul(hn::Mul(hn::Set(dd, 2.0 / 3.0), s_n), d);
  const V un_end = dot(u_end, n);
  V eta_n = hn::IfThenElseZero(hn::Gt(damping, zero), hn::Mul(damping, hn::Sqrt(hn::Mul(s_n, m_eff))));
  const auto first = hn::And(hn::And(hn::Gt(row(kFirst), zero), hn::Gt(eta_n, zero)), hn::And(hn::Gt(un_end, zero), hn::Gt(dt, zero)));
  if (!hn::AllFalse(dd, first)) {
    const V vdt = hn::Mul(un_end, dt);
    const V dp = hn::Add(d, hn::Mul(hn::Mul(half, un_end), dt));
    const V mean = hn::Div(hn::Mul(hn::Mul(hn::Set(dd, 0.8), dp), hn::Sqrt(hn::Div(hn::Sqrt(dp), hn::Sqrt(d)))), vdt);
    eta_n = hn::IfThenElse(first, hn::Mul(eta_n, mean), eta_n);
  }
  const V damped = hn::Add(fn_el, hn::Mul(eta_n, un_end));
  const V fn = max_of(zero, damped);
  const Vec3 ft = friction(b, n, d, sqrt_rd, r_eff, s_t, eta_n, fn, un_end, dt, u_step, u_end);
  // pair_kernel's record: the force on the first particle, n x F_t, the overlap, F_n, rolling.
  const V mfn = hn::Neg(fn);
  hn::Store(hn::Add(hn::Mul(mfn, n.x), ft.x), dd, b.row[kFx]);
  hn::Store(hn::Add(hn::Mul(mfn, n.y), ft.y), dd, b.row[kFy]);
  hn::Store(hn::Add(hn::Mul(mfn, n.z), ft.z), dd, b.row[kFz]);
  hn::Store(hn::Sub(hn::Mul(n.y, ft.z), hn::Mul(n.z, ft.y)), dd, b.row[kTx]);
  hn::Store(hn::Sub(hn::Mul(n.z, ft.x), hn::Mul(n.x, ft.z)), dd, b.row[kTy]);
  hn::Store(hn::Sub(hn::Mul(n.x, ft.y), hn::Mul(n.y, ft.x)), dd, b.row[kTz]);
  hn::Store(ov, dd, b.row[kOverlap]);
  hn::Store(fn, dd, b.row[kFn]);
  hn::Store(hn::IfThenElseZero(hn::Gt(fn, zero), hn::Mul(row(kMuR), fn)), dd, b.row[kRoll]);  // RollingFrictionCDT, arm 1
}

void HertzMindlinPairs(const PairStepInput& in) {
  const D dd;
  const size_t lanes = hn::Lanes(dd);
  LaneBlock b;
  size_t n = 0;
  for (int k = in.pair_begin; k < in.pair_end; ++k) {
    PairGap g;
    if (!pair_in_contact(in, k, g)) continue;
    gather(in, k, g, n, b);
    if (++n == lanes) {
      evaluate(b, in.dt_s);
      scatter(in, b, n);
      n = 0;
    }
  }
  if (n == 0) return;
  for (size_t l = n; l < lanes; ++l)  // the last block's empty lanes repeat its first contact
    for (int row = 0; row < kInputs; ++row) b.row[row][l] = b.row[row][0];
  evaluate(b, in.dt_s);
  scatter(in, b, n);
}

}  // namespace HWY_NAMESPACE
}  // namespace crushlab::sim
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace crushlab::sim {

HWY_EXPORT(HertzMindlinPairs);

void HertzMindlin::vector_pair_kernel(const PairStepInput& in) { HWY_DYNAMIC_DISPATCH(HertzMindlinPairs)(in); }

std::vector<std::int64_t> vector_kernel_targets() { return hwy::SupportedAndGeneratedTargets(); }

}  // namespace crushlab::sim
#endif
