// Neighbour rebuilds: the sphere pair list (with the tangential history carried over) and the mesh
// walls' candidate triangles, each rebuilt only when its own skin test fails (integrator.cpp):
//  pairs: both the diagonal of the displacements' bounding box since the pair list was built and
//         twice the largest displacement exceed the skin; while either is below it no two spheres
//         moved closer by more than the skin (each bounds |d_i - d_j|), so no contact can be missing
//         (a translating ball keeps its list);
//  mesh:  a sphere moved by more than the skin relative to a mesh wall (its own displacement since
//         the candidates were found plus the wall's), the candidates reaching r + skin.
// Called by every thread of the team (or outside a parallel region), with the same flags on each.
#include <omp.h>

#include "engine.hpp"

namespace crushlab::sim {

void Engine::rebuild_pairs() {
  const int n = static_cast<int>(st_.size());
  builder_.build(st_.x.data(), st_.y.data(), st_.z.data(), st_.radius.data(), n, skin_, fresh_);
#pragma omp single
  {
    nhx_.assign(fresh_.size(), 0.0); nhy_.assign(fresh_.size(), 0.0); nhz_.assign(fresh_.size(), 0.0);
    nact_.assign(fresh_.size(), 0);
  }
  // Carry the tangential history of pairs present in both lists (rows are sorted by partner).
  if (!pairs_.row_offsets.empty()) {
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      int a = pairs_.row_offsets[i];
      const int ae = pairs_.row_offsets[i + 1];
      for (int b = fresh_.row_offsets[i]; b < fresh_.row_offsets[i + 1]; ++b) {
        while (a < ae && pairs_.second[a] < fresh_.second[b]) ++a;
        if (a < ae && pairs_.second[a] == fresh_.second[b]) {
          nhx_[b] = hx_[a]; nhy_[b] = hy_[a]; nhz_[b] = hz_[a];
          nact_[b] = pactive_[a];
        }
      }
    }
  }
#pragma omp single
  {
    std::swap(pairs_, fresh_);
    std::swap(hx_, nhx_); std::swap(hy_, nhy_); std::swap(hz_, nhz_);
    std::swap(pactive_, nact_);
    pout_.assign(pairs_.size(), PairOut{});  // a pair not in contact has a zero record (PairOut); the others are written before the gather
    ref_x_ = st_.x; ref_y_ = st_.y; ref_z_ = st_.z;
    ++rebuilds_;
  }
}

void Engine::rebuild_mesh_candidates() {
  const int n = static_cast<int>(st_.size());
#pragma omp single
  {
    cand_wall_blocks_.resize(static_cast<size_t>(omp_get_num_threads()));
    cand_tri_blocks_.resize(static_cast<size_t>(omp_get_num_threads()));
    cand_count_.assign(n, 0);
  }
  // Triangles within r + skin, per particle, in (wall, triangle) order; thread t takes the t-th
  // block of particles and blocks are joined in order.
  const int t = omp_get_thread_num(), nt = omp_get_num_threads();
  const int i0 = static_cast<int>(static_cast<long>(n) * t / nt), i1 = static_cast<int>(static_cast<long>(n) * (t + 1) / nt);
  std::vector<int>& bw = cand_wall_blocks_[t];
  std::vector<int>& bt = cand_tri_blocks_[t];
  bw.clear();
  bt.clear();
  std::vector<int> tris;
  for (int i = i0; i < i1; ++i) {
    for (size_t w = 0; w < sc_.walls.size(); ++w) {
      if (sc_.walls[w].type != WallType::Mesh) continue;
      const Eigen::Vector3d p(st_.x[i] - woff_[3 * w], st_.y[i] - woff_[3 * w + 1], st_.z[i] - woff_[3 * w + 2]);  // in the wall's frame
      tris.clear();
      mesh_grids_[w].query(sc_.walls[w].mesh, p, st_.radius[i] + skin_, tris);
      for (int tri : tris) {
        bw.push_back(static_cast<int>(w));
        bt.push_back(tri);
      }
      cand_count_[i] += static_cast<int>(tris.size());
    }
  }
#pragma omp barrier
#pragma omp single
  {
    cand_offsets_.assign(n + 1, 0);
    for (int i = 0; i < n; ++i) cand_offsets_[i + 1] = cand_offsets_[i] + cand_count_[i];
    cand_wall_.clear();
    cand_tri_.clear();
    for (size_t b = 0; b < cand_wall_blocks_.size(); ++b) {
      cand_wall_.insert(cand_wall_.end(), cand_wall_blocks_[b].begin(), cand_wall_blocks_[b].end());
      cand_tri_.insert(cand_tri_.end(), cand_tri_blocks_[b].begin(), cand_tri_blocks_[b].end());
    }
    mref_x_ = st_.x; mref_y_ = st_.y; mref_z_ = st_.z;
    wref_ = woff_;
    wall_shift_ = 0.0;
    ++mesh_rebuilds_;
  }
}

void Engine::rebuild(bool pairs, bool mesh) {
  if (pairs) rebuild_pairs();
  if (mesh && has_mesh_) rebuild_mesh_candidates();
#pragma omp single
  partition(omp_get_num_threads());  // the new pairs, contacts, candidates and intact bonds
}

}  // namespace crushlab::sim
