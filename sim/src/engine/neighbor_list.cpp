#include "crushlab/sim/engine/neighbor_list.hpp"

#include "src/engine/pairs_vector.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace crushlab::sim {

int PairTopology::find(int i, int j) const {
  if (i > j) std::swap(i, j);
  if (i < 0 || i + 1 >= static_cast<int>(row_offsets.size())) return -1;
  auto b = second.begin() + row_offsets[i], e = second.begin() + row_offsets[i + 1];
  auto it = std::lower_bound(b, e, j);
  return (it != e && *it == j) ? static_cast<int>(it - second.begin()) : -1;
}

namespace {

constexpr size_t kScanPad = 16;  // >= the widest vector's lanes of doubles (AVX-512: 8)

// Cells of side `cell` over [lo, hi] per axis; the side grows by 1.25x until there are at most
// max_cells (a sparse set never allocates a huge empty grid). Returns the side.
template <class Lo, class Hi>
double grid_dims(const Lo& lo, const Hi& hi, double cell, double max_cells, int dims[3]) {
  for (;;) {
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
      dims[a] = std::max(1, static_cast<int>(std::floor((hi[a] - lo[a]) / cell)) + 1);
      total *= dims[a];
    }
    if (total <= max_cells) return cell;
    cell *= 1.25;
  }
}

}  // namespace

int PairBuilder::coord(double v, int a) const {
  const int c = static_cast<int>((v - lo_[a]) / h_);
  return std::clamp(c, 0, dims_[a] - 1);
}

