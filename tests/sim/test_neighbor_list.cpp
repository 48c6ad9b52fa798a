// Linked-cell + Verlet-skin pair list against brute force; order independent of thread count.
#include <gtest/gtest.h>

#include <set>

#include "crushlab/core/random.hpp"
#include "crushlab/sim/engine/neighbor_list.hpp"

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
