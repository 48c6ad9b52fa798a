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
      EXPECT_NE(what.find(f.string()), std::string::npos) << c.name << ": " << what;
      EXPECT_NE(what.find(c.key), std::string::npos) << c.name << ": " << what;
      EXPECT_NE(what.find(":" + std::to_string(e.line()) + ":"), std::string::npos) << c.name << ": " << what;
      EXPECT_GT(e.line(), 0) << c.name << ": " << what;
    }
    EXPECT_FALSE(std::filesystem::exists(out)) << c.name;
  }
}