void PairBuilder::make_grid(const double* x, const double* y, const double* z, const double* r, int n, double cell) {
  double hi[3];
  lo_[0] = lo_[1] = lo_[2] = std::numeric_limits<double>::infinity();
  hi[0] = hi[1] = hi[2] = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double p[3] = {x[i], y[i], z[i]};
    for (int a = 0; a < 3; ++a) {
      lo_[a] = std::min(lo_[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  // Keep the cell count O(N) when particles spread out: enlarge cells rather than allocate empty ones.
  h_ = grid_dims(lo_, hi, cell, 8.0 * n + 64.0, dims_);
  const int ncell = dims_[0] * dims_[1] * dims_[2];
  count_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  for (int i = 0; i < n; ++i) {
    count_[i] = (coord(z[i], 2) * dims_[1] + coord(y[i], 1)) * dims_[0] + coord(x[i], 0);  // cell of i, for now
    ++cell_start_[count_[i] + 1];
  }
  for (int c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  // Padded by a vector's lanes: the vector scan's last load of a row stays within them (pairs_vector.cpp).
  const size_t padded = static_cast<size_t>(n) + kScanPad;
  items_.resize(padded);
  cx_.resize(padded); cy_.resize(padded); cz_.resize(padded); cr_.resize(padded);
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < n; ++i) {
    const int q = fill[count_[i]]++;
    items_[q] = i;
    cx_[q] = x[i]; cy_[q] = y[i]; cz_[q] = z[i]; cr_[q] = r[i];
  }
}

void PairBuilder::build(const double* x, const double* y, const double* z, const double* r, int n, double skin,
                        PairTopology& out) {
#pragma omp single
  {
    double rmax = 0.0;
    for (int i = 0; i < n; ++i) rmax = std::max(rmax, r[i]);
    make_grid(x, y, z, r, n, 2.0 * rmax + skin);
    const size_t nt = static_cast<size_t>(omp_get_num_threads());
    blocks_.resize(nt);
    scratch_.resize(nt);
  }
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const int i0 = static_cast<int>(static_cast<long>(n) * t / nt), i1 = static_cast<int>(static_cast<long>(n) * (t + 1) / nt);
    std::vector<int>& mine = blocks_[t];
    std::vector<int>& row = scratch_[t];
    mine.clear();
    if (vector_scan_)
      find_pairs_vector({cx_.data(), cy_.data(), cz_.data(), cr_.data(), items_.data(), cell_start_.data(), dims_, lo_, h_}, x, y, z, r, skin, i0, i1, row,
                        mine, count_.data());
    for (int i = vector_scan_ ? i1 : i0; i < i1; ++i) {
      const double xi = x[i], yi = y[i], zi = z[i], ri = r[i] + skin;
      const int cx = coord(xi, 0), cy = coord(yi, 1), cz = coord(zi, 2);
      int cnt = 0;
      for (int iz = std::max(cz - 1, 0); iz <= std::min(cz + 1, dims_[2] - 1); ++iz)
        for (int iy = std::max(cy - 1, 0); iy <= std::min(cy + 1, dims_[1] - 1); ++iy) {
          // Cells (ix-1 .. ix+1, iy, iz) are contiguous in the sorted arrays.
          const int row0 = (iz * dims_[1] + iy) * dims_[0];
          const int b = cell_start_[row0 + std::max(cx - 1, 0)], e = cell_start_[row0 + std::min(cx + 1, dims_[0] - 1) + 1];
          if (static_cast<int>(row.size()) < cnt + (e - b)) row.resize(2 * static_cast<size_t>(cnt + e - b) + 16);
          int* rp = row.data();
          for (int q = b; q < e; ++q) {  // branch-free: write always, keep if j > i and close enough
            const double dx = cx_[q] - xi, dy = cy_[q] - yi, dz = cz_[q] - zi, cut = ri + cr_[q];
            const int j = items_[q];
            rp[cnt] = j;
            cnt += static_cast<int>((j > i) & (dx * dx + dy * dy + dz * dz < cut * cut));
          }
        }
      std::sort(row.begin(), row.begin() + cnt);
      count_[i] = cnt;
      mine.insert(mine.end(), row.begin(), row.begin() + cnt);
    }
  }
#pragma omp barrier
#pragma omp single
  {
    out.row_offsets.assign(n + 1, 0);
    for (int i = 0; i < n; ++i) out.row_offsets[i + 1] = out.row_offsets[i] + count_[i];
    const int np = out.row_offsets[n];
    out.first.resize(np);
    out.second.clear();
    out.second.reserve(np);
    for (auto& b : blocks_) out.second.insert(out.second.end(), b.begin(), b.end());
    for (int i = 0; i < n; ++i) std::fill(out.first.begin() + out.row_offsets[i], out.first.begin() + out.row_offsets[i + 1], i);
    // Incidence: for each particle its pairs in ascending pair index.
    out.inc_offsets.assign(n + 1, 0);
    for (int k = 0; k < np; ++k) {
      ++out.inc_offsets[out.first[k] + 1];
      ++out.inc_offsets[out.second[k] + 1];
    }
    for (int i = 0; i < n; ++i) out.inc_offsets[i + 1] += out.inc_offsets[i];
    out.inc.resize(2 * static_cast<size_t>(np));
    std::vector<int>& fill = count_;  // reuse as cursor
    std::copy(out.inc_offsets.begin(), out.inc_offsets.end() - 1, fill.begin());
    for (int k = 0; k < np; ++k) {
      out.inc[fill[out.first[k]]++] = 2 * k;
      out.inc[fill[out.second[k]]++] = 2 * k + 1;
    }
  }
}

void build_pairs(const double* x, const double* y, const double* z, const double* r, int n, double skin,
                 int threads, PairTopology& out) {
  PairBuilder b;
#pragma omp parallel num_threads(std::max(1, threads))  // a region of our own, nested or not
  b.build(x, y, z, r, n, skin, out);
}

MeshGrid::MeshGrid(const TriangleMesh& mesh, double cell_m) {
  const Eigen::Vector3d lo = mesh.bbox_min(), hi = mesh.bbox_max();
  origin_ = lo;
  cell_ = grid_dims(lo, hi, cell_m, 4.0e6, dims_);
  auto cells_of = [&](const std::array<int, 3>& t, int lo_c[3], int hi_c[3]) {
    for (int a = 0; a < 3; ++a) {
      const double mn = std::min({mesh.vertices[t[0]][a], mesh.vertices[t[1]][a], mesh.vertices[t[2]][a]});
      const double mx = std::max({mesh.vertices[t[0]][a], mesh.vertices[t[1]][a], mesh.vertices[t[2]][a]});
      lo_c[a] = std::clamp(static_cast<int>((mn - origin_[a]) / cell_), 0, dims_[a] - 1);
      hi_c[a] = std::clamp(static_cast<int>((mx - origin_[a]) / cell_), 0, dims_[a] - 1);
    }
  };
  const int ncell = dims_[0] * dims_[1] * dims_[2];
  cell_start_.assign(ncell + 1, 0);
  int lo_c[3], hi_c[3];
  for (const auto& t : mesh.triangles) {
    cells_of(t, lo_c, hi_c);
    for (int iz = lo_c[2]; iz <= hi_c[2]; ++iz)
      for (int iy = lo_c[1]; iy <= hi_c[1]; ++iy)
        for (int ix = lo_c[0]; ix <= hi_c[0]; ++ix) ++cell_start_[(iz * dims_[1] + iy) * dims_[0] + ix + 1];
  }
  for (int c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_tris_.resize(cell_start_.back());
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (int ti = 0; ti < static_cast<int>(mesh.triangles.size()); ++ti) {
    cells_of(mesh.triangles[ti], lo_c, hi_c);
    for (int iz = lo_c[2]; iz <= hi_c[2]; ++iz)
      for (int iy = lo_c[1]; iy <= hi_c[1]; ++iy)
        for (int ix = lo_c[0]; ix <= hi_c[0]; ++ix) cell_tris_[fill[(iz * dims_[1] + iy) * dims_[0] + ix]++] = ti;
  }
}

void MeshGrid::query(const TriangleMesh& mesh, const Eigen::Vector3d& p, double reach, std::vector<int>& out) const {
  int lo_c[3], hi_c[3];
  for (int a = 0; a < 3; ++a) {
    const double mn = (p[a] - reach - origin_[a]) / cell_, mx = (p[a] + reach - origin_[a]) / cell_;
    if (mx < 0.0 || mn >= dims_[a]) return;  // outside the mesh's grid
    lo_c[a] = std::clamp(static_cast<int>(std::floor(mn)), 0, dims_[a] - 1);
    hi_c[a] = std::clamp(static_cast<int>(std::floor(mx)), 0, dims_[a] - 1);
  }
  const size_t first = out.size();
  for (int iz = lo_c[2]; iz <= hi_c[2]; ++iz)
    for (int iy = lo_c[1]; iy <= hi_c[1]; ++iy)
      for (int ix = lo_c[0]; ix <= hi_c[0]; ++ix) {
        const int c = (iz * dims_[1] + iy) * dims_[0] + ix;
        out.insert(out.end(), cell_tris_.begin() + cell_start_[c], cell_tris_.begin() + cell_start_[c + 1]);
      }
  std::sort(out.begin() + static_cast<long>(first), out.end());
  out.erase(std::unique(out.begin() + static_cast<long>(first), out.end()), out.end());
  // Exact distance filter.
  size_t w = first;
  for (size_t q = first; q < out.size(); ++q) {
    const auto& t = mesh.triangles[out[q]];
    const ClosestPoint cp = closest_point_on_triangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
    if ((cp.point - p).squaredNorm() < reach * reach) out[w++] = out[q];
  }
  out.resize(w);
}

}  // namespace crushlab::sim
