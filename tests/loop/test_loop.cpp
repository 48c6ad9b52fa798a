// loop/: the measured-data format (per-condition observables) and the measurement chain's candidate
// effects against their closed forms.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "crushlab/loop.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/sim/analysis/fragments.hpp"
#include "crushlab/sim/scenario/scenario.hpp"
#include "loop_model.hpp"

using namespace crushlab;
using namespace crushlab::loop;
namespace fs = std::filesystem;

namespace {

// A file's text and the key and line its refusal must name.
struct Case {
  const char* text;
  const char* key;
  int line;
};

fs::path write(const std::string& name, const std::string& text) {
  const auto f = fs::temp_directory_path() / name;
  std::ofstream(f) << text;
  return f;
}

// A measured file that must be refused with this key at this line.
struct BadCase {
  std::string text, key;
  int line;
};
void expect_refused(const std::vector<BadCase>& cases, const std::string& file) {
  for (const BadCase& c : cases) {
    const auto f = write(file, c.text);
    try {
      load_measured(f);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), c.key) << c.text << " -> " << e.what();
      EXPECT_EQ(e.line(), c.line) << c.text << " -> " << e.what();
    }
  }
}

TEST(Loop_Measured, PerRepeatAndMeanFormsGiveTheSameStatistics) {
  const auto f = write("crushlab_measured_ok.yaml", R"(schema: 2
name: lab
material: limestone
conditions:
  - name: d15_v20
    diameter_m: 0.015
    speed_m_s: 20
    repeats: 3
    pieces: [2, 2, 3]
    crushing_ratio: {mean: 3.0, std: 0.2}
    velocity_mps: [20.1, 19.9, 20.0]
    psd:
      sieve_mm: [9.5, 4.75, 2.36]
      retained_fraction: [[0.5, 0.3, 0.1, 0.1], [0.6, 0.2, 0.1, 0.1], [0.4, 0.4, 0.1, 0.1]]
  - name: d15_v40
    diameter_m: 0.015
    speed_m_s: 40
    repeats: 2
    psd: {retained_fraction_mean: [0, 0, 0, 0, 0, 0.2, 0.3, 0.2, 0.1, 0.1, 0.05, 0.05, 0.0], retained_fraction_std: [0, 0, 0, 0, 0, 0.02, 0.03, 0.02, 0.01, 0.01, 0.01, 0.01, 0.0]}
)");
  const MeasuredData d = load_measured(f);
  ASSERT_EQ(d.conditions.size(), 2u);
  const MeasuredCondition& a = d.conditions[0];
  ASSERT_TRUE(a.pieces);
  EXPECT_NEAR(a.pieces->mean, 7.0 / 3.0, 1e-12);
  EXPECT_NEAR(a.pieces->std, std::sqrt(1.0 / 3.0), 1e-12);  // sample standard deviation of 2, 2, 3
  EXPECT_EQ(a.crushing_ratio->n, 3);                         // the condition's repeats
  EXPECT_NEAR(a.crushing_ratio->sem(), 0.2 / std::sqrt(3.0), 1e-12);
  ASSERT_EQ(a.sieve_mm.size(), 4u);                          // the pan added
  EXPECT_EQ(a.sieve_mm.back(), 0.0);
  EXPECT_NEAR(a.retained_fraction[0].mean, 0.5, 1e-12);
  EXPECT_NEAR(a.retained_fraction[0].std, 0.1, 1e-12);
  const MeasuredCondition& b = d.conditions[1];
  EXPECT_EQ(b.sieve_mm.size(), sim::sieve_series_mm().size() + 1);  // the paper's series by default
  EXPECT_NEAR(b.retained_fraction[6].mean, 0.3, 1e-12);
  EXPECT_EQ(b.retained_fraction[6].n, 2);
}

