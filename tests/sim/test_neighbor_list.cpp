// Linked-cell + Verlet-skin pair list against brute force; order independent of thread count; the
// vector candidate scan against the scalar one.
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cstdint>
#include <set>
#include <vector>

#include "crushlab/core/random.hpp"
#include "crushlab/sim/engine/neighbor_list.hpp"
#include "crushlab/sim/vector_kernels.hpp"
#include "vector_targets.hpp"

using namespace crushlab::sim;

TEST(Sim_NeighborList, MatchesBruteForceAndThreadCount) {
  crushlab::core::Rng rng(3, crushlab::core::RngPurpose::Cloud);
  const int n = 3000;
  std::vector<double> x(n), y(n), z(n), r(n);
  for (int i = 0; i < n; ++i) {
    x[i] = rng.uniform() * 0.05; y[i] = rng.uniform() * 0.05; z[i] = rng.uniform() * 0.02;
    r[i] = 0.0005 + 0.0005 * rng.uniform();
  }
  x[7] = 5.0;  // one far outlier stretches the grid
  const double skin = 0.0002;
  PairTopology one, two;
  build_pairs(x.data(), y.data(), z.data(), r.data(), n, skin, 1, one);
  build_pairs(x.data(), y.data(), z.data(), r.data(), n, skin, 2, two);
  EXPECT_EQ(one.first, two.first);
  EXPECT_EQ(one.second, two.second);
  EXPECT_EQ(one.inc, two.inc);
  std::set<std::pair<int, int>> brute;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double d = std::sqrt((x[i] - x[j]) * (x[i] - x[j]) + (y[i] - y[j]) * (y[i] - y[j]) + (z[i] - z[j]) * (z[i] - z[j]));
      if (d < r[i] + r[j] + skin) brute.insert({i, j});
    }
  std::set<std::pair<int, int>> got;
  for (size_t k = 0; k < one.size(); ++k) got.insert({one.first[k], one.second[k]});
  EXPECT_EQ(got, brute);
  EXPECT_GT(brute.size(), 100u);
  // Each pair appears twice in the incidence index, in ascending pair order per particle.
  EXPECT_EQ(one.inc.size(), 2 * one.size());
  for (int p = 0; p < n; ++p)
    for (int q = one.inc_offsets[p] + 1; q < one.inc_offsets[p + 1]; ++q) EXPECT_LT(one.inc[q - 1] >> 1, one.inc[q] >> 1);
  if (!brute.empty()) {
    EXPECT_GE(one.find(brute.begin()->second, brute.begin()->first), 0);
  }
}

// The vector candidate scan (engine/pairs_vector.cpp) against the scalar scan, on every Highway target
// this machine runs: the same list to the last pair. A lattice at the cut (spacing r_i + r_j + skin,
// jittered by a few ulps) puts many pairs exactly at the boundary, where a different rounding of the
// distance test would keep or drop one.
TEST(Sim_NeighborList, VectorScanGivesTheScalarScansListOnEveryTarget) {
  crushlab::core::Rng rng(5, crushlab::core::RngPurpose::Cloud);
  const double r0 = 0.0005, skin = 0.0002, a = 2.0 * r0 + skin;
  std::vector<double> x, y, z, r;
  for (int i = 0; i < 14; ++i)
    for (int j = 0; j < 14; ++j)
      for (int k = 0; k < 9; ++k) {
        const double jitter = 1.0 + 4e-16 * (rng.uniform() - 0.5);
        x.push_back(i * a * jitter); y.push_back(j * a); z.push_back(k * a * (1.0 + 2e-16 * (rng.uniform() - 0.5)));
        r.push_back((i + j + k) % 5 == 0 ? r0 * (0.9 + 0.2 * rng.uniform()) : r0);
      }
  const int n = static_cast<int>(x.size());
  auto build = [&](bool scalar) {
    PairBuilder b;
    if (scalar) b.use_scalar_scan();
    PairTopology t;
#pragma omp parallel num_threads(2)
    b.build(x.data(), y.data(), z.data(), r.data(), n, skin, t);
    return t;
  };
  const PairTopology ref = build(true);
  EXPECT_GT(ref.size(), 2000u);
  const std::vector<std::int64_t> targets = vector_kernel_targets();
  ASSERT_FALSE(targets.empty());
  for (const std::int64_t target : targets) {
    const PairTopology v = crushlab::sim::test::on_target(target, [&] { return build(false); });
    EXPECT_EQ(v.first, ref.first) << hwy::TargetName(target);
    EXPECT_EQ(v.second, ref.second) << hwy::TargetName(target);
    EXPECT_EQ(v.inc, ref.inc) << hwy::TargetName(target);
  }
}
