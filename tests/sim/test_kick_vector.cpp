// The step's per-particle vector loops (engine/kick_vector.cpp: the first half kick and drift with
// the skin tests' extremes, the rolling torque's direction and the second half kick) against their
// scalar code, on every Highway target this machine runs: the unbonded default ball (1,500 spheres,
// rolling friction on every contact, the mesh plate) for 600 steps (200 under the sanitizers) on two
// threads, from 12 steps before it meets the plate — every particle's state to the last bit, and the
// same pair-list rebuilds. The scalar reference runs with the registries on their scalar loops (use_scalar_kernels),
// which the pair loops match bit for bit on their own (Sim_PairKernelVector).
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "crushlab/sim/engine/run.hpp"
#include "crushlab/sim/vector_kernels.hpp"
#include "src/engine/kick_vector.hpp"
#include "test_util.hpp"
#include "vector_targets.hpp"

namespace crushlab::sim {
namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
}

struct Outcome {
  State state;
  long rebuilds = 0, mesh_rebuilds = 0, contacts = 0;
};

Outcome run_ball(bool scalar) {
  ContactLawRegistry contact = builtin_contact_laws();
  BondLawRegistry bond = builtin_bond_laws();
  if (scalar) {
    contact.use_scalar_kernels();
    bond.use_scalar_kernels();
  }
  LawRegistries laws;
  laws.contact = &contact;
  laws.bond = &bond;
  const Scenario s = load_scenario(crushlab::test::asset("scenarios/default.yaml"), {}, std::nullopt, true, laws);
  Simulation sim(s, choose_time_step(s).step_s, 2);
  // Under the sanitizers (about 25x slower) 200 steps: past the first pair-list and mesh rebuilds.
  sim.run_steps(std::getenv("CRUSHLAB_SANITIZER_STAGE") != nullptr ? 200 : 600);
  return {sim.state(), sim.neighbor_rebuilds(), sim.mesh_rebuilds(), sim.active_contacts()};
}

TEST(Sim_KickVector, BitIdenticalToTheScalarCodeOnEveryTarget) {
  const Outcome ref = run_ball(true);
  ASSERT_GT(ref.contacts, 3000) << "the ball is packed and on the plate";
  ASSERT_GT(ref.rebuilds, 0) << "the skin test fired";
  ASSERT_GT(ref.mesh_rebuilds, 0) << "the mesh candidates' skin test fired";
  const std::vector<std::int64_t> targets = vector_kernel_targets();
  ASSERT_FALSE(targets.empty());
  for (const std::int64_t target : targets) {
    const Outcome v = test::on_target(target, [] { return run_ball(false); });
    const char* name = hwy::TargetName(target);
    const State &a = v.state, &b = ref.state;
    struct Field {
      const std::vector<double>*got, *want;
      const char* what;
    };
    for (const Field& f : {Field{&a.x, &b.x, "x"}, Field{&a.y, &b.y, "y"}, Field{&a.z, &b.z, "z"}, Field{&a.vx, &b.vx, "vx"},
                           Field{&a.vy, &b.vy, "vy"}, Field{&a.vz, &b.vz, "vz"}, Field{&a.wx, &b.wx, "wx"}, Field{&a.wy, &b.wy, "wy"},
                           Field{&a.wz, &b.wz, "wz"}, Field{&a.fx, &b.fx, "fx"}, Field{&a.tz, &b.tz, "tz"}, Field{&a.rx, &b.rx, "rx"},
                           Field{&a.ry, &b.ry, "ry"}, Field{&a.rz, &b.rz, "rz"}})
      EXPECT_TRUE(same_bits(*f.got, *f.want)) << name << ": " << f.what;
    EXPECT_EQ(v.rebuilds, ref.rebuilds) << name;
    EXPECT_EQ(v.mesh_rebuilds, ref.mesh_rebuilds) << name;
    EXPECT_EQ(v.contacts, ref.contacts) << name;
  }
}

}  // namespace
}  // namespace crushlab::sim

namespace crushlab::sim {
namespace {

// The rolling torque's direction on vectors in closed form (Ai et al. 2011, model A: -M omega_hat), on
// every target: M = 0 gives +0 exactly, M > 0 gives -M w/|w|, a spin of zero gives zero, and a NaN
// magnitude stays NaN as the scalar code's M != 0 has it (x86's vector "not equal" is ordered).
TEST(Sim_KickVector, RollingTorqueDirectionInClosedFormAndNaNKept) {
  const int n = 16;
  std::vector<double> zeros(n, 0.0), ones(n, 1.0), wx(n), wy(n), wz(n), rx(n), ry(n), rz(n);
  std::vector<double> x(n), y(n), z(n), vx(n), vy(n), vz(n);
  for (const std::int64_t target : vector_kernel_targets()) {
    for (int i = 0; i < n; ++i) {
      wx[i] = i % 4 == 2 ? 0.0 : 3.0, wy[i] = i % 4 == 2 ? 0.0 : -4.0, wz[i] = 0.0;
      rx[i] = i % 4 == 0 ? 0.0 : i % 4 == 3 ? std::nan("") : 2.5;
      ry[i] = rz[i] = 7.0;  // overwritten
    }
    const ParticleArrays a{x.data(), y.data(), z.data(), vx.data(), vy.data(), vz.data(), wx.data(), wy.data(), wz.data(),
                           zeros.data(), zeros.data(), zeros.data(), zeros.data(), zeros.data(), zeros.data(), rx.data(), ry.data(), rz.data(),
                           ones.data(), ones.data()};
    const int done = test::on_target(target, [&] { return finish_particles_vector(a, 0, n, 1e-7, false); });
    const char* name = hwy::TargetName(target);
    EXPECT_GE(done, 8) << name;
    for (int i = 0; i < done; ++i) {
      if (i % 4 == 0 || i % 4 == 2) {  // no rolling magnitude, or no spin to oppose
        EXPECT_EQ(rx[i], 0.0) << name << " " << i;
        EXPECT_FALSE(std::signbit(rx[i]) && i % 4 == 0) << name << " " << i;
      } else if (i % 4 == 1) {
        EXPECT_DOUBLE_EQ(rx[i], -2.5 * 3.0 / 5.0) << name;
        EXPECT_DOUBLE_EQ(ry[i], -2.5 * -4.0 / 5.0) << name;
      } else {
        EXPECT_TRUE(std::isnan(rx[i]) && std::isnan(ry[i])) << name << " " << i;
      }
    }
  }
}

}  // namespace
}  // namespace crushlab::sim