TEST(Loop_Measured, BadFilesNameTheirLineAndKey) {
  for (const Case& c : {Case{"schema: 2\nconditions:\n  - {name: a, diameter_m: 0.015, speed_m_s: 20, pices: [2]}\n", "conditions.0.pices", 3},
                        Case{"schema: 2\nconditions:\n  - {name: a, diameter_m: 0.015, speed_m_s: 20}\n", "conditions.0", 3},
                        Case{"schema: 2\nconditions:\n  - {name: a, diameter_m: -1, speed_m_s: 20, pieces: [2]}\n", "conditions.0", 3},
                        Case{"schema: 2\nconditions:\n  - name: a\n    diameter_m: 0.015\n    speed_m_s: 20\n    psd: {sieve_mm: [4.75], retained_fraction: [[0.5]]}\n",
                             "conditions.0.psd.retained_fraction", 6},
                        Case{"schema: 2\nconditions:\n  - name: a\n    diameter_m: 0.015\n    speed_m_s: 20\n    psd: {sieve_mm: [4.75], retained_fraction: [[1.2, -0.2]]}\n",
                             "conditions.0.psd.retained_fraction.0", 6},  // a negative fraction
                        Case{"schema: 2\nconditions:\n  - name: a\n    diameter_m: 0.015\n    speed_m_s: 20\n    psd: {sieve_mm: [4.75], retained_fraction: [[0.5, 0.5], [0.6, 0.39]]}\n",
                             "conditions.0.psd.retained_fraction.1", 6},  // sums to 0.99
                        Case{"schema: 2\nconditions:\n  - name: a\n    diameter_m: 0.015\n    speed_m_s: 20\n    psd: {sieve_mm: [2.36, 4.75], retained_fraction_mean: [0.5, 0.3, 0.2]}\n",
                             "conditions.0.psd.sieve_mm", 6},  // apertures not decreasing
                        Case{"schema: 1\nconditions: []\n", "schema", 1}}) {
    const auto f = write("crushlab_measured_bad.yaml", c.text);
    try {
      load_measured(f);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), c.key) << c.text;
      EXPECT_EQ(e.line(), c.line) << c.text << " -> " << e.what();
    }
  }
  EXPECT_THROW(load_measured("/nonexistent/measured.yaml"), InputError);
}

TEST(Loop_MeasurementEffects, VelocityBiasFinesLostAndSizingBiasAsDefined) {
  MeasurementEffects e;
  EXPECT_DOUBLE_EQ(measured_velocity(40.0, e), 40.0);
  e.velocity_bias = 0.02;
  EXPECT_DOUBLE_EQ(measured_velocity(40.0, e), 40.8);
  // Sieves 9.5, 4.75, 0.6, 0.3 mm and the pan; half of what is below 0.6 mm is lost.
  const std::vector<double> sieve{9.5, 4.75, 0.6, 0.3, 0.0};
  e = {};
  e.fines_lost = 0.5;
  const auto w = lose_fines(sieve, {0.2, 0.3, 0.3, 0.1, 0.1}, e);
  const double kept = 0.2 + 0.3 + 0.3 + 0.05 + 0.05;
  EXPECT_NEAR(w[0], 0.2 / kept, 1e-12);
  EXPECT_NEAR(w[3], 0.05 / kept, 1e-12);  // (0.3, 0.6] mm: below 0.6 mm
  EXPECT_NEAR(w[2], 0.3 / kept, 1e-12);   // (0.6, 4.75] mm: kept whole
  // Sizing bias +10 %: a 9.0 mm fragment reads 9.9 mm and moves to the 9.5 mm class; a 4.0 mm one is sieved, not imaged.
  e = {};
  e.sizing_bias = 0.1;
  const std::vector<crushlab::sim::SizedMass> two{{9.0e-3, 1.0}, {4.0e-3, 1.0}};
  const auto m = measured_psd(sieve, two, {}, 0.015, e);
  EXPECT_DOUBLE_EQ(m[0], 0.5);
  EXPECT_DOUBLE_EQ(m[1], 0.0);
  EXPECT_DOUBLE_EQ(m[2], 0.5);
  e.sizing_bias = 0.0;
  const auto m0 = measured_psd(sieve, two, {}, 0.015, e);
  EXPECT_DOUBLE_EQ(m0[1], 0.5);
  EXPECT_EQ(measurement_effect_library().size(), 3u);
}


// A settings file refused with `key` at `line` (text: what it holds, for the messages).
void expect_settings_refused(const std::string& file, const std::string& text, const std::string& key, int line) {
  try {
    load_loop_settings(file);
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), key) << text << " -> " << e.what();
    EXPECT_EQ(e.line(), line) << text << " -> " << e.what();
  }
}

