#include "crushlab/sim/neighbor_list.hpp"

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

struct CellGrid {
  double lo[3], h;
  int dims[3];
  std::vector<int> cell_of, start, items;  // counting sort of particles by cell (stable in index)

  int index(int ix, int iy, int iz) const { return (iz * dims[1] + iy) * dims[0] + ix; }
  int coord(double v, int a) const {
    const int c = static_cast<int>((v - lo[a]) / h);
    return std::clamp(c, 0, dims[a] - 1);
  }
};

void make_grid(const double* x, const double* y, const double* z, int n, double cell, CellGrid& g) {
  double hi[3];
  g.lo[0] = g.lo[1] = g.lo[2] = std::numeric_limits<double>::infinity();
  hi[0] = hi[1] = hi[2] = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double p[3] = {x[i], y[i], z[i]};
    for (int a = 0; a < 3; ++a) {
      g.lo[a] = std::min(g.lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  // Keep the cell count O(N) when particles spread out: enlarge cells rather than allocate empty ones.
  const double max_cells = 8.0 * n + 64.0;
  g.h = cell;
  for (;;) {
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
      g.dims[a] = std::max(1, static_cast<int>(std::floor((hi[a] - g.lo[a]) / g.h)) + 1);
      total *= g.dims[a];
    }
    if (total <= max_cells) break;
    g.h *= 1.25;
  }
  const int ncell = g.dims[0] * g.dims[1] * g.dims[2];
  g.cell_of.resize(n);
  g.start.assign(ncell + 1, 0);
  for (int i = 0; i < n; ++i) {
    g.cell_of[i] = g.index(g.coord(x[i], 0), g.coord(y[i], 1), g.coord(z[i], 2));
    ++g.start[g.cell_of[i] + 1];
  }
  for (int c = 0; c < ncell; ++c) g.start[c + 1] += g.start[c];
  g.items.resize(n);
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (int i = 0; i < n; ++i) g.items[fill[g.cell_of[i]]++] = i;
}

}  // namespace

void build_pairs(const double* x, const double* y, const double* z, const double* r, int n, double skin,
                 int threads, PairTopology& out) {
  double rmax = 0.0;
  for (int i = 0; i < n; ++i) rmax = std::max(rmax, r[i]);
  CellGrid g;
  make_grid(x, y, z, n, 2.0 * rmax + skin, g);

  // Each thread takes one contiguous block of particles, in order; concatenating the blocks in
  // thread order gives the same list whatever the thread count.
  const int nt = std::max(1, std::min(threads, n / 64 + 1));
  std::vector<std::vector<int>> block_second(nt);
  std::vector<int> count(n, 0);
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    const int i0 = static_cast<int>(static_cast<long>(n) * t / nt), i1 = static_cast<int>(static_cast<long>(n) * (t + 1) / nt);
    std::vector<int>& mine = block_second[t];
    mine.reserve(static_cast<size_t>(i1 - i0) * 8);
    std::vector<int> row;
    for (int i = i0; i < i1; ++i) {
      row.clear();
      const int cx = g.coord(x[i], 0), cy = g.coord(y[i], 1), cz = g.coord(z[i], 2);
      for (int iz = std::max(cz - 1, 0); iz <= std::min(cz + 1, g.dims[2] - 1); ++iz)
        for (int iy = std::max(cy - 1, 0); iy <= std::min(cy + 1, g.dims[1] - 1); ++iy)
          for (int ix = std::max(cx - 1, 0); ix <= std::min(cx + 1, g.dims[0] - 1); ++ix) {
            const int c = g.index(ix, iy, iz);
            for (int q = g.start[c]; q < g.start[c + 1]; ++q) {
              const int j = g.items[q];
              if (j <= i) continue;
              const double dx = x[j] - x[i], dy = y[j] - y[i], dz = z[j] - z[i];
              const double cut = r[i] + r[j] + skin;
              if (dx * dx + dy * dy + dz * dz < cut * cut) row.push_back(j);
            }
          }
      std::sort(row.begin(), row.end());
      count[i] = static_cast<int>(row.size());
      mine.insert(mine.end(), row.begin(), row.end());
    }
  }
  out.row_offsets.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) out.row_offsets[i + 1] = out.row_offsets[i] + count[i];
  const int np = out.row_offsets[n];
  out.first.resize(np);
  out.second.clear();
  out.second.reserve(np);
  for (auto& b : block_second) out.second.insert(out.second.end(), b.begin(), b.end());
  for (int i = 0; i < n; ++i)
    for (int k = out.row_offsets[i]; k < out.row_offsets[i + 1]; ++k) out.first[k] = i;
  // Incidence: for each particle its pairs in ascending pair index.
  out.inc_offsets.assign(n + 1, 0);
  for (int k = 0; k < np; ++k) {
    ++out.inc_offsets[out.first[k] + 1];
    ++out.inc_offsets[out.second[k] + 1];
  }
  for (int i = 0; i < n; ++i) out.inc_offsets[i + 1] += out.inc_offsets[i];
  out.inc.resize(2 * static_cast<size_t>(np));
  std::vector<int> fill(out.inc_offsets.begin(), out.inc_offsets.end() - 1);
  for (int k = 0; k < np; ++k) {
    out.inc[fill[out.first[k]]++] = 2 * k;
    out.inc[fill[out.second[k]]++] = 2 * k + 1;
  }
}

MeshGrid::MeshGrid(const TriangleMesh& mesh, double cell_m) {
  const Eigen::Vector3d lo = mesh.bbox_min(), hi = mesh.bbox_max();
  cell_ = cell_m;
  origin_ = lo;
  for (;;) {
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
      dims_[a] = std::max(1, static_cast<int>(std::floor((hi[a] - lo[a]) / cell_)) + 1);
      total *= dims_[a];
    }
    if (total <= 4.0e6) break;
    cell_ *= 1.25;
  }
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
