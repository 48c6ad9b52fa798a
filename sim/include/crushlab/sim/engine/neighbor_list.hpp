#pragma once
// Contact detection: a linked-cell grid with a Verlet skin (Allen & Tildesley 1987, sec. 5.3),
// O(N) per build. Pair lists are built so that their order does not depend on the thread count.
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

#include "crushlab/sim/wall/mesh.hpp"

namespace crushlab::sim {

// Half pair list (i < j), sorted by (i, j), with an incidence index for fixed-order force sums.
struct PairTopology {
  std::vector<int> first, second;    // pair k = (first[k], second[k])
  std::vector<int> row_offsets;      // pairs of particle i are [row_offsets[i], row_offsets[i+1])
  std::vector<int> inc_offsets;      // incidence of particle p: inc[inc_offsets[p] .. inc_offsets[p+1])
  std::vector<int> inc;              // 2k (p is first) or 2k+1 (p is second), ascending k
  size_t size() const { return first.size(); }
  int find(int i, int j) const;      // pair index of (min, max) or -1
};

// Builds all pairs whose gap is below `skin` (|x_i - x_j| < r_i + r_j + skin).
// build() is called by every thread of an OpenMP team (orphaned work-sharing): always from inside a
// parallel region of the caller's own (a team of one is fine); thread t scans the t-th contiguous block of particles and the blocks are joined
// in order, so the list does not depend on the number of threads.
class PairBuilder {
 public:
  void build(const double* x, const double* y, const double* z, const double* r, int n, double skin, PairTopology& out);
  // The candidate scan on its scalar code (the vector scan gives the same list: Sim_NeighborList).
  void use_scalar_scan() { vector_scan_ = false; }

 private:
  bool vector_scan_ = true;
  // Linked cells: particles counting-sorted by cell (stable in index), with their data in cell order.
  double lo_[3] = {0, 0, 0}, h_ = 1.0;
  int dims_[3] = {1, 1, 1};
  std::vector<int> cell_start_, items_;
  std::vector<double> cx_, cy_, cz_, cr_;
  std::vector<std::vector<int>> blocks_, scratch_;
  std::vector<int> count_;
  void make_grid(const double* x, const double* y, const double* z, const double* r, int n, double cell);
  int coord(double v, int a) const;
};

// Convenience wrapper: opens its own parallel region of `threads` (nested inside a caller's region it runs on one).
void build_pairs(const double* x, const double* y, const double* z, const double* r, int n, double skin,
                 int threads, PairTopology& out);

// A static uniform grid over one mesh's triangles, for candidate queries.
class MeshGrid {
 public:
  MeshGrid() = default;
  MeshGrid(const TriangleMesh& mesh, double cell_m);
  // Triangles within distance `reach` of p, ascending, appended to out.
  void query(const TriangleMesh& mesh, const Eigen::Vector3d& p, double reach, std::vector<int>& out) const;

 private:
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double cell_ = 1.0;
  int dims_[3] = {0, 0, 0};
  std::vector<int> cell_start_, cell_tris_;
};

}  // namespace crushlab::sim
