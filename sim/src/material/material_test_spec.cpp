// Reading a material-test file (material_test.hpp; keys in assets/README.md, "Material tests").
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <set>

#include "crushlab/core/settings_reader.hpp"
#include "crushlab/sim/material/material_test.hpp"
#include "../scenario/scenario_parts.hpp"

namespace crushlab::sim {

using core::kPositive;

const char* material_test_name(MaterialTestKind k) {
  switch (k) {
    case MaterialTestKind::Ucs: return "ucs";
    case MaterialTestKind::Brazilian: return "brazilian";
    case MaterialTestKind::Platen: return "platen";
    case MaterialTestKind::Tension: return "tension";
    case MaterialTestKind::Shpb: return "shpb";
  }
  return "?";
}

namespace {

int line_of(const YAML::Node& n) { return n.IsDefined() && !n.Mark().is_null() ? n.Mark().line + 1 : 0; }

void read_specimen(const core::SettingsReader& r, const YAML::Node& root, MaterialTestSpec& t) {
  const CohesiveParticleSpec& ps = t.material.particle.spec;
  t.classes = ps.part_classes;
  t.defect_fraction = ps.defect_fraction;
  YAML::Node n = root["specimen"];
  t.line_of_specimen = line_of(n);
  if (t.kind == MaterialTestKind::Platen) {
    if (n.IsDefined() && !n.IsNull()) r.fail(n, "specimen", "expected no specimen for the platen test (it crushes the scenario's cohesive particle)");
    return;
  }
  r.require_map(n, "specimen");
  if (t.kind == MaterialTestKind::Tension)
    r.keys(n, "specimen", {"diameter_m", "length_m", "packing", "lattice_spacing", "classes", "defect_fraction", "grip_length_m"});
  else
    r.keys(n, "specimen", {"diameter_m", "length_m", "packing", "lattice_spacing", "classes", "defect_fraction"});
  t.diameter_m = r.number(n, "specimen", "diameter_m", std::nullopt, kPositive, "> 0 (m)");
  t.length_m = r.number(n, "specimen", "length_m", std::nullopt, kPositive, "> 0 (m)");
  const std::string packing = r.text(n, "specimen", "packing", "random");
  if (packing != "random" && packing != "cubic") r.fail(n["packing"], "specimen.packing", "expected random or cubic, got " + packing);
  t.cubic = packing == "cubic";
  t.lattice_spacing = r.number(n, "specimen", "lattice_spacing", 1.025, [](double v) { return v >= 1.0 && v <= 2.0; }, "in [1, 2]");
  const double rmax = *std::max_element(ps.sub_radii_m.begin(), ps.sub_radii_m.end());
  if (t.diameter_m < 6.0 * rmax || t.length_m < 4.0 * rmax)
    r.fail(n, "specimen", fmt::format("expected a specimen at least 3 sub-sphere diameters wide and 2 long (sub-spheres up to {:g} m)", rmax));
  if (t.kind == MaterialTestKind::Tension) {  // the grips: by default two sub-sphere diameters at each end
    t.grip_length_m = r.number(n, "specimen", "grip_length_m", 4.0 * rmax, kPositive, "> 0 (m)");
    if (!(2.0 * t.grip_length_m + 4.0 * rmax <= t.length_m))
      r.fail(n, "specimen.grip_length_m", fmt::format("expected grips that leave at least 2 sub-sphere diameters free between them ({:g} m long specimen)", t.length_m));
  }
  {  // the packing's size before it is attempted (the material's target solid fraction, equal numbers of each radius)
    double mean_r3 = 0.0;
    for (double rr : ps.sub_radii_m) mean_r3 += rr * rr * rr / static_cast<double>(ps.sub_radii_m.size());
    const double count = ps.solid_fraction * 0.25 * t.diameter_m * t.diameter_m * t.length_m / (4.0 / 3.0 * mean_r3);
    if (!(count <= 2.0e6))
      r.fail(n, "specimen", fmt::format("expected a specimen of at most 2,000,000 sub-spheres; its size and the material's sub_radii_m give about {:.3g}", count));
  }
  YAML::Node cl = n["classes"];
  if (cl.IsDefined() && !cl.IsNull()) {
    if (!cl.IsSequence() || cl.size() == 0) r.fail(cl, "specimen.classes", "expected a list of bond class names");
    t.classes.clear();
    for (const auto& e : cl) {
      if (!e.IsScalar()) r.fail(e, "specimen.classes", "expected a list of bond class names");
      const int c = t.material.bond_class_index(e.Scalar());
      if (c < 0) r.fail(cl, "specimen.classes", fmt::format("expected bond class names of {}, '{}' is not one", t.material.source_file, e.Scalar()));
      t.classes.push_back(c);
    }
  }
  t.defect_fraction = r.number(n, "specimen", "defect_fraction", ps.defect_fraction, [](double v) { return v >= 0.0 && v <= 1.0; }, "in [0, 1]");
}

void read_loading(const core::SettingsReader& r, const YAML::Node& root, MaterialTestSpec& t) {
  YAML::Node n = r.child(root, "", "loading", true);
  t.line_of_loading = line_of(n);
  const bool shpb = t.kind == MaterialTestKind::Shpb, tension = t.kind == MaterialTestKind::Tension;
  const char* speed_key = tension ? "grip_speed_m_s" : "platen_speed_m_s";
  if (shpb)
    r.keys(n, "loading", {"strain_rates_s", "static_rate_s", "static_physical_rate_s", "ramp_s", "gap_m", "max_strain", "samples", "stop_below_peak"});
  else
    r.keys(n, "loading", {speed_key, "physical_rate_s", "ramp_s", "gap_m", "stop_below_peak", "max_strain", "samples", "quasi_static_check"});
  if (shpb) {
    const YAML::Node rates = r.child(n, "loading", "strain_rates_s", true);
    if (!rates.IsSequence() || rates.size() == 0) r.fail(rates, "loading.strain_rates_s", "expected a list of strain rates (1/s)");
    for (const auto& v : rates) {
      t.strain_rates_s.push_back(r.number(v, "loading.strain_rates_s", [](double x) { return x > 0.0 && x <= 1.0e5; }, "in (0, 1e5] (1/s)"));
      if (t.strain_rates_s.size() > 1 && !(t.strain_rates_s.back() > t.strain_rates_s[t.strain_rates_s.size() - 2]))
        r.fail(v, "loading.strain_rates_s", "expected increasing rates");
    }
    t.static_rate_s = r.number(n, "loading", "static_rate_s", 5.0, [](double x) { return x > 0.0 && x <= 100.0; }, "in (0, 100] (1/s)");
    if (!(t.static_rate_s < t.strain_rates_s.front()))
      r.fail(n["static_rate_s"] ? n["static_rate_s"] : n, "loading.static_rate_s", "expected a rate below the first of strain_rates_s");
    t.physical_rate_s = r.number(n, "loading", "static_physical_rate_s", 0.0, [&t](double x) { return x > 0.0 && x <= t.static_rate_s; },
                                 "in (0, static_rate_s] (1/s): the lab's quasi-static rate the static reference stands for");
    t.platen_speed_m_s = shpb_platen_speed_m_s(t, t.strain_rates_s.front());
    t.quasi_static_check = false;  // its own static reference instead
  } else {
    t.platen_speed_m_s = r.number(n, "loading", speed_key, std::nullopt, [](double v) { return v > 0.0 && v <= 10.0; },
                                  tension ? "in (0, 10] (m/s, each grip away from the other)" : "in (0, 10] (m/s, each platen towards the other)");
    t.quasi_static_check = r.flag(n, "loading", "quasi_static_check", true);
    t.physical_rate_s = r.number(n, "loading", "physical_rate_s", 0.0, [](double x) { return x > 0.0 && x <= 100.0; },
                                 "in (0, 100] (1/s): the lab test's strain rate this quasi-static run stands for");
  }
  t.ramp_s = r.number(n, "loading", "ramp_s", shpb ? 5.0e-6 : 2.0e-4, core::kNonNegative, ">= 0 (s)");
  t.gap_m = r.number(n, "loading", "gap_m", 1.0e-5, kPositive, "> 0 (m): the platens start clear of the specimen");
  t.stop_below_peak = r.number(n, "loading", "stop_below_peak", 0.7, [](double v) { return v > 0.0 && v < 1.0; }, "in (0, 1)");
  t.max_strain = r.number(n, "loading", "max_strain", 0.05, [](double v) { return v > 0.0 && v <= 0.5; }, "in (0, 0.5]");
  t.samples = static_cast<int>(r.integer(n, "loading", "samples", 500, 10, 100000));
}

void read_platens(const core::SettingsReader& r, const YAML::Node& root, const std::filesystem::path& base, MaterialTestSpec& t) {
  if (t.kind == MaterialTestKind::Tension) {  // gripped by its own end sub-spheres
    if (root["platens"].IsDefined() && !root["platens"].IsNull()) r.fail(root["platens"], "platens", "expected no platens for the tension test (its ends are the grips)");
    return;
  }
  YAML::Node n = r.child(root, "", "platens", true);
  t.line_of_platens = line_of(n);
  r.keys(n, "platens", {"file", "scale", "material"});
  t.platen_file = std::filesystem::absolute(base / r.text(n, "platens", "file", std::nullopt)).lexically_normal();
  t.platen_scale = r.number(n, "platens", "scale", 1.0, kPositive, "> 0 (metres per file unit)");
  const std::string mat = r.text(n, "platens", "material", std::nullopt);
  t.platen_material = t.material.material_index(mat);
  if (t.platen_material < 0) r.fail(n["material"], "platens.material", fmt::format("expected a material of {}, '{}' is not one", t.material.source_file, mat));
  const int bulk = t.material.particle.bulk_material;
  if (t.material.pair(bulk, t.platen_material) == nullptr)
    r.fail(n["material"], "platens.material",
           fmt::format("expected a material with a pairs entry for [{}, {}] in {}", t.material.materials[bulk].name, mat, t.material.source_file));
}

}  // namespace

MaterialTestSpec load_material_test(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                                    const std::vector<std::string>& material_overrides, std::optional<std::uint64_t> seed) {
  YAML::Node root = core::load_yaml_file(file, "material test file");
  std::set<std::string> overridden;
  for (const auto& o : overrides) overridden.insert(scenario_parts::apply_override(root, o));
  const core::SettingsReader r(file.string(), overridden);
  r.keys(root, "", {"schema", "name", "test", "seed", "material_from", "specimen", "loading", "platens", "measured"});
  if (r.integer(root, "", "schema", 1, 1, 1) != 1) r.fail(root["schema"], "schema", "expected 1");
  MaterialTestSpec t;
  t.source_file = file.string();
  t.name = r.text(root, "", "name", file.stem().string());
  const std::string kind = r.text(root, "", "test", std::nullopt);
  if (kind == "ucs") t.kind = MaterialTestKind::Ucs;
  else if (kind == "brazilian") t.kind = MaterialTestKind::Brazilian;
  else if (kind == "platen") t.kind = MaterialTestKind::Platen;
  else if (kind == "tension") t.kind = MaterialTestKind::Tension;
  else if (kind == "shpb") t.kind = MaterialTestKind::Shpb;
  else r.fail(root["test"], "test", fmt::format("expected ucs, brazilian, platen, tension or shpb, got '{}'", kind));
  t.seed = seed ? *seed : static_cast<std::uint64_t>(r.integer(root, "", "seed", 1, 0, std::numeric_limits<long long>::max()));
  const std::filesystem::path base = file.parent_path();
  const std::filesystem::path from = std::filesystem::absolute(base / r.text(root, "", "material_from", std::nullopt)).lexically_normal();
  if (!std::filesystem::is_regular_file(from))
    r.fail(root["material_from"], "material_from", fmt::format("expected a scenario file, {} does not exist", from.string()));
  t.material = load_scenario(from, material_overrides, t.seed, t.kind == MaterialTestKind::Platen);
  if (!t.material.particle.present)
    r.fail(root["material_from"], "material_from", fmt::format("expected a scenario with a cohesive_particle (its sub-spheres and bonds make the specimen), {} has none", from.string()));
  read_specimen(r, root, t);
  read_loading(r, root, t);
  read_platens(r, root, base, t);
  if (YAML::Node m = root["measured"]; m.IsDefined() && !m.IsNull()) {
    if (t.kind != MaterialTestKind::Shpb) r.fail(m, "measured", "expected measured strengths only for the shpb test");
    t.measured_file = std::filesystem::absolute(base / r.text(root, "", "measured", std::nullopt)).lexically_normal();
    if (!std::filesystem::is_regular_file(t.measured_file))
      r.fail(m, "measured", fmt::format("expected a measured strength table (CSV), {} does not exist", t.measured_file.string()));
    t.measured = read_measured_strengths(t.measured_file);  // refused now, before anything runs
  }
  return t;
}

}  // namespace crushlab::sim