TEST(Loop_Settings, TheAssetLoadsAndBadKeysNameTheirLine) {
  const LoopSettings st = load_loop_settings(std::string(CRUSHLAB_ASSETS_DIR) + "/loop/loop.yaml");
  std::vector<std::string> names;
  for (const auto& c : st.candidates) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"size_strength", "rate_strength", "bond_friction", "interaction_range", "material_scale", "comminution",
                                            "velocity_bias", "fines_lost", "sizing_bias"}));
  EXPECT_GT(st.quick.resolution_scale, st.lab_quick.resolution_scale);  // the lab is finer than the loop's model
  EXPECT_NE(st.quick.seed_base, st.lab_quick.seed_base);
  const auto f = write("crushlab_loop_bad.yaml", "schema: 1\ncandidates:\n  velocity_bias: {lo: -0.1, hi: 0.1}\n  size_strength: {lo: 0, hi: 1}\n");
  try {
    load_loop_settings(f);
    ADD_FAILURE() << "a simulated candidate without a grid was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "candidates.size_strength.grid") << e.what();
    EXPECT_EQ(e.line(), 4) << e.what();
  }
  const auto g = write("crushlab_loop_bad2.yaml", "schema: 1\ncandidates:\n  moisture: {lo: 0, hi: 1}\n");
  EXPECT_THROW(load_loop_settings(g), InputError);
  // The selection's and the design's keys: each bad value named with its line.
  const char* cands = "candidates:\n  velocity_bias: {lo: -0.1, hi: 0.1}\n";
  for (const Case& c : {Case{"modes:\n  quick: {resolution_scale: 1.5, repeats: 3, reference_scale: 2.0}\n", "modes.quick.reference_scale", 3},
                        Case{"modes:\n  lab_quick: {resolution_scale: 1.3, repeats: 4, reference_scale: 1.0}\n", "modes.lab_quick.reference_scale", 3},
                        Case{"modes:\n  quick: {resolution_scale: 1.5, repeats: 3, reference_scale: 1.3, floor_repeats: 2}\n", "modes.quick.floor_repeats", 3},
                        Case{"modes:\n  lab_quick: {resolution_scale: 1.3, repeats: 4, floor_repeats: 10}\n", "modes.lab_quick.floor_repeats", 3},
                        Case{"modes:\n  quick: {resolution_scale: 1.5, repeats: 3, reference_scale: 0, resolution_correction: true}\n", "modes.quick.resolution_correction", 3},
                        Case{"modes:\n  lab_quick: {resolution_scale: 1.3, repeats: 4, resolution_correction: true}\n", "modes.lab_quick.resolution_correction", 3},
                        Case{"modes:\n  quick: {resolution_scale: 1.5, repeats: 3, reference_scale: 1.3, floor_repeats: 10, resolution_correction: 2}\n", "modes.quick.resolution_correction", 3},
                        Case{"modes:\n  quick: {resolution_scale: 1.5, repeats: 3, reference_scale: 1.3, resolution_correction: true}\n", "modes.quick.resolution_correction", 3},
                        Case{"decision: {max_effects: 0}\n", "decision.max_effects", 2},
                        Case{"decision:\n  alpha: 0.01\n  alternative_margin: -1\n", "decision.alternative_margin", 4},
                        Case{"design: {diameters_m: [0.015, 0.010], speeds_m_s: [20]}\n", "design.diameters_m", 2},
                        Case{"design: {diameters_m: [0.015]}\n", "design", 2}}) {
    expect_settings_refused(write("crushlab_loop_bad3.yaml", std::string("schema: 1\n") + c.text + cands), c.text, c.key, c.line);
  }
  EXPECT_GT(st.quick.reference_scale, 0.0);
  EXPECT_LT(st.quick.reference_scale, st.quick.resolution_scale);
  EXPECT_GT(st.quick.floor_seeds(), st.quick.repeats);  // the floors from more seeds than the fit's repeats
  EXPECT_FALSE(st.design_diameters_m.empty());
  EXPECT_EQ(st.alternative_margin, 10.0);  // Burnham & Anderson 2002's "essentially no support" beyond
}

