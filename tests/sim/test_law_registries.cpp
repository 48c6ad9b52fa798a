// The law registries: a new bond law (brittle_spring_bond.hpp) or contact law (linear_spring_contact.hpp)
// is one file and one registry line.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "brittle_spring_bond.hpp"
#include "linear_spring_contact.hpp"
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
  EXPECT_THROW(load_scenario(crushlab::test::asset("verification/bond_break.yaml"), {set[0]}, std::nullopt, true, {.bond = &laws}),
               crushlab::InputError);
  const Scenario s = load_scenario(crushlab::test::asset("verification/bond_break.yaml"), set, std::nullopt, true, {.bond = &laws});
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
  const Simulation side = run_to_end(load_scenario(crushlab::test::asset("verification/bond_break.yaml"), shear, std::nullopt, true, {.bond = &laws}));
  EXPECT_EQ(side.bonds_broken(), 0);
  EXPECT_EQ(side.bond_state(0).ft[0], 0.0);
}

TEST(Sim_ContactLawRegistry, BuiltinLawIsHertzMindlinAndUnknownOrMixedLawsAreRefused) {
  const ContactLawRegistry& laws = builtin_contact_laws();
  ASSERT_GE(laws.index_of("hertz_mindlin"), 0);
  EXPECT_EQ(laws.at(laws.index_of("hertz_mindlin")).history_doubles, 3);
  const std::string file = crushlab::test::asset("verification/hertz_sphere_plane.yaml");
  EXPECT_EQ(load_scenario(file).contact_law, "hertz_mindlin");
  try {
    load_scenario(file, {"pairs.0.law=linear_spring"});
    FAIL() << "a contact law outside the registry was accepted";
  } catch (const crushlab::InputError& e) {
    EXPECT_EQ(e.key(), "pairs.0.law");
    EXPECT_NE(e.expected().find("hertz_mindlin"), std::string::npos) << e.what();
  }
  ContactLawRegistry more = builtin_contact_laws();
  more.add<crushlab::test::LinearSpringContact>();
  EXPECT_THROW(load_scenario(file, {"pairs.0.law=linear_spring"}, std::nullopt, true, {.contact = &more}), crushlab::InputError);  // mixed
}

TEST(Sim_ContactLawRegistry, TestOnlyLinearSpringGivesItsClosedFormContactTime) {
  ContactLawRegistry laws = builtin_contact_laws();
  laws.add<crushlab::test::LinearSpringContact>();  // the one registry line
  const std::vector<std::string> set{"pairs.0.law=linear_spring", "pairs.1.law=linear_spring", "time.duration_s=4e-3"};
  const Scenario s = load_scenario(crushlab::test::asset("verification/hertz_sphere_plane.yaml"), set, std::nullopt, true, {.contact = &laws});
  const Simulation sim = run_to_end(s);
  const ProbeSummary& p = sim.probes().at(0).summary;
  const double m = s.materials[0].density_kg_m3 * sphere_volume(s.spheres[0].radius_m);
  const double k = HertzMindlin::coefficients(s.materials[0], s.materials[1], s.pairs[0].props).e_star_pa * 1e-3;
  const double t_theory = std::numbers::pi * std::sqrt(m / k);  // half a period of m on k
  std::printf("[linear spring] contact %.6e s (pi sqrt(m/k) %.6e, %+.2e), rebound %.6f m/s\n", p.contact_duration_s, t_theory,
              p.contact_duration_s / t_theory - 1, p.rebound_velocity[2]);
  ASSERT_TRUE(p.rebounded);
  EXPECT_NEAR(p.contact_duration_s, t_theory, 0.005 * t_theory);
  EXPECT_NEAR(p.rebound_velocity[2], 0.2, 0.002);
  const double hertz = run_to_end(load_scenario(crushlab::test::asset("verification/hertz_sphere_plane.yaml"), {"time.duration_s=4e-3"}))
                           .probes().at(0).summary.contact_duration_s;
  EXPECT_GT(std::abs(hertz / t_theory - 1.0), 0.1) << "the law, not Hertz-Mindlin, must have acted";
}

// The engine asks the law for its time scales (contact_law.hpp: time_scales): a law stiffer than
// Hertz gets a shorter step, resolving its own closed-form contact time, and a fixed step that Hertz
// would allow is refused for it. Before the laws owned their stiffness the step was Hertz's whatever
// the law, and the stiff spring ran at 20x its own resolution.
TEST(Sim_ContactLawRegistry, StiffLawGetsAStepBelowHertzsFromItsOwnTimeScales) {
  ContactLawRegistry laws = builtin_contact_laws();
  laws.add<crushlab::test::StiffSpringContact>();  // the one registry line
  const std::string file = crushlab::test::asset("verification/hertz_sphere_plane.yaml");
  const std::vector<std::string> set{"pairs.0.law=stiff_spring", "pairs.1.law=stiff_spring", "time.duration_s=2e-4"};
  const Scenario hertz = load_scenario(file, {"time.duration_s=2e-4"});
  const Scenario stiff = load_scenario(file, set, std::nullopt, true, {.contact = &laws});
  const TimeStepReport th = choose_time_step(hertz), ts = choose_time_step(stiff);
  const double m = stiff.materials[0].density_kg_m3 * sphere_volume(stiff.spheres[0].radius_m);
  const double k = HertzMindlin::coefficients(stiff.materials[0], stiff.materials[1], stiff.pairs[0].props).e_star_pa * 1.0;
  // The rigid plane's mass makes m* a hair under m; the step resolves pi sqrt(m*/k) with steps_per_contact steps.
  const double t_contact = std::numbers::pi * std::sqrt(m / k);
  std::printf("[stiff spring] step %.4e s (Hertz %.4e s), contact time %.4e s (pi sqrt(m/k) %.4e)\n", ts.step_s, th.step_s,
              ts.contact_time_s, t_contact);
  EXPECT_LT(ts.step_s, 0.1 * th.step_s);
  EXPECT_NEAR(ts.contact_time_s, t_contact, 1e-6 * t_contact);
  EXPECT_NEAR(ts.step_s, t_contact / stiff.time.steps_per_contact, 1e-6 * ts.step_s);
  EXPECT_NEAR(ts.stability_bound_s, 2.0 * std::sqrt(m / k), 1e-6 * ts.stability_bound_s);
  // A fixed step between the two laws' stability bounds: accepted for Hertz, refused for the stiff law.
  ASSERT_LT(ts.stability_bound_s, 0.5 * th.stability_bound_s);
  const std::string fixed = fmt::format("time.step_s={:.6g}", 0.5 * (ts.stability_bound_s + th.stability_bound_s));
  EXPECT_NO_THROW(choose_time_step(load_scenario(file, {"time.duration_s=2e-4", fixed})));
  std::vector<std::string> stiff_fixed = set;
  stiff_fixed.push_back(fixed);
  EXPECT_THROW(choose_time_step(load_scenario(file, stiff_fixed, std::nullopt, true, {.contact = &laws})), crushlab::InputError);
  // Run with its own step: the closed-form contact and an elastic rebound.
  const Simulation sim = run_to_end(stiff);
  const ProbeSummary& p = sim.probes().at(0).summary;
  ASSERT_TRUE(p.rebounded);
  EXPECT_NEAR(p.contact_duration_s, t_contact, 0.01 * t_contact);
  EXPECT_NEAR(p.rebound_velocity[2], 0.2, 0.002);
}
