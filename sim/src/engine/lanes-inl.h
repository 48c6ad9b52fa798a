// What the vector loops share (Google Highway, included once per target by each loop's file): lane
// buffers' width, 3-vectors of lanes and the operations on them, each in the scalar code's order
// (a.x b.x + a.y b.y + a.z b.z, left to right), so that a lane gives the scalar code's bits.
// Highway's per-target include guard: the file is read again for every target.
#if defined(CRUSHLAB_SIM_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef CRUSHLAB_SIM_LANES_INL_H_
#undef CRUSHLAB_SIM_LANES_INL_H_
#else
#define CRUSHLAB_SIM_LANES_INL_H_
#endif

#include <cstddef>

#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace crushlab::sim {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

constexpr size_t kMaxLanes = HWY_MAX_BYTES / sizeof(double);  // a lane buffer's row
using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;

struct Vec3 {
  V x, y, z;
};
HWY_INLINE V dot(const Vec3& a, const Vec3& b) {
  return hn::Add(hn::Add(hn::Mul(a.x, b.x), hn::Mul(a.y, b.y)), hn::Mul(a.z, b.z));
}
HWY_INLINE Vec3 cross(const Vec3& a, const Vec3& b) {
  return {hn::Sub(hn::Mul(a.y, b.z), hn::Mul(a.z, b.y)), hn::Sub(hn::Mul(a.z, b.x), hn::Mul(a.x, b.z)),
          hn::Sub(hn::Mul(a.x, b.y), hn::Mul(a.y, b.x))};
}
// Rows row, row + 1, row + 2 of a block's lane buffers (double row[...][kMaxLanes]).
template <class Block>
HWY_INLINE Vec3 load3(const Block& b, int row) {
  const D d;
  return {hn::Load(d, b.row[row]), hn::Load(d, b.row[row + 1]), hn::Load(d, b.row[row + 2])};
}
template <class Block>
HWY_INLINE void store3(const Vec3& v, Block& b, int row) {
  const D d;
  hn::Store(v.x, d, b.row[row]);
  hn::Store(v.y, d, b.row[row + 1]);
  hn::Store(v.z, d, b.row[row + 2]);
}
// The velocity of a's contact point relative to b's, u = v_a - v_b + s x n with s = arm_a w_a + arm_b w_b
// (contact_point_velocity with lever 1; bond_kernel's q.u).
HWY_INLINE Vec3 point_velocity(const Vec3& va, const Vec3& vb, const Vec3& wa, const Vec3& wb, V arm_a, V arm_b, const Vec3& n) {
  const Vec3 s{hn::Add(hn::Mul(arm_a, wa.x), hn::Mul(arm_b, wb.x)), hn::Add(hn::Mul(arm_a, wa.y), hn::Mul(arm_b, wb.y)),
               hn::Add(hn::Mul(arm_a, wa.z), hn::Mul(arm_b, wb.z))};
  const Vec3 sxn = cross(s, n);
  return {hn::Add(hn::Sub(va.x, vb.x), sxn.x), hn::Add(hn::Sub(va.y, vb.y), sxn.y), hn::Add(hn::Sub(va.z, vb.z), sxn.z)};
}
// std::max(a, b) as the scalar code has it: (a < b) ? b : a.
HWY_INLINE V max_of(V a, V b) { return hn::IfThenElse(hn::Lt(a, b), b, a); }

}  // namespace HWY_NAMESPACE
}  // namespace crushlab::sim
HWY_AFTER_NAMESPACE();

#endif  // CRUSHLAB_SIM_LANES_INL_H_