// The joint calibration's keys: the assets load; each refusal names its key and line.
TEST(Loop_Settings, JointKeysAreCheckedWithTheirLine) {
  for (const char* f : {"joint.yaml", "paper_joint.yaml", "savonnieres.yaml"}) {
    const LoopSettings st = load_loop_settings(std::string(CRUSHLAB_ASSETS_DIR) + "/loop/" + f);
    EXPECT_TRUE(st.joint.on) << f;
    EXPECT_LE(st.candidates.size(), 6u) << f;
    EXPECT_GE(st.joint.design_points, static_cast<int>(st.candidates.size()) + 2) << f;
  }
  const std::string two = "candidates:\n  strength_scale: {lo: -0.5, hi: 1, grid: [1]}\n  stiffness_scale: {lo: 0, hi: 1, grid: [1]}\n";
  for (const Case& c : {Case{"joint: {design_points: 3}\n", "joint.design_points", 2},
                        Case{"joint: {waves: -1}\n", "joint.waves", 2},
                        Case{"joint: {implausibility: 0.5}\n", "joint.implausibility", 2},
                        Case{"joint: {validation_points: -1}\n", "joint.validation_points", 2},
                        Case{"joint: {design_points: 8, dsign: 1}\n", "joint.dsign", 2},
                        Case{"joint: {}\ndesign: {diameters_m: [0.015], speeds_m_s: [20]}\n", "design", 3}}) {
    expect_settings_refused(write("crushlab_loop_bad_joint.yaml", std::string("schema: 1\n") + c.text + two), c.text, c.key, c.line);
  }
  // Below 0 only for the log factors and only jointly; the rate law's threshold only beside its slope.
  for (const auto& [text, key] : {std::pair<std::string, std::string>{"candidates:\n  strength_scale: {lo: -0.5, hi: 1, grid: [1]}\n", "candidates.strength_scale.lo"},
                                  {"joint: {}\ncandidates:\n  rate_strength: {lo: -0.5, hi: 1, grid: [1]}\n  strength_scale: {lo: 0, hi: 1, grid: [1]}\n",
                                   "candidates.rate_strength.lo"},
                                  {"joint: {}\ncandidates:\n  rate_threshold: {lo: -2, hi: 0, grid: [-1]}\n  strength_scale: {lo: 0, hi: 1, grid: [1]}\n",
                                   "candidates.rate_threshold"}}) {
    const auto h = write("crushlab_loop_bad_joint2.yaml", "schema: 1\n" + text);
    try {
      load_loop_settings(h);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), key) << text << " -> " << e.what();
    }
  }
}

// candidates.NAME.keys: a simulated effect's other parameters held fixed, in every override of it (alone
// and with the rate threshold merged in); a key the effect lacks, one its theta sets, or keys on a
// post-run effect are refused with their line.
TEST(Loop_Settings, CandidateKeysAreHeldFixedInItsRuns) {
  const std::string two = "schema: 1\njoint: {}\ncandidates:\n  rate_strength: {lo: 0, hi: 0.3, grid: [0.1], keys: {averaging_time_s: 5.0e-6, max_factor: 2}}\n"
                          "  rate_threshold: {lo: -6, hi: 0, grid: [-2]}\n";
  const LoopSettings st = load_loop_settings(write("crushlab_loop_keys.yaml", two));
  ASSERT_EQ(st.candidates[0].fixed_keys.size(), 2u);
  EXPECT_EQ(detail::candidate_overrides(st, "rate_strength", 0.1),
            (std::vector<std::string>{"effects.rate_strength={slope_per_decade: 0.10000000000000001, averaging_time_s: 5.0000000000000004e-06, max_factor: 2}"}));
  const std::vector<std::string> both = detail::set_overrides(st, {"rate_strength", "rate_threshold"}, {0.1, -2.0});
  ASSERT_EQ(both.size(), 1u);
  EXPECT_NE(both[0].find("threshold_rate_s: 0.1"), std::string::npos) << both[0];
  EXPECT_NE(both[0].find("averaging_time_s: 5.0000000000000004e-06, max_factor: 2}"), std::string::npos) << both[0];
  const sim::Scenario sc = sim::load_scenario(std::string(CRUSHLAB_ASSETS_DIR) + "/scenarios/impact.yaml", both, std::nullopt, false);
  EXPECT_DOUBLE_EQ(sc.effects.rate_strength.averaging_time_s, 5.0e-6);
  EXPECT_DOUBLE_EQ(sc.effects.rate_strength.max_factor, 2.0);
  EXPECT_DOUBLE_EQ(sc.effects.rate_strength.threshold_rate_s, 0.1);
  for (const Case& c : {Case{"  rate_strength: {lo: 0, hi: 1, grid: [1], keys: {averaging_tme_s: 1.0e-6}}\n", "candidates.rate_strength.keys.averaging_tme_s", 3},
                        Case{"  rate_strength: {lo: 0, hi: 1, grid: [1], keys: {slope_per_decade: 0.2}}\n", "candidates.rate_strength.keys.slope_per_decade", 3},
                        Case{"  rate_strength: {lo: 0, hi: 1, grid: [1], keys: {max_factor: fast}}\n", "candidates.rate_strength.keys.max_factor", 3},
                        Case{"  velocity_bias: {lo: -0.1, hi: 0.1, keys: {max_factor: 2}}\n", "candidates.velocity_bias.keys", 3}})
    expect_settings_refused(write("crushlab_loop_bad_keys.yaml", std::string("schema: 1\ncandidates:\n") + c.text), c.text, c.key, c.line);
}

