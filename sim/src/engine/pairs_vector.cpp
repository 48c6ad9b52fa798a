// The pair-list build's candidate scan on vectors (Google Highway, dynamic dispatch as the laws'
// loops, vector_kernels.hpp). Bit for bit PairBuilder::build's scalar scan (neighbor_list.cpp): each
// lane computes dx = x_q - x_i, ..., cut = (r_i + skin) + r_q and keeps q where
// dx dx + dy dy + dz dz < cut cut, in the scalar code's order of operations, then j > i (no fused multiply-add:
// -ffp-contract=off); the kept partners are then sorted, as there, so the order they are found in
// does not matter. The candidate arrays are padded by a vector's lanes (PairBuilder::make_grid), so
// the last, partial vector of a row loads within them and its lanes beyond the row are masked off.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "src/engine/pairs_vector.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/engine/pairs_vector.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "src/engine/lanes-inl.h"

HWY_BEFORE_NAMESPACE();
namespace crushlab::sim {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

HWY_INLINE int cell_coord(const CellView& g, double v, int a) {  // PairBuilder::coord
  const int c = static_cast<int>((v - g.lo[a]) / g.h);
  return std::clamp(c, 0, g.dims[a] - 1);
}

void FindPairs(const CellView& g, const double* x, const double* y, const double* z, const double* r, double skin, int i0, int i1,
               std::vector<int>& row, std::vector<int>& mine, int* count) {
  const D d;
  const size_t lanes = hn::Lanes(d);
  const int* dims = g.dims;
  for (int i = i0; i < i1; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i], ri = r[i] + skin;
    const V vx = hn::Set(d, xi), vy = hn::Set(d, yi), vz = hn::Set(d, zi), vr = hn::Set(d, ri);
    const int cx = cell_coord(g, xi, 0), cy = cell_coord(g, yi, 1), cz = cell_coord(g, zi, 2);
    int cnt = 0;
    for (int iz = std::max(cz - 1, 0); iz <= std::min(cz + 1, dims[2] - 1); ++iz)
      for (int iy = std::max(cy - 1, 0); iy <= std::min(cy + 1, dims[1] - 1); ++iy) {
        // Cells (ix-1 .. ix+1, iy, iz) are contiguous in the sorted arrays.
        const int row0 = (iz * dims[1] + iy) * dims[0];
        const int b = g.cell_start[row0 + std::max(cx - 1, 0)], e = g.cell_start[row0 + std::min(cx + 1, dims[0] - 1) + 1];
        if (static_cast<int>(row.size()) < cnt + (e - b)) row.resize(2 * static_cast<size_t>(cnt + e - b) + 16);
        int* rp = row.data();
        for (int q = b; q < e; q += static_cast<int>(lanes)) {
          const V dx = hn::Sub(hn::LoadU(d, g.cx + q), vx), dy = hn::Sub(hn::LoadU(d, g.cy + q), vy), dz = hn::Sub(hn::LoadU(d, g.cz + q), vz);
          const V cut = hn::Add(vr, hn::LoadU(d, g.cr + q));
          const V d2 = hn::Add(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy)), hn::Mul(dz, dz));
          const auto keep = hn::And(hn::Lt(d2, hn::Mul(cut, cut)), hn::FirstN(d, static_cast<size_t>(e - q)));
          uint8_t bits[8] = {};  // StoreMaskBits may write up to 8 bytes (Highway 1.0.3)
          hn::StoreMaskBits(d, keep, bits);
          for (size_t byte = 0; byte * 8 < lanes; ++byte)
            for (unsigned m = bits[byte]; m != 0; m &= m - 1) {  // the kept lanes, lowest first
              const int j = g.items[q + static_cast<int>(byte * 8) + __builtin_ctz(m)];
              rp[cnt] = j;
              cnt += static_cast<int>(j > i);
            }
        }
      }
    std::sort(row.begin(), row.begin() + cnt);
    count[i] = cnt;
    mine.insert(mine.end(), row.begin(), row.begin() + cnt);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace crushlab::sim
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace crushlab::sim {

HWY_EXPORT(FindPairs);

void find_pairs_vector(const CellView& g, const double* x, const double* y, const double* z, const double* r, double skin, int i0, int i1,
                       std::vector<int>& row, std::vector<int>& mine, int* count) {
  HWY_DYNAMIC_DISPATCH(FindPairs)(g, x, y, z, r, skin, i0, i1, row, mine, count);
}

}  // namespace crushlab::sim
#endif
