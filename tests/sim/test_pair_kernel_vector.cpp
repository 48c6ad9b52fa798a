// Hertz-Mindlin's vector pair loop (contact/hertz_mindlin_vector.cpp) against the scalar loop
// pair_kernel<HertzMindlin>, on every Highway target this machine runs: the same bits in every record,
// history and contact flag, on a set of pairs that takes every branch of the law (contacts starting,
// held, unloading, sliding, ended; frictionless and undamped pairs; a fixed particle).
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "crushlab/sim/contact/contact_registry.hpp"
#include "crushlab/sim/contact/hertz_mindlin.hpp"
#include "crushlab/sim/vector_kernels.hpp"

namespace crushlab::sim {
namespace {

// Particles packed so that most neighbours overlap, random motion and history; all pairs closer than
// 1.3 (r_i + r_j), so some are not in contact.
struct PairSet {
  std::vector<double> x, y, z, vx, vy, vz, wx, wy, wz, r, m, im;
  std::vector<EndVelocity> end;
  std::vector<int> mat, first, second;
  std::vector<ContactCoefficients> coeffs;
  std::vector<std::uint8_t> active;
  std::vector<double> hx, hy, hz;
  std::vector<PairOut> out;

  explicit PairSet(std::uint32_t seed) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int n = 500;
    for (int i = 0; i < n; ++i) {
      x.push_back(5e-3 * u(g)); y.push_back(5e-3 * u(g)); z.push_back(5e-3 * u(g));
      vx.push_back(2.0 * u(g)); vy.push_back(2.0 * u(g)); vz.push_back(2.0 * u(g));
      wx.push_back(500.0 * u(g)); wy.push_back(500.0 * u(g)); wz.push_back(500.0 * u(g));
      r.push_back(4e-4 * (1.0 + 0.3 * u(g)));
      m.push_back(2700.0 * 4.18879 * r.back() * r.back() * r.back());
      im.push_back(i % 37 == 0 ? 0.0 : 1.0 / m.back());  // every 37th particle fixed
      EndVelocity e;
      for (int a = 0; a < 3; ++a) { e.v[a] = 2.0 * u(g); e.w[a] = 500.0 * u(g); }
      end.push_back(e);
      const int pick = static_cast<int>(g() % 6);  // two thirds of the particles of the frictional material
      mat.push_back(pick < 4 ? 0 : pick - 3);
    }
    // Three materials: a damped frictional one, a frictionless one (mu_s 0), an undamped one.
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        ContactCoefficients c;
        c.e_star_pa = 3e10 * (1.0 + 0.1 * a + 0.1 * b);
        c.g_star_pa = 1.2e10 * (1.0 + 0.05 * (a + b));
        c.damping = (a == 2 || b == 2) ? 0.0 : 0.8;
        c.mu_s = (a == 1 || b == 1) ? 0.0 : 0.35;
        c.mu_r = 0.01 * (a + b);
        c.extra[0] = std::sqrt(4.0 * c.g_star_pa / c.e_star_pa);
        coeffs.push_back(c);
      }
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const double dx = x[j] - x[i], dy = y[j] - y[i], dz = z[j] - z[i];
        const double lim = 1.3 * (r[i] + r[j]);
        if (dx * dx + dy * dy + dz * dz < lim * lim) { first.push_back(i); second.push_back(j); }
      }
    const size_t p = first.size();
    out.assign(p, PairOut{});
    for (size_t k = 0; k < p; ++k) {
      active.push_back(static_cast<std::uint8_t>(g() % 3 != 0));  // a third start this step
      const double scale = (g() % 4 == 0) ? 5e3 : 0.5;              // a quarter with springs past the slider's limit
      hx.push_back(active.back() ? scale * u(g) : 0.0);
      hy.push_back(active.back() ? scale * u(g) : 0.0);
      hz.push_back(active.back() ? scale * u(g) : 0.0);
    }
  }

  PairStepInput input(int begin, int end_k, double dt_s) {
    return {x.data(), y.data(), z.data(), vx.data(), vy.data(), vz.data(), wx.data(), wy.data(), wz.data(), r.data(), m.data(),
            im.data(), end.data(), mat.data(), first.data(), second.data(), begin, end_k, coeffs.data(), 3, dt_s,
            active.data(), hx.data(), hy.data(), hz.data(), out.data()};
  }
};

bool same_bits(const void* a, const void* b, size_t bytes) { return std::memcmp(a, b, bytes) == 0; }

TEST(Sim_PairKernelVector, BitIdenticalToTheScalarLoopOnEveryTarget) {
  const ContactLawEntry& law = builtin_contact_laws().at(builtin_contact_laws().index_of("hertz_mindlin"));
  ASSERT_NE(law.pair_kernel, law.scalar_pair_kernel) << "Hertz-Mindlin runs its vector loop";
  const std::vector<std::int64_t> targets = vector_kernel_targets();
  ASSERT_FALSE(targets.empty());
  for (const std::uint32_t seed : {1u, 2u, 3u}) {
    PairSet ref(seed);
    const int p = static_cast<int>(ref.first.size());
    ASSERT_GT(p, 200);
    // A block that starts and ends off the lanes' multiples, as a thread's block does.
    const int begin = 3, end_k = p - 2;
    const PairSet before = ref;
    law.scalar_pair_kernel(ref.input(begin, end_k, 2e-7));
    // The set takes the law's branches: contacts starting and held, pairs apart, contacts just ended,
    // sliding ones (|F_t| at the slider's limit mu_s F_n).
    int contacts = 0, started = 0, ended = 0, sliding = 0;
    for (int k = begin; k < end_k; ++k) {
      if (ref.active[k]) {
        ++contacts;
        started += before.active[k] == 0;
        const double t2 = ref.out[k].t[0] * ref.out[k].t[0] + ref.out[k].t[1] * ref.out[k].t[1] + ref.out[k].t[2] * ref.out[k].t[2];
        const double lim = 0.35 * ref.out[k].fn;
        sliding += lim > 0.0 && std::abs(std::sqrt(t2) - lim) < 1e-9 * lim;
      } else {
        ended += before.active[k] != 0;
      }
    }
    EXPECT_GT(contacts, 50);
    EXPECT_GT(started, 10);
    EXPECT_GT(ended, 10);
    EXPECT_GT(sliding, 10);
    EXPECT_GT(end_k - begin - contacts, 10);
    for (const std::int64_t target : targets) {
      hwy::SetSupportedTargetsForTest(target);
      PairSet v = before;
      law.pair_kernel(v.input(begin, end_k, 2e-7));
      hwy::SetSupportedTargetsForTest(0);
      const char* name = hwy::TargetName(target);
      std::printf("[vector] %s: %d pairs, %d contacts (%d starting, %d sliding), %d ended\n", name, end_k - begin, contacts, started, sliding, ended);
      EXPECT_TRUE(same_bits(v.out.data(), ref.out.data(), sizeof(PairOut) * ref.out.size())) << name << ", seed " << seed;
      EXPECT_TRUE(same_bits(v.hx.data(), ref.hx.data(), sizeof(double) * ref.hx.size())) << name;
      EXPECT_TRUE(same_bits(v.hy.data(), ref.hy.data(), sizeof(double) * ref.hy.size())) << name;
      EXPECT_TRUE(same_bits(v.hz.data(), ref.hz.data(), sizeof(double) * ref.hz.size())) << name;
      EXPECT_EQ(v.active, ref.active) << name;
    }
  }
}

}  // namespace
}  // namespace crushlab::sim