// The verdict's wholesale rule (loop_verdict.cpp): fines_lost fitted at 1, or its interval reaching 1, is a
// model discrepancy; an interval short of 1 is a lab effect; a candidate without a wholesale value never is.
TEST(Loop_Verdict, MeasurementEffectReachingItsWholesaleValueIsAModelDiscrepancy) {
  const LoopSettings st = load_loop_settings(std::string(CRUSHLAB_ASSETS_DIR) + "/loop/loop.yaml");
  const auto find = [&st](const std::string& n) { return *std::find_if(st.candidates.begin(), st.candidates.end(), [&n](const LoopCandidate& c) { return c.name == n; }); };
  const LoopCandidate fines = find("fines_lost"), bias = find("velocity_bias");
  EXPECT_EQ(fines.wholesale_at, 1.0);
  EXPECT_NE(detail::wholesale_discrepancy(fines, 0.997, 0.99, 1.0, 0.01).find("removes model output wholesale"), std::string::npos);
  EXPECT_NE(detail::wholesale_discrepancy(fines, 0.912, 0.688, 1.0, 0.01).find("its interval reaching 1"), std::string::npos);  // the paper's stepwise fit
  EXPECT_EQ(detail::wholesale_discrepancy(fines, 0.30, 0.20, 0.40, 0.01), "");
  EXPECT_EQ(detail::wholesale_discrepancy(fines, 0.90, 0.80, 0.985, 0.01), "");  // short of 1 by more than the tolerance
  EXPECT_EQ(detail::wholesale_discrepancy(bias, 0.1, -0.2, 1.0, 0.01), "");
}

TEST(Loop_Settings, ResolutionScaleKeepsBulkStiffnessAndStrength) {
  // Radii x 2, stiffness per area / 2: a bond's stiffness k A / (r_a + r_b) grows with r like E r,
  // the same as a continuum's over a piece of that size; strengths (Pa) stay.
  const std::string file = std::string(CRUSHLAB_ASSETS_DIR) + "/scenarios/impact.yaml";
  const auto base = sim::load_scenario(file, {}, std::nullopt, false);
  const auto s = sim::load_scenario(file, resolution_overrides(file, 2.0), std::nullopt, false);
  ASSERT_EQ(s.particle.spec.sub_radii_m.size(), base.particle.spec.sub_radii_m.size());
  for (size_t i = 0; i < s.particle.spec.sub_radii_m.size(); ++i)
    EXPECT_DOUBLE_EQ(s.particle.spec.sub_radii_m[i], 2.0 * base.particle.spec.sub_radii_m[i]);
  for (size_t k = 0; k < s.bond_classes.size(); ++k) {
    EXPECT_DOUBLE_EQ(s.bond_classes[k].disc_radius_m, 2.0 * base.bond_classes[k].disc_radius_m);
    EXPECT_DOUBLE_EQ(s.bond_classes[k].normal_stiffness_n_m3, 0.5 * base.bond_classes[k].normal_stiffness_n_m3);
    EXPECT_DOUBLE_EQ(s.bond_classes[k].shear_stiffness_n_m3, 0.5 * base.bond_classes[k].shear_stiffness_n_m3);
    EXPECT_DOUBLE_EQ(s.bond_classes[k].normal_strength_pa, base.bond_classes[k].normal_strength_pa);
  }
  EXPECT_TRUE(resolution_overrides(file, 1.0).empty());
}

