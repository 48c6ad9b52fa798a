// Virtual material tests (sim/material): the elastic modulus of a
// bonded simple-cubic lattice against its closed form, thread independence, refused set-ups.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "crushlab/core/error.hpp"
#include "test_util.hpp"

using namespace crushlab::sim;

namespace {

std::filesystem::path write_test_file(const std::string& name, const std::string& body) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "crushlab_material_tests";
  std::filesystem::create_directories(dir);
  const std::filesystem::path f = dir / name;
  std::ofstream(f) << body;
  return f;
}

std::string test_yaml(const std::string& specimen, const std::string& loading, const std::string& platens = "") {
  const std::string a = CRUSHLAB_ASSETS_DIR;
  return "schema: 1\ntest: ucs\nmaterial_from: " + a + "/scenarios/impact.yaml\nspecimen: " + specimen + "\nloading: " + loading +
         "\nplatens: " + (platens.empty() ? "{file: " + a + "/meshes/plate.obj, scale: 0.001, material: steel}" : platens) + "\n";
}

std::string tension_yaml(const std::string& specimen, const std::string& loading) {
  return "schema: 1\ntest: tension\nmaterial_from: " + std::string(CRUSHLAB_ASSETS_DIR) + "/scenarios/impact.yaml\nspecimen: " + specimen +
         "\nloading: " + loading + "\n";
}

std::string shpb_yaml(const std::string& loading) {
  const std::string a = CRUSHLAB_ASSETS_DIR;
  return "schema: 1\ntest: shpb\nmaterial_from: " + a + "/scenarios/impact.yaml\nspecimen: {diameter_m: 0.008, length_m: 0.008}\nloading: " + loading +
         "\nplatens: {file: " + a + "/meshes/plate.obj, scale: 0.001, material: steel}\n";
}

// The 8 x 12 mm simple-cubic lattice of one class, no defects, for test `test` (the closed-form checks).
std::filesystem::path lattice_test_file(const std::string& test, const std::string& specimen_extra, const std::string& loading, bool platens,
                                        const std::string& file = "") {
  const std::string a = CRUSHLAB_ASSETS_DIR;
  return write_test_file(file.empty() ? test + "_cubic.yaml" : file, "schema: 1\ntest: " + test + "\nmaterial_from: " + a + "/scenarios/impact.yaml\n"
                         "specimen: {diameter_m: 0.008, length_m: 0.012, packing: cubic, lattice_spacing: 1.02, classes: [red_dark_green], defect_fraction: 0" +
                         specimen_extra + "}\nloading: " + loading + "\n" +
                         (platens ? "platens: {file: " + a + "/meshes/plate.obj, scale: 0.001, material: steel}\n" : ""));
}

// A measured table with a word where a strength belongs (line 3).
std::filesystem::path bad_table() {
  return write_test_file("bad_strength.csv", "test,method,strength_mpa,strength_sd_mpa,strain_rate_s,strain_rate_sd_s,failed\n"
                                             "a,UCS,17.5,0,1e-5,0,Y\nb,SHPB,fast,0,100,5,Y\n");
}

}  // namespace

// A simple-cubic lattice of spheres bonded along its axes, the gaps between them open (no Hertz
// contact), loaded along one axis: each of the N_c columns carries F = S_n A d eps, so
// E = N_c S_n A d / (pi R^2) over the cylinder's cross-section, and nu = 0 (the columns do not couple).
TEST(Sim_MaterialTest, CubicLatticeModulusIsTheClosedForm) {
  const auto f = write_test_file("cubic.yaml", test_yaml("{diameter_m: 0.008, length_m: 0.012, packing: cubic, lattice_spacing: 1.02, "
                                                         "classes: [red_dark_green], defect_fraction: 0}",
                                                         "{platen_speed_m_s: 0.05, max_strain: 0.004, samples: 200, quasi_static_check: false}"));
  const MaterialTestSpec t = load_material_test(f);
  const MaterialCurve c = load_specimen(t, t.platen_speed_m_s, 1);
  const nlohmann::json m = material_macro_values(t, c);
  const BondClass& b = t.material.bond_classes[t.material.bond_class_index("red_dark_green")];
  const double r = t.material.particle.spec.sub_radii_m[0], d = 2.0 * r * 1.02, R = 0.004;
  int columns = 0;
  const int half = static_cast<int>(std::floor((R - r) / d));
  for (int i = -half; i <= half; ++i)
    for (int j = -half; j <= half; ++j) columns += (i * i + j * j) * d * d <= (R - r) * (R - r);
  const double e = columns * b.normal_stiffness_n_m3 * std::numbers::pi * b.disc_radius_m * b.disc_radius_m * d / (std::numbers::pi * R * R);
  ASSERT_EQ(columns, 21);
  EXPECT_NEAR(m["young_modulus_pa"].get<double>(), e, 0.01 * e);
  EXPECT_NEAR(m["poisson_ratio"].get<double>(), 0.0, 1e-6);
  // The platens' strain includes the Hertz compliance of the end contacts: a lower apparent modulus.
  EXPECT_LT(m["young_modulus_platen_strain_pa"].get<double>(), 0.9 * e);
  EXPECT_EQ(c.broken_tension + c.broken_shear, 0);
}

