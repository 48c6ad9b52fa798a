#pragma once
// The pair-list build's candidate scan on vectors (pairs_vector.cpp): the branch-free distance test of
// PairBuilder::build over a cell row's contiguous candidates, bit for bit its scalar code. Private to
// the engine.
#include <vector>

namespace crushlab::sim {

// The linked cells as PairBuilder holds them; the candidate arrays padded by a vector's lanes.
struct CellView {
  const double *cx, *cy, *cz, *cr;
  const int* items;
  const int* cell_start;
  const int* dims;
  const double* lo;
  double h;
};

// Particles i0 .. i1: each one's partners j > i within r_i + r_j + skin, ascending, appended to
// `mine`, their count in count[i] (PairBuilder::build's per-thread part).
void find_pairs_vector(const CellView& g, const double* x, const double* y, const double* z, const double* r, double skin, int i0, int i1,
                       std::vector<int>& row, std::vector<int>& mine, int* count);

}  // namespace crushlab::sim