TEST(Loop_Measured, PaperObservationsLoadAsConditions) {
  const MeasuredData d = load_measured(std::string(CRUSHLAB_ASSETS_DIR) + "/measured/paper.yaml");
  ASSERT_EQ(d.conditions.size(), 8u);
  EXPECT_EQ(d.conditions[0].name, "d15_v20");
  ASSERT_TRUE(d.conditions[0].pieces.has_value());
  EXPECT_DOUBLE_EQ(d.conditions[0].pieces->mean, 2.0);
  ASSERT_TRUE(d.conditions[4].mass_share.has_value());
  EXPECT_FALSE(d.conditions[4].pieces.has_value());
  EXPECT_DOUBLE_EQ(d.conditions[4].mass_share_lo_mm, 4.75);
  EXPECT_DOUBLE_EQ(d.conditions[4].mass_share_hi_mm, 13.2);
  EXPECT_NEAR(d.conditions[4].mass_share->sem(), 0.144, 1e-12);  // n = 1: one statement
}

TEST(Loop_Measured, MaterialConditionsLoadWithTheirTestsAndRanges) {
  const std::string assets = CRUSHLAB_ASSETS_DIR;
  const MeasuredData d = load_measured(std::vector<fs::path>{assets + "/measured/paper.yaml", assets + "/measured/limestone.yaml"});
  ASSERT_EQ(d.conditions.size(), 9u);  // the paper's eight impacts, then the rock tests
  const MeasuredCondition& m = d.conditions.back();
  EXPECT_TRUE(m.is_material());
  EXPECT_FALSE(d.conditions[0].is_material());
  EXPECT_EQ(m.ucs_test.filename(), "ucs.yaml");
  EXPECT_EQ(m.brazilian_test.filename(), "brazilian.yaml");
  EXPECT_TRUE(m.file.find("limestone.yaml") != std::string::npos);
  ASSERT_TRUE(m.ucs_mpa && m.strength_ratio && m.young_gpa && m.poisson_ratio);
  EXPECT_DOUBLE_EQ(m.ucs_mpa->mean, 140.0);                    // a range [30, 250] as a uniform over it
  EXPECT_NEAR(m.ucs_mpa->sem(), 220.0 / std::sqrt(12.0), 1e-12);
  EXPECT_EQ(m.ucs_mpa->n, 1);
  EXPECT_DOUBLE_EQ(m.strength_ratio->mean, 15.0);
  EXPECT_NE(d.source_file.find(" + "), std::string::npos);
  // The same file twice: its condition names repeat across the files.
  EXPECT_THROW(load_measured(std::vector<fs::path>{assets + "/measured/limestone.yaml", assets + "/measured/limestone.yaml"}), InputError);

  const std::string ucs = assets + "/material_tests/ucs.yaml", bts = assets + "/material_tests/brazilian.yaml";
  const std::string head = "schema: 2\nconditions:\n  - name: rock\n";
  expect_refused({BadCase{head + "    material_tests: {ucs: " + ucs + "}\n    strength_ratio: {range: [10, 20]}\n", "conditions.0.strength_ratio", 5},  // needs a Brazilian test
                        BadCase{head + "    material_tests: {ucs: " + bts + "}\n    ucs_mpa: 50\n", "conditions.0.material_tests.ucs", 4},             // a Brazilian file as ucs
                        BadCase{head + "    material_tests: {ucs: " + ucs + "}\n    ucs_mpa: {range: [250, 30]}\n", "conditions.0.ucs_mpa.range", 5},
                        BadCase{head + "    material_tests: {ucs: " + ucs + "}\n    diameter_m: 0.015\n    ucs_mpa: 50\n", "conditions.0.diameter_m", 5},
                        BadCase{head + "    material_tests: {ucs: " + ucs + "}\n", "conditions.0", 3},                                                       // no macro value
                        BadCase{head + "    material_tests: {ucs: /nonexistent/ucs.yaml}\n    ucs_mpa: 50\n", "conditions.0.material_tests.ucs", 4},
                        BadCase{head + "    diameter_m: 0.015\n    speed_m_s: 20\n    ucs_mpa: 50\n", "conditions.0.ucs_mpa", 6},                          // an impact with a rock value
                        BadCase{head + "    repeats: 3\n    material_tests: {ucs: " + ucs + "}\n    ucs_mpa: 50\n", "conditions.0.repeats", 4},
                        BadCase{head + "    material_tests: {ucs: " + ucs + ", brazilian: " + bts + "}\n    ucs_mpa: 50\n    tensile_mpa: 5\n    strength_ratio: 10\n",
                             "conditions.0.strength_ratio", 7},                                                                                       // three for two
                        BadCase{head + "    material_tests: {ucs: " + ucs + "}\n    poisson_ratio: {range: [0.3, 0.7]}\n", "conditions.0.poisson_ratio", 5},
                        BadCase{head + "    material_tests: {ucs: " + ucs + "}\n    ucs_mpa: {range: [-20, 40]}\n", "conditions.0.ucs_mpa", 5}}, "crushlab_measured_rock_bad.yaml");
}

