// The loop's candidate effects in sim/ against their closed forms: the Weibull size effect scales
// every bond strength by (D / D_ref)^(-3/m); the rate effect raises a bond's breaking stress by the
// dynamic increase factor at its strain rate. Off, they change nothing (the golden impact holds).
#include <gtest/gtest.h>

#include <cmath>

#include "crushlab/sim.hpp"
#include "test_util.hpp"

namespace crushlab::sim {
namespace {

TEST(Sim_Effects, SizeStrengthScalesEveryBondClass) {
  const std::string file = test::asset("scenarios/impact.yaml");
  const std::vector<std::string> d22{"cohesive_particle.diameter_m=0.022"};
  const Scenario base = load_scenario(file, d22, std::nullopt, false);
  std::vector<std::string> on = d22;
  on.push_back("effects.size_strength={weibull_modulus: 5.6, reference_diameter_m: 0.015}");
  const Scenario s = load_scenario(file, on, std::nullopt, false);
  ASSERT_TRUE(s.effects.size_strength.on);
  const double f = std::pow(22.0 / 15.0, -3.0 / 5.6);  // 0.815: a larger stone is weaker
  ASSERT_EQ(s.bond_classes.size(), base.bond_classes.size());
  for (size_t k = 0; k < s.bond_classes.size(); ++k) {
    EXPECT_NEAR(s.bond_classes[k].normal_strength_pa, f * base.bond_classes[k].normal_strength_pa, 1e-9);
    EXPECT_NEAR(s.bond_classes[k].shear_strength_pa, f * base.bond_classes[k].shear_strength_pa, 1e-9);
  }
  // At the reference size nothing changes.
  const Scenario ref = load_scenario(file, {"effects.size_strength={weibull_modulus: 5.6}"}, std::nullopt, false);
  EXPECT_EQ(ref.bond_classes[0].normal_strength_pa, load_scenario(file, {}, std::nullopt, false).bond_classes[0].normal_strength_pa);
}

TEST(Sim_Effects, RateStrengthRaisesTheBreakingStressByItsFactor) {
  // The bond of verification/bond_break.yaml is pulled at 1 cm/s over r_a + r_b = 2 mm: 5 1/s. With
  // eps_dot_0 = 5 1/s and n = 1 the factor is 2: the bond breaks at 2 sigma_c, at twice the time.
  const auto plain = test::run_scenario_file("verification/bond_break.yaml", {"time.duration_s=4e-3"});
  const auto fast = test::run_scenario_file("verification/bond_break.yaml",
                                            {"time.duration_s=4e-3", "effects.rate_strength={reference_rate_s: 5, exponent: 1}"});
  ASSERT_EQ(plain.sim->bonds_broken(), 1);
  ASSERT_EQ(fast.sim->bonds_broken(), 1);
  const BondBreak a = plain.sim->bond_breaks().at(0), b = fast.sim->bond_breaks().at(0);
  const double dif = rate_strength_factor(fast.scenario.effects.rate_strength, 0.01 / 2e-3);
  EXPECT_DOUBLE_EQ(dif, 2.0);
  std::printf("[rate effect] break stress %.6e Pa vs %.6e (x%.4f, DIF %.1f), time x%.4f\n", b.sigma_pa, a.sigma_pa, b.sigma_pa / a.sigma_pa,
              dif, b.t_s / a.t_s);
  EXPECT_NEAR(b.sigma_pa / plain.scenario.bond_classes[0].normal_strength_pa, dif, 0.01 * dif);
  EXPECT_NEAR(b.t_s / a.t_s, dif, 0.01 * dif);
}

TEST(Sim_Effects, LibraryListsEveryEffectAndBadKeysAreRefused) {
  std::vector<std::string> names;
  for (const auto& e : effect_library()) {
    names.push_back(e.name);
    EXPECT_FALSE(e.source.empty()) << e.name;
    EXPECT_FALSE(e.parameters.empty()) << e.name;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"size_strength", "rate_strength", "comminution", "bond_friction", "interaction_range", "material_scale"}));
  try {
    load_scenario(test::asset("scenarios/impact.yaml"), {"effects.rate_strength={reference_rate: 5}"}, std::nullopt, false);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("reference_rate"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_scenario(test::asset("scenarios/impact.yaml"), {"effects.rate_strength={exponent: -1}"}, std::nullopt, false), InputError);
}


TEST(Sim_Effects, ComminutionConservesMassAndFollowsItsClosedForms) {
  // One fragment of two sub-spheres of 1 g and 1 mm: one loaded with 2 J/kg over a threshold of 1 J/kg
  // and e_c = 1 J/kg: it loses 1 - exp(-1) = 63.2 % of its mass to fines, spread as (x/d)^alpha with
  // alpha = ln t10 / ln 0.1 (Gaudin-Schuhmann; t10 = 0.3 gives 0.523).
  BreakageRecord r;
  r.feed_diameter_m = 0.015;
  r.fragments = {{0.008, 0.002}};
  r.loaded = {{0, 0.001, 0.001, 0.002}};
  ComminutionEffect e;
  EXPECT_EQ(comminuted_share(e, 1e9), 0.0);  // off
  e.on = true;
  e.threshold_j_kg = 1.0;
  e.energy_scale_j_kg = 1.0;
  e.t10 = 0.3;
  EXPECT_NEAR(comminuted_share(e, 2.0), 1.0 - std::exp(-1.0), 1e-15);
  EXPECT_EQ(comminuted_share(e, 0.5), 0.0);  // below the threshold
  EXPECT_NEAR(progeny_exponent(e), std::log(0.3) / std::log(0.1), 1e-15);
  std::vector<SizedMass> pieces;
  std::vector<Progeny> fines;
  comminute(r, e, pieces, fines);
  ASSERT_EQ(pieces.size(), 1u);
  ASSERT_EQ(fines.size(), 1u);
  const double crushed = 0.001 * (1.0 - std::exp(-1.0));
  EXPECT_NEAR(fines[0].mass_kg, crushed, 1e-15);
  EXPECT_NEAR(pieces[0].mass_kg + fines[0].mass_kg, 0.002, 1e-15);               // mass conserved
  EXPECT_NEAR(pieces[0].sieve_size_m, 0.008 * std::cbrt(1.0 - crushed / 0.002), 1e-15);  // size ~ mass^(1/3)
  const SieveAnalysis a = sieve_analysis(r, e);
  double total = 0.0, below_01 = 0.0;
  for (size_t k = 0; k < a.sieve_mm.size(); ++k) {
    total += a.retained_mass_fraction[k];
    if (a.sieve_mm[k] < 0.1) below_01 += a.retained_mass_kg[k];
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  // Retained on 0.075 mm and in the pan: passing 0.15 mm, the progeny's share (0.15 / 1)^alpha of the crushed mass.
  EXPECT_NEAR(below_01, crushed * std::pow(0.15, progeny_exponent(e)), 1e-12);
  // Off: the record's fragments as they are.
  ComminutionEffect off;
  const SieveAnalysis b = sieve_analysis(r, off);
  EXPECT_EQ(b.pieces, 1);
  EXPECT_NEAR(b.retained_mass_fraction[5], 1.0, 1e-15);  // 8 mm is retained on the 4.75 mm sieve (index 5)
}

}  // namespace
}  // namespace crushlab::sim