// The modulus and nu on a curve given in closed form: linear to a first peak of 8 MPa at 2 % (E 0.4 GPa,
// nu 0.2), a drop to 5.8 MPa (less than stop_below_peak: the test goes on), then harder again to a higher
// peak of 9 MPa (at 0.16 GPa, its lateral strain at 0.6 of the axial). The band 30-70 % of 9 MPa is
// 2.7-6.3 MPa, which the softened branch passes through again; E and nu are the rising branch's alone.
TEST(Sim_MaterialTest, ModulusIsTheRisingBranchsEvenWhereTheCurveComesBackThroughTheBand) {
  const MaterialTestSpec t = load_material_test(crushlab::test::asset("material_tests/ucs.yaml"));
  MaterialCurve c;
  double lateral = 0.0, last_axial = 0.0;
  auto row = [&](double axial, double stress_pa, double nu) {
    lateral += nu * (axial - last_axial);  // as the gauges report it: nu = d lateral / d axial
    last_axial = axial;
    c.t_s.push_back(static_cast<double>(c.t_s.size()));
    c.axial_strain.push_back(axial);
    c.platen_strain.push_back(1.2 * axial);
    c.lateral_strain.push_back(lateral);
    c.force_n.push_back(stress_pa);
    c.stress_pa.push_back(stress_pa);
    c.bonds_broken.push_back(0);
  };
  const double e = 0.4e9;
  for (int k = 0; k <= 40; ++k) row(0.0005 * k, e * 0.0005 * k, 0.2);              // to 8 MPa at 2 %
  for (int k = 1; k <= 10; ++k) row(0.02 + 0.0005 * k, 8e6 - 0.22e6 * k, 0.6);      // down to 5.8 MPa
  for (int k = 1; k <= 40; ++k) row(0.025 + 0.0005 * k, 5.8e6 + 0.08e6 * k, 0.6);   // up to 9 MPa at 0.4 E
  const nlohmann::json m = material_macro_values(t, c);
  EXPECT_DOUBLE_EQ(m["ucs_pa"].get<double>(), c.stress_pa.back());
  EXPECT_NEAR(m["young_modulus_pa"].get<double>(), e, 1e-6 * e);
  EXPECT_NEAR(m["poisson_ratio"].get<double>(), 0.2, 1e-9);
  EXPECT_NEAR(m["young_modulus_platen_strain_pa"].get<double>(), e / 1.2, 1e-6 * e);
}