TEST(Loop_Measured, DynamicStrengthsCarryEveryScatter) {
  // assets/measured/savonnieres.yaml: the six static UCS tests as repeats, the twelve SHPB tests each
  // with its gauges' spread, the specimen scatter (14.4 %) and its strain rate's spread through the
  // data's own log-linear trend, in quadrature — recomputed here from the source CSV's columns.
  const std::string assets = CRUSHLAB_ASSETS_DIR;
  const MeasuredData d = load_measured(fs::path(assets + "/measured/savonnieres.yaml"));
  ASSERT_EQ(d.conditions.size(), 2u);
  const MeasuredCondition& st = d.conditions[0];
  ASSERT_TRUE(st.ucs_mpa && st.young_gpa && st.poisson_ratio);
  EXPECT_EQ(st.ucs_mpa->n, 6);
  EXPECT_NEAR(st.ucs_mpa->mean, 17.5, 1e-12);
  const MeasuredCondition& dy = d.conditions[1];
  EXPECT_TRUE(dy.is_material());
  EXPECT_EQ(dy.shpb_test.filename(), "shpb_loop.yaml");
  ASSERT_EQ(dy.dynamic_strength.size(), 12u);
  std::ifstream csv(assets + "/measured/savonnieres_limestone/strength.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<double> rate, rate_sd, s, s_sd;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream in(line);
    for (std::string x; std::getline(in, x, ',');) f.push_back(x);
    if (f[1] != "SHPB") continue;
    s.push_back(std::stod(f[6])), s_sd.push_back(std::stod(f[7])), rate.push_back(std::stod(f[8])), rate_sd.push_back(std::stod(f[9]));
  }
  ASSERT_EQ(s.size(), 12u);
  double mx = 0.0, my = 0.0;
  for (size_t i = 0; i < s.size(); ++i) mx += std::log10(rate[i]) / 12.0, my += s[i] / 12.0;
  double sxy = 0.0, sxx = 0.0;
  for (size_t i = 0; i < s.size(); ++i) sxy += (std::log10(rate[i]) - mx) * (s[i] - my), sxx += std::pow(std::log10(rate[i]) - mx, 2);
  const double b = sxy / sxx;  // MPa per decade
  EXPECT_NEAR(b, 14.01, 0.01);
  const double a = my - b * mx;  // MPa at 1 /s: the trend of Rae et al.'s strengths, a + b log10 rate
  EXPECT_NEAR(a, 2.491, 0.01);
  for (size_t i = 0; i < s.size(); ++i) {
    const DynamicStrength& x = dy.dynamic_strength[i];
    EXPECT_DOUBLE_EQ(x.strain_rate_s, rate[i]);
    EXPECT_DOUBLE_EQ(x.strength_mpa.mean, s[i]);
    // The specimen scatter at the trend's strength, not at the test's own (Neyman's chi2 would weigh
    // the low tests most).
    const double trend = a + b * std::log10(rate[i]);
    const double sd = std::sqrt(s_sd[i] * s_sd[i] + std::pow(0.144 * trend, 2) + std::pow(b * rate_sd[i] / (rate[i] * std::log(10.0)), 2));
    EXPECT_NEAR(x.strength_mpa.sem(), sd, 1e-9 * sd) << x.test;
  }
  // Refusals: a rate outside the shpb test's rates (no extrapolation), no specimen scatter, strengths
  // without an shpb test, an shpb test without strengths.
  const std::string shpb = assets + "/material_tests/shpb_loop.yaml", ucs = assets + "/material_tests/ucs.yaml";
  const std::string head = "schema: 2\nconditions:\n  - name: rock\n";
  const std::string one = "    dynamic_strength_mpa:\n      - {test: a, strain_rate_s: 100, strength_mpa: 30}\n";
  expect_refused({BadCase{head + "    material_tests: {shpb: " + shpb + "}\n    specimen_scatter_rel: 0.1\n    dynamic_strength_mpa:\n"
                                    "      - {test: a, strain_rate_s: 1000, strength_mpa: 30}\n", "conditions.0.dynamic_strength_mpa.0.strain_rate_s", 7},
                        BadCase{head + "    material_tests: {shpb: " + shpb + "}\n" + one, "conditions.0.specimen_scatter_rel", 3},
                        BadCase{head + "    material_tests: {ucs: " + ucs + "}\n    specimen_scatter_rel: 0.1\n" + one, "conditions.0.dynamic_strength_mpa", 7},
                        BadCase{head + "    material_tests: {shpb: " + shpb + "}\n", "conditions.0", 3},
                        BadCase{head + "    material_tests: {shpb: " + shpb + "}\n    specimen_scatter_rel: 1.5\n" + one, "conditions.0.specimen_scatter_rel", 5},
                        BadCase{head + "    material_tests: {shpb: " + shpb + "}\n    specimen_scatter_rel: 0.1\n    dynamic_strength_mpa:\n"
                                    "      - {test: a, strain_rate_s: 100, strength_mpa: 30}\n      - {test: a, strain_rate_s: 200, strength_mpa: 31}\n",
                             "conditions.0.dynamic_strength_mpa.1.test", 8}}, "crushlab_measured_shpb_bad.yaml");
}

