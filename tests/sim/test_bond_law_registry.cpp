// The bond-law registry: a new law is one file (brittle_spring_bond.hpp) and one registry line.
#include <gtest/gtest.h>

#include <cmath>

#include "brittle_spring_bond.hpp"
#include "test_util.hpp"

using namespace crushlab::sim;

namespace {

Simulation run_to_end(const Scenario& s) {
  Simulation sim(s, choose_time_step(s).step_s, 1);
  sim.run_steps(static_cast<long>(std::ceil(s.time.duration_s / sim.dt() - 1e-9)));
  return sim;
}

}  // namespace

TEST(Sim_BondLawRegistry, BuiltinLawsAreListedWithTheirDeclarations) {
  const BondLawRegistry& laws = builtin_bond_laws();
  ASSERT_GE(laws.index_of("parallel_bond"), 0);
  const BondLawEntry& pb = laws.at(laws.index_of("parallel_bond"));
  EXPECT_EQ(pb.history_doubles, 0);
  EXPECT_NE(pb.source.find("Potyondy"), std::string_view::npos);
  EXPECT_EQ(laws.index_of("brittle_spring"), -1);
}

TEST(Sim_BondLawRegistry, UnknownLawIsRefusedWithTheRegisteredNames) {
  const std::vector<std::string> set{"bond_classes.red_dark_green.law=brittle_spring"};
  try {
    load_scenario(crushlab::test::asset("verification/bond_break.yaml"), set);
    FAIL() << "a law outside the registry was accepted";
  } catch (const crushlab::InputError& e) {
    EXPECT_EQ(e.key(), "bond_classes.red_dark_green.law");
    EXPECT_NE(e.expected().find("parallel_bond"), std::string::npos) << e.what();
  }
}

TEST(Sim_BondLawRegistry, TestOnlyLawRunsThroughTheEngineAndBreaksAtItsStretch) {
  BondLawRegistry laws = builtin_bond_laws();
  laws.add<crushlab::test::BrittleSpringBond>();  // the one registry line
  const double stretch = 1.0e-6;
  const std::vector<std::string> set{"bond_classes.red_dark_green.law=brittle_spring",
                                     "bond_classes.red_dark_green.break_stretch_m=1.0e-6"};
  // A required property of the law is refused when missing, with its key.
  EXPECT_THROW(load_scenario(crushlab::test::asset("verification/bond_break.yaml"), {set[0]}, std::nullopt, true, laws),
               crushlab::InputError);
  const Scenario s = load_scenario(crushlab::test::asset("verification/bond_break.yaml"), set, std::nullopt, true, laws);
  ASSERT_EQ(s.bond_classes[0].law, "brittle_spring");
  ASSERT_EQ(s.bond_classes[0].properties.size(), 1u);
  const Simulation sim = run_to_end(s);
  ASSERT_EQ(sim.bonds_broken(), 1);
  const BondBreak b = sim.bond_breaks().at(0);
  const double v = s.spheres[1].velocity_m_s.norm(), kn = s.bond_classes[0].normal_stiffness_n_m3;
  const double t_theory = stretch / v;  // the fixed spheres separate at v: delta = v t
  EXPECT_EQ(b.mode, BondBreakMode::TensionBending);
  EXPECT_NEAR(b.t_s, t_theory, 1.5 * sim.dt());
  EXPECT_NEAR(b.sigma_pa, kn * stretch, 0.01 * kn * stretch);
  // The law, not the parallel bond, acts: no shear resistance, so a sideways pull never breaks it.
  const std::vector<std::string> shear{set[0], set[1], "spheres.1.velocity_m_s=[0, 0.01, 0]"};
  const Simulation side = run_to_end(load_scenario(crushlab::test::asset("verification/bond_break.yaml"), shear, std::nullopt, true, laws));
  EXPECT_EQ(side.bonds_broken(), 0);
  EXPECT_EQ(side.bond_state(0).ft[0], 0.0);
}