// Direct tension of the same lattice: its columns uncoupled, gripped by their end layers; each column
// carries F = S_n A d eps, so E is the closed form above, and every bond of one class (no defects)
// breaks together at sigma_c A: sigma_t = N_c sigma_c A / (pi R^2).
TEST(Sim_MaterialTest, TensionOfACubicLatticeIsTheClosedForm) {
  const auto f = lattice_test_file("tension", ", grip_length_m: 0.0013",
                                    "{grip_speed_m_s: 0.01, ramp_s: 1.0e-4, max_strain: 0.02, samples: 400, stop_below_peak: 0.5, quasi_static_check: false}", false);
  const MaterialTestSpec t = load_material_test(f);
  const Scenario s = material_test_scenario(t, t.platen_speed_m_s);
  int gripped = 0;
  for (const auto& sp : s.spheres) gripped += sp.fixed;
  ASSERT_EQ(gripped, 2 * 21);  // one layer at each end
  const MaterialCurve c = load_specimen(t, t.platen_speed_m_s, 2);
  const nlohmann::json m = material_macro_values(t, c);
  const BondClass& b = t.material.bond_classes[t.material.bond_class_index("red_dark_green")];
  const double r = t.material.particle.spec.sub_radii_m[0], d = 2.0 * r * 1.02, R = 0.004, area = std::numbers::pi * b.disc_radius_m * b.disc_radius_m;
  const double e = 21 * b.normal_stiffness_n_m3 * area * d / (std::numbers::pi * R * R);
  const double st = 21 * b.normal_strength_pa * area / (std::numbers::pi * R * R);
  std::printf("[tension] E %.4g GPa (closed form %.4g), sigma_t %.4g MPa (closed form %.4g), nu %.3g, bonds broken %ld/%ld\n",
              1e-9 * m["young_modulus_pa"].get<double>(), 1e-9 * e, 1e-6 * m["direct_tensile_strength_pa"].get<double>(), 1e-6 * st,
              m["poisson_ratio"].get<double>(), c.broken_tension, c.broken_shear);
  EXPECT_NEAR(m["young_modulus_pa"].get<double>(), e, 0.01 * e);
  EXPECT_NEAR(m["poisson_ratio"].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(m["direct_tensile_strength_pa"].get<double>(), st, 0.02 * st);
  EXPECT_GE(c.broken_tension, 21);
  EXPECT_EQ(c.broken_shear, 0);
}

// The rate law in a quasi-static test that stands for a slower lab test (loading.physical_rate_s): the
// lattice's columns pulled apart, each bond of a column opening at the same rate, 2 v / ((layers - 1) 2 r)
// over r_a + r_b = 2 r; the law (eps_dot_t = 1e-3 /s, a = 0.5) sees that rate times physical / nominal
// (nominal: 2 v over the length between the grips), and every bond breaks at DIF sigma_c together.
TEST(Sim_MaterialTest, RateLawSeesThePhysicalRateOfAQuasiStaticTest) {
  // Averaged over 2 ms (35 periods of the columns' vibration, a sixth of the 13 ms to failure): at the step's own
  // rate a vibrating bond peaks where its elongation turns, at ~5e-4 /s here, and the law would not act.
  const std::string law = "effects.rate_strength={threshold_rate_s: 1.0e-3, slope_per_decade: 0.5, averaging_time_s: 2.0e-3}";
  const auto f = lattice_test_file("tension", ", grip_length_m: 0.0013",
                                    "{grip_speed_m_s: 0.01, ramp_s: 1.0e-4, max_strain: 0.06, samples: 400, stop_below_peak: 0.5, quasi_static_check: false}", false,
                                    "tension_rate_cubic.yaml");
  auto strength = [&](const std::vector<std::string>& test_set, const std::vector<std::string>& material_set, double speed_m_s, double* scale) {
    const MaterialTestSpec t = load_material_test(f, test_set, material_set);
    *scale = material_test_scenario(t, speed_m_s).effects.rate_strength.rate_scale;
    return material_macro_values(t, load_specimen(t, speed_m_s, 2))["direct_tensile_strength_pa"].get<double>();
  };
  double scale_plain, scale_law, scale_slow, scale_fast;
  const double plain = strength({}, {}, 0.01, &scale_plain);
  const double law_sim = strength({}, {law}, 0.01, &scale_law);                                  // the simulated rate
  const double law_slow = strength({"loading.physical_rate_s=1.0e-5"}, {law}, 0.01, &scale_slow);  // a lab test at 1e-5 /s
  const double law_fast = strength({"loading.physical_rate_s=20"}, {law}, 0.005, &scale_fast);     // at 20 /s, run at half speed
  const MaterialTestSpec t = load_material_test(f);
  const Scenario s = material_test_scenario(t, 0.01);
  int layers = 0;
  for (const auto& sp : s.spheres) layers += std::abs(sp.position_m.x()) < 1e-9 && std::abs(sp.position_m.y()) < 1e-9;
  const double r = t.material.particle.spec.sub_radii_m[0];
  double lo = 1e300, hi = -1e300;
  for (const auto& sp : s.spheres) lo = std::min(lo, sp.position_m.z() - r), hi = std::max(hi, sp.position_m.z() + r);
  const double nominal_s = 2.0 * 0.01 / (hi - lo - 2.0 * 0.0013), bond_rate_s = 2.0 * 0.01 / ((layers - 1) * 2.0 * r);
  auto dif = [](double rate_s) { return 1.0 + 0.5 * std::log10(rate_s / 1.0e-3); };
  std::printf("[physical rate] %d layers, bond rate %.4g /s (nominal %.4g): sigma_t %.4g MPa plain, x%.4f at the simulated rate (DIF %.4f), "
              "x%.6f as a 1e-5 /s test, x%.4f as a 20 /s test (DIF %.4f)\n", layers, bond_rate_s, nominal_s, 1e-6 * plain, law_sim / plain,
              dif(bond_rate_s), law_slow / plain, law_fast / plain, dif(bond_rate_s * 20.0 / nominal_s));
  EXPECT_EQ(scale_plain, 1.0);
  EXPECT_EQ(scale_law, 1.0);
  EXPECT_NEAR(scale_slow, 1.0e-5 / nominal_s, 1e-12 / nominal_s);
  EXPECT_NEAR(scale_fast, 20.0 / (0.5 * nominal_s), 1e-9);
  EXPECT_NEAR(law_sim / plain, dif(bond_rate_s), 0.01 * dif(bond_rate_s));
  EXPECT_EQ(law_slow, plain);  // every bond's rate seen below the threshold: the law's factor is exactly 1
  EXPECT_NEAR(law_fast / plain, dif(bond_rate_s * 20.0 / nominal_s), 0.01 * dif(bond_rate_s * 20.0 / nominal_s));
}

// SHPB on the lattice: the far platen feels the load once the elastic wave has crossed the specimen,
// after (layers - 1) d / c, c = d sqrt(k_n / m) the long-wave speed of a chain of bonded spheres.
TEST(Sim_MaterialTest, ShpbFarEndWaitsForTheElasticWave) {
  const auto f = lattice_test_file("shpb", "", "{strain_rates_s: [100], static_rate_s: 5, ramp_s: 2.0e-6, max_strain: 0.008, samples: 800}", true);
  const MaterialTestSpec t = load_material_test(f);
  const Scenario s = material_test_scenario(t, shpb_platen_speed_m_s(t, 100.0));
  EXPECT_DOUBLE_EQ(s.walls[0].velocity_m_s.z(), 0.0);       // the far platen at rest
  EXPECT_DOUBLE_EQ(s.walls[1].velocity_m_s.z(), -1.2);      // 100 /s x 12 mm
  const MaterialCurve c = load_specimen(t, s, 2);
  const BondClass& b = t.material.bond_classes[t.material.bond_class_index("red_dark_green")];
  const double r = t.material.particle.spec.sub_radii_m[0], d = 2.0 * r * 1.02;
  const double mass = sphere_mass_kg(s.materials[s.spheres[0].material].density_kg_m3, r);
  const double speed = d * std::sqrt(b.normal_stiffness_n_m3 * std::numbers::pi * b.disc_radius_m * b.disc_radius_m / mass);
  int layers = 0;
  for (const auto& sp : s.spheres) layers += std::abs(sp.position_m.x()) < 1e-9 && std::abs(sp.position_m.y()) < 1e-9;
  const double transit = (layers - 1) * d / speed;
  // First arrival: the first rows with each end's force above 0.1 % of the near end's peak (a discrete
  // chain spreads the front behind its speed c: at 1 % the far end reads 15 % later, at 10 % 40 %).
  double near_at = -1, far_at = -1;
  double near_peak = 0.0;
  for (double v : c.force_near_n) near_peak = std::max(near_peak, v);
  for (size_t k = 0; k < c.t_s.size(); ++k) {
    if (near_at < 0 && c.force_near_n[k] > 0.001 * near_peak) near_at = c.t_s[k];
    if (far_at < 0 && c.force_far_n[k] > 0.001 * near_peak) far_at = c.t_s[k];
  }
  std::printf("[shpb] %d layers, wave speed %.1f m/s: transit %.3g us; far end %.3g us after the near one\n", layers, speed, 1e6 * transit,
              1e6 * (far_at - near_at));
  ASSERT_GT(near_at, 0.0);
  ASSERT_GT(far_at, near_at);
  EXPECT_NEAR(far_at - near_at, transit, 0.1 * transit);
  const nlohmann::json m = material_macro_values(t, c);
  EXPECT_TRUE(m.contains("equilibrium_ratio_at_peak"));
  EXPECT_TRUE(m.contains("strain_rate_at_failure_s"));
}

// The loading curve does not depend on the thread count (a specimen above the engine's serial size).
TEST(Sim_MaterialTest, SameCurveOnOneAndTwoThreads) {
  const auto f = write_test_file("threads.yaml", test_yaml("{diameter_m: 0.010, length_m: 0.014}",
                                                           "{platen_speed_m_s: 0.1, max_strain: 0.006, samples: 60, quasi_static_check: false}"));
  const MaterialTestSpec t = load_material_test(f);
  const MaterialCurve one = load_specimen(t, t.platen_speed_m_s, 1), two = load_specimen(t, t.platen_speed_m_s, 2);
  ASSERT_GT(material_test_scenario(t, 0.1).spheres.size(), 512u);
  ASSERT_EQ(one.stress_pa.size(), two.stress_pa.size());
  for (size_t k = 0; k < one.stress_pa.size(); ++k) {
    EXPECT_EQ(one.stress_pa[k], two.stress_pa[k]) << "row " << k;
    EXPECT_EQ(one.axial_strain[k], two.axial_strain[k]) << "row " << k;
  }
  EXPECT_GT(one.stress_pa.back(), 0.0);
}

// Impossible set-ups are refused with the file, the line and the key, before anything is written.
TEST(Sim_MaterialTest, ImpossibleSetUpsAreRefused) {
  const std::string spec = "{diameter_m: 0.008, length_m: 0.012}";
  struct Case { std::string name, yaml, key; };
  const std::string a = CRUSHLAB_ASSETS_DIR;
  const std::vector<Case> cases = {
      {"zero_speed", test_yaml(spec, "{platen_speed_m_s: 0}"), "loading.platen_speed_m_s"},
      {"negative_speed", test_yaml(spec, "{platen_speed_m_s: -0.05}"), "loading.platen_speed_m_s"},
      {"overlapping_platens", test_yaml(spec, "{platen_speed_m_s: 0.05, gap_m: -1.0e-4}"), "loading.gap_m"},
      {"no_bonds", test_yaml("{diameter_m: 0.008, length_m: 0.012, packing: cubic, lattice_spacing: 1.2}", "{platen_speed_m_s: 0.05}"), "specimen"},
      {"small_platens", test_yaml(spec, "{platen_speed_m_s: 0.05}", "{file: " + a + "/meshes/plate.obj, scale: 0.00005, material: steel}"), "platens.file"},
      {"unknown_key", test_yaml(spec, "{platen_speed_m_s: 0.05, speed: 1}"), "loading"},
      {"tiny_specimen", test_yaml("{diameter_m: 0.002, length_m: 0.012}", "{platen_speed_m_s: 0.05}"), "specimen"},
      {"tension_platens", tension_yaml("{diameter_m: 0.008, length_m: 0.016}", "{grip_speed_m_s: 0.01}") + "platens: {file: x.obj, material: steel}\n", "platens"},
      {"tension_long_grips", tension_yaml("{diameter_m: 0.008, length_m: 0.016, grip_length_m: 0.007}", "{grip_speed_m_s: 0.01}"), "specimen.grip_length_m"},
      {"tension_platen_speed", tension_yaml("{diameter_m: 0.008, length_m: 0.016}", "{platen_speed_m_s: 0.01}"), "loading"},
      {"shpb_no_rates", shpb_yaml("{static_rate_s: 5}"), "loading.strain_rates_s"},
      {"shpb_decreasing", shpb_yaml("{strain_rates_s: [100, 50]}"), "loading.strain_rates_s"},
      {"shpb_static_fast", shpb_yaml("{strain_rates_s: [50], static_rate_s: 80}"), "loading.static_rate_s"},
      {"physical_rate_zero", test_yaml(spec, "{platen_speed_m_s: 0.05, physical_rate_s: 0}"), "loading.physical_rate_s"},
      {"shpb_physical_rate", shpb_yaml("{strain_rates_s: [50], physical_rate_s: 1.0e-5}"), "loading"},
      {"shpb_static_physical_fast", shpb_yaml("{strain_rates_s: [50], static_rate_s: 2, static_physical_rate_s: 3}"), "loading.static_physical_rate_s"},
      {"shpb_bad_measured", shpb_yaml("{strain_rates_s: [50]}") + "measured: " + bad_table().string() + "\n", "strength_mpa"},
  };
  for (const Case& c : cases) {
    const auto f = write_test_file(c.name + ".yaml", c.yaml);
    const std::filesystem::path out = std::filesystem::temp_directory_path() / ("crushlab_refused_" + c.name);
    std::filesystem::remove_all(out);
    try {
      const MaterialTestSpec t = load_material_test(f);
      MaterialTestOptions opt;
      opt.out_dir = out;
      run_material_test(t, opt);
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const crushlab::InputError& e) {
      const std::string what = e.what();
      const std::string named = c.name == "shpb_bad_measured" ? bad_table().string() : f.string();  // the table itself is named
      EXPECT_NE(what.find(named), std::string::npos) << c.name << ": " << what;
      EXPECT_NE(what.find(c.key), std::string::npos) << c.name << ": " << what;
      EXPECT_NE(what.find(":" + std::to_string(e.line()) + ":"), std::string::npos) << c.name << ": " << what;
      EXPECT_GT(e.line(), 0) << c.name << ": " << what;
    }
    EXPECT_FALSE(std::filesystem::exists(out)) << c.name;
  }
}