// A shot's dynamic strength is the least-squares line of its strengths in log10 rate (the trend the
// measured scatter is stated about): exact for strengths on a line, inside and beyond the rates; for
// strengths off a line, the normal equations hold — the residuals sum to zero and are orthogonal to
// log10 rate — and the line passes through the mean point.
TEST(Loop_Measured, DynamicStrengthIsTheLogLinearTrendOfTheModelsRates) {
  detail::Shot line;
  line.dynamic_rate_s = {400.0, 50.0, 140.0};  // any order
  for (double r : line.dynamic_rate_s) line.dynamic_mpa.push_back(10.0 + 5.0 * std::log10(r));
  for (double r : {50.0, 90.0, 400.0, 20.0, 1000.0}) EXPECT_NEAR(detail::dynamic_strength_at(line, r), 10.0 + 5.0 * std::log10(r), 1e-12) << r;
  detail::Shot s;  // convex, as a weak specimen's: flat, then rising
  s.dynamic_rate_s = {400.0, 50.0, 140.0};
  s.dynamic_mpa = {40.0, 20.0, 21.0};
  double sum = 0.0, sum_x = 0.0, mean_x = 0.0;
  for (size_t i = 0; i < 3; ++i) {
    const double x = std::log10(s.dynamic_rate_s[i]), r = s.dynamic_mpa[i] - detail::dynamic_strength_at(s, s.dynamic_rate_s[i]);
    sum += r, sum_x += r * x, mean_x += x / 3.0;
  }
  EXPECT_NEAR(sum, 0.0, 1e-12);
  EXPECT_NEAR(sum_x, 0.0, 1e-12);
  EXPECT_NEAR(detail::dynamic_strength_at(s, std::pow(10.0, mean_x)), (40.0 + 20.0 + 21.0) / 3.0, 1e-12);
  EXPECT_NEAR(detail::dynamic_strength_at(s, 140.0), 26.935044, 1e-6);  // by hand: 27 + 22.21 x (log10 140 - 2.14905), not the point's 21
  detail::Shot one;
  one.dynamic_rate_s = {100.0};
  one.dynamic_mpa = {30.0};
  EXPECT_EQ(detail::dynamic_strength_at(one, 300.0), 30.0);
  detail::Shot none;
  EXPECT_THROW(detail::dynamic_strength_at(none, 100.0), std::logic_error);
}

}  // namespace

