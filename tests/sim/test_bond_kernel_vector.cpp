// The parallel bond's vector loop (bond/parallel_bond_vector.cpp) against the scalar loop
// bond_kernel<ParallelBond>, on every Highway target this machine runs: the same bits in every force
// state, record, averaged rate and break record, on bonds that take every branch (intact and broken
// ones, tension/bending and shear/twist breaks, compression relieving or not, the moment's share,
// the rate law on and off, flaws, zero shear force and moment, per-bond discs).
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "crushlab/sim/bond/bond_registry.hpp"
#include "crushlab/sim/bond/parallel_bond.hpp"
#include "crushlab/sim/vector_kernels.hpp"

namespace crushlab::sim {
namespace {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), sizeof(T) * a.size()) == 0);
}

struct BondCase {
  std::vector<double> x, y, z, vx, vy, vz, wx, wy, wz, r;
  std::vector<BondClass> classes;
  RateStrengthEffect rate;
  BondSet b;

  BondCase(std::uint32_t seed, bool rate_on, bool per_bond) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int n = 400;
    for (int i = 0; i < n; ++i) {
      x.push_back(1e-3 * (i % 20) + 5e-5 * u(g)); y.push_back(1e-3 * (i / 20) + 5e-5 * u(g)); z.push_back(5e-5 * u(g));
      vx.push_back(3.0 * u(g)); vy.push_back(3.0 * u(g)); vz.push_back(3.0 * u(g));
      wx.push_back(800.0 * u(g)); wy.push_back(800.0 * u(g)); wz.push_back(800.0 * u(g));
      r.push_back(5e-4 * (1.0 + 0.1 * u(g)));
    }
    for (int c = 0; c < 3; ++c) {  // strong, weak (crack surface), and one with beta < 1 and no compression relief
      BondClass k;
      k.name = "c" + std::to_string(c);
      k.normal_stiffness_n_m3 = 1e14 * (1.0 + c);
      k.shear_stiffness_n_m3 = 4e13 * (1.0 + c);
      k.normal_strength_pa = c == 1 ? 2e6 : 4e7;
      k.shear_strength_pa = c == 1 ? 3e6 : 6e7;
      k.disc_radius_m = 3e-4;
      k.radius_multiplier = per_bond ? 0.8 : 0.0;
      k.compression_relieves = c != 2;
      k.properties = {c == 2 ? 0.6 : 1.0};
      classes.push_back(k);
      b.geometry.push_back(BondGeometry::of(k));
    }
    b.per_bond_geometry = per_bond;
    for (int i = 0; i < n; ++i)
      for (const int j : {i + 1, i + 20})
        if (j < n && (j != i + 1 || i % 20 != 19)) {
          b.first.push_back(i);
          b.second.push_back(j);
          b.cls.push_back(static_cast<int>(g() % 3));
          b.intact.push_back(static_cast<std::uint8_t>(g() % 10 != 0));  // a tenth broken earlier
          BondForceState s;
          const double f = (g() % 5 == 0) ? 0.0 : 1.0;  // a fifth with no shear force or moment yet
          s.fn = 5.0 * u(g);
          s.mn = 2e-4 * u(g);
          for (int a = 0; a < 3; ++a) { s.ft[a] = f * 2.0 * u(g); s.mt[a] = f * 2e-4 * u(g); }
          b.state.push_back(s);
          b.flaw.push_back(0.5 + 0.5 * (1.0 + u(g)));
          b.rate_avg.push_back(rate_on ? 100.0 * u(g) : 0.0);
          if (per_bond) b.bond_geometry.push_back(BondGeometry::of(classes[b.cls.back()], r[i], r[j]));
        }
    const size_t m = b.first.size();
    b.out.assign(m, BondSet::Out{});
    for (auto* v : {&b.break_t, &b.break_x, &b.break_y, &b.break_z, &b.break_sigma, &b.break_tau}) v->assign(m, -1.0);
    b.break_mode.assign(m, 0);
    rate.on = rate_on;
    rate.averaging_time_s = rate_on ? 1e-6 : 0.0;
    if (!rate_on) b.rate_avg.clear();
  }

  BondStepInput input() const { return {x.data(), y.data(), z.data(), vx.data(), vy.data(), vz.data(), wx.data(), wy.data(), wz.data(), r.data(), classes.data(), 1e-7, 3e-5, &rate}; }
};

TEST(Sim_BondKernelVector, BitIdenticalToTheScalarLoopOnEveryTarget) {
  const BondLawEntry& law = builtin_bond_laws().at(builtin_bond_laws().index_of("parallel_bond"));
  ASSERT_NE(law.kernel, law.scalar_kernel) << "the parallel bond runs its vector loop";
  const std::vector<std::int64_t> targets = vector_kernel_targets();
  ASSERT_FALSE(targets.empty());
  for (const bool rate_on : {false, true})
    for (const bool per_bond : {false, true}) {
      const BondCase before(rate_on ? 7u : 8u, rate_on, per_bond);
      BondCase ref = before;
      const int k0 = 5, k1 = static_cast<int>(ref.b.size()) - 3;  // a thread's block, off the lanes' multiples
      const BondStepInput in_ref = ref.input();
      law.scalar_kernel(ref.b, in_ref, k0, k1);
      int tension = 0, shear = 0, intact = 0;
      for (int k = k0; k < k1; ++k) {
        intact += ref.b.intact[k];
        if (before.b.intact[k] && !ref.b.intact[k]) (ref.b.break_mode[k] == 1 ? tension : shear) += 1;
      }
      std::printf("[vector] rate %d, per-bond discs %d: %d bonds, %d intact after, %d tension/bending and %d shear/twist breaks\n", rate_on,
                  per_bond, k1 - k0, intact, tension, shear);
      EXPECT_GT(tension, 5);
      EXPECT_GT(shear, 5);
      EXPECT_GT(intact, 200);
      for (const std::int64_t target : targets) {
        hwy::SetSupportedTargetsForTest(target);
        BondCase v = before;
        const BondStepInput in_v = v.input();
        law.kernel(v.b, in_v, k0, k1);
        hwy::SetSupportedTargetsForTest(0);
        const char* name = hwy::TargetName(target);
        EXPECT_TRUE(same_bits(v.b.state, ref.b.state)) << name;
        EXPECT_TRUE(same_bits(v.b.out, ref.b.out)) << name;
        EXPECT_TRUE(same_bits(v.b.rate_avg, ref.b.rate_avg)) << name;
        EXPECT_EQ(v.b.intact, ref.b.intact) << name;
        EXPECT_EQ(v.b.break_mode, ref.b.break_mode) << name;
        for (auto p : {&BondSet::break_t, &BondSet::break_x, &BondSet::break_y, &BondSet::break_z, &BondSet::break_sigma, &BondSet::break_tau})
          EXPECT_TRUE(same_bits(v.b.*p, ref.b.*p)) << name;
      }
    }
}

}  // namespace
}  // namespace crushlab::sim
