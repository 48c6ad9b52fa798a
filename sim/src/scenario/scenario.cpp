#include "crushlab/sim/scenario/scenario.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>
#include <set>
#include <sstream>

#include "crushlab/core/error.hpp"
#include "crushlab/sim/engine/neighbor_list.hpp"
#include "crushlab/core/random.hpp"
#include "crushlab/sim/bond/parallel_bond.hpp"
#include "crushlab/core/settings_reader.hpp"

namespace crushlab::sim {

int Scenario::material_index(const std::string& n) const {
  for (size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == n) return static_cast<int>(i);
  return -1;
}

int Scenario::bond_class_index(const std::string& n) const {
  for (size_t i = 0; i < bond_classes.size(); ++i)
    if (bond_classes[i].name == n) return static_cast<int>(i);
  return -1;
}

const PairProperties* Scenario::pair(int a, int b) const {
  for (const auto& p : pairs)
    if ((p.material_a == a && p.material_b == b) || (p.material_a == b && p.material_b == a)) return &p.props;
  return nullptr;
}

namespace {

using core::kNonNegative;
using core::kPositive;
using Reader = core::SettingsReader;

// Applies "a.b.0.c=value" to the YAML tree; returns the dotted key.
std::string apply_override(YAML::Node& root, const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set", 0, spec, "expected dotted.key=value");
  const std::string key = spec.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(spec.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw InputError("--set", 0, key, fmt::format("expected a YAML value: {}", e.msg));
  }
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  YAML::Node cur = root;
  for (size_t i = 0; i < parts.size(); ++i) {
    const bool last = i + 1 == parts.size();
    const std::string& p = parts[i];
    if (cur.IsSequence()) {
      char* end = nullptr;
      const long idx = std::strtol(p.c_str(), &end, 10);
      if (*end != '\0' || idx < 0 || idx >= static_cast<long>(cur.size()))
        throw InputError("--set", 0, key, fmt::format("'{}' is not an index of a list of {} entries", p, cur.size()));
      if (last) {
        cur[static_cast<size_t>(idx)] = value;
      } else {
        YAML::Node next = cur[static_cast<size_t>(idx)];
        cur.reset(next);
      }
    } else {
      if (cur.IsDefined() && !cur.IsNull() && !cur.IsMap())
        throw InputError("--set", 0, key, fmt::format("'{}' is a value, not a mapping", p));
      if (last) {
        cur[p] = value;
      } else {
        YAML::Node next = cur[p];
        cur.reset(next);
      }
    }
  }
  return key;
}

void read_materials(const Reader& r, const YAML::Node& root, Scenario& s) {
  YAML::Node mats = r.child(root, "", "materials", true);
  r.require_map(mats, "materials");
  for (const auto& kv : mats) {
    Material m;
    m.name = kv.first.as<std::string>();
    const std::string path = "materials." + m.name;
    const YAML::Node& n = kv.second;
    r.keys(n, path, {"young_modulus_pa", "shear_modulus_pa", "poisson_ratio", "density_kg_m3"});
    m.poisson_ratio = r.number(n, path, "poisson_ratio", std::nullopt, [](double v) { return v > -1.0 && v < 0.5; },
                               "in (-1, 0.5)");
    const bool has_e = n["young_modulus_pa"].IsDefined(), has_g = n["shear_modulus_pa"].IsDefined();
    if (has_e == has_g) r.fail(n, path, "expected exactly one of young_modulus_pa or shear_modulus_pa");
    if (has_e) m.young_modulus_pa = r.number(n, path, "young_modulus_pa", std::nullopt, kPositive, "> 0 (Pa)");
    if (has_g) m.shear_modulus_pa = r.number(n, path, "shear_modulus_pa", std::nullopt, kPositive, "> 0 (Pa)");
    m.density_kg_m3 = r.number(n, path, "density_kg_m3", std::nullopt, kPositive, "> 0 (kg/m^3)");
    complete_elastic_constants(m);
    s.materials.push_back(m);
  }
  if (s.materials.empty()) r.fail(mats, "materials", "expected at least one material");
}

int material_ref(const Reader& r, const Scenario& s, const YAML::Node& map, const std::string& path, const char* key) {
  const std::string name = r.text(map, path, key, std::nullopt);
  const int idx = s.material_index(name);
  if (idx < 0) r.fail(map[key], Reader::join(path, key), fmt::format("expected the name of a material, '{}' is not one", name));
  return idx;
}

void read_pairs(const Reader& r, const YAML::Node& root, Scenario& s) {
  YAML::Node pairs = r.sequence(root, "", "pairs");
  for (size_t i = 0; i < pairs.size(); ++i) {
    const std::string path = fmt::format("pairs.{}", i);
    const YAML::Node& n = pairs[i];
    r.keys(n, path, {"materials", "restitution", "static_friction", "rolling_friction"});
    YAML::Node m = r.child(n, path, "materials", true);
    if (!m.IsSequence() || m.size() != 2) r.fail(m, path + ".materials", "expected a list of two material names");
    PairSpec p;
    for (int k = 0; k < 2; ++k) {
      const int idx = s.material_index(m[k].as<std::string>());
      if (idx < 0) r.fail(m[k], path + ".materials", fmt::format("expected a material name, '{}' is not one", m[k].as<std::string>()));
      (k == 0 ? p.material_a : p.material_b) = idx;
    }
    if (s.pair(p.material_a, p.material_b) != nullptr) r.fail(n, path, "this pair of materials is already defined");
    p.props.restitution = r.number(n, path, "restitution", std::nullopt, [](double v) { return v > 0.0 && v <= 1.0; }, "in (0, 1]");
    p.props.static_friction = r.number(n, path, "static_friction", 0.0, kNonNegative, ">= 0");
    p.props.rolling_friction = r.number(n, path, "rolling_friction", 0.0, kNonNegative, ">= 0");
    s.pairs.push_back(p);
  }
}

SphereSpec read_sphere(const Reader& r, const Scenario& s, const YAML::Node& n, const std::string& path) {
  r.keys(n, path, {"position_m", "velocity_m_s", "angular_velocity_rad_s", "radius_m", "material", "fixed", "force_n",
                   "force_ramp_s"});
  SphereSpec sp;
  sp.fixed = r.flag(n, path, "fixed", false);
  sp.force_n = r.vec3(n, path, "force_n", Eigen::Vector3d::Zero());
  sp.force_ramp_s = r.number(n, path, "force_ramp_s", 0.0, kNonNegative, ">= 0 (s)");
  sp.position_m = r.vec3(n, path, "position_m", std::nullopt);
  sp.velocity_m_s = r.vec3(n, path, "velocity_m_s", Eigen::Vector3d::Zero());
  sp.angular_velocity_rad_s = r.vec3(n, path, "angular_velocity_rad_s", Eigen::Vector3d::Zero());
  sp.radius_m = r.number(n, path, "radius_m", std::nullopt, kPositive, "> 0 (m)");
  sp.material = material_ref(r, s, n, path, "material");
  return sp;
}

void read_sphere_files(const Reader& r, const YAML::Node& root, const std::filesystem::path& base, Scenario& s) {
  YAML::Node files = r.sequence(root, "", "sphere_files");
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string path = fmt::format("sphere_files.{}", i);
    const YAML::Node& n = files[i];
    r.keys(n, path, {"file", "material", "offset_m", "velocity_m_s", "angular_velocity_rad_s"});
    const std::filesystem::path file = std::filesystem::absolute(base / r.text(n, path, "file", std::nullopt)).lexically_normal();
    YAML::Node entry = files[i];
    entry["file"] = file.string();  // the resolved scenario works from any folder
    const int mat = material_ref(r, s, n, path, "material");
    const Eigen::Vector3d off = r.vec3(n, path, "offset_m", Eigen::Vector3d::Zero());
    const Eigen::Vector3d vel = r.vec3(n, path, "velocity_m_s", Eigen::Vector3d::Zero());
    const Eigen::Vector3d w = r.vec3(n, path, "angular_velocity_rad_s", Eigen::Vector3d::Zero());
    std::ifstream in(file);
    if (!in) r.fail(n["file"], path + ".file", fmt::format("expected a readable sphere file, '{}' not found", file.string()));
    std::string line;
    int lineno = 0, count = 0;
    while (std::getline(in, line)) {
      ++lineno;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      std::istringstream ls(line);
      double x, y, z, rad;
      if (!(ls >> x)) continue;  // blank or comment line
      if (!(ls >> y >> z >> rad) || !(rad > 0.0))
        throw InputError(file.string(), lineno, "", "expected four numbers 'x y z r' (m) with r > 0");
      SphereSpec sp;
      sp.position_m = Eigen::Vector3d(x, y, z) + off;
      sp.velocity_m_s = vel;
      sp.angular_velocity_rad_s = w;
      sp.radius_m = rad;
      sp.material = mat;
      s.spheres.push_back(sp);
      ++count;
    }
    if (count == 0) throw InputError(file.string(), 0, "", "expected at least one sphere 'x y z r'");
  }
}

void read_clouds(const Reader& r, const YAML::Node& root, Scenario& s) {
  YAML::Node clouds = r.sequence(root, "", "clouds");
  for (size_t i = 0; i < clouds.size(); ++i) {
    const std::string path = fmt::format("clouds.{}", i);
    const YAML::Node& n = clouds[i];
    r.keys(n, path, {"count", "box_min_m", "box_max_m", "radius_m", "speed_m_s", "material"});
    const auto count = r.integer(n, path, "count", std::nullopt, 1, 10'000'000);
    const Eigen::Vector3d lo = r.vec3(n, path, "box_min_m", std::nullopt), hi = r.vec3(n, path, "box_max_m", std::nullopt);
    YAML::Node rn = r.child(n, path, "radius_m", true);
    if (!rn.IsSequence() || rn.size() != 2) r.fail(rn, path + ".radius_m", "expected [min, max] (m)");
    const double rmin = r.number(rn[0], path + ".radius_m", kPositive, "> 0 (m)");
    const double rmax = r.number(rn[1], path + ".radius_m", [&](double v) { return v >= rmin; }, ">= min (m)");
    if (((hi - lo).array() <= 2.0 * rmax).any()) r.fail(n, path, "expected box_max_m - box_min_m > 2 radius_m in each axis");
    const double speed = r.number(n, path, "speed_m_s", 0.0, kNonNegative, ">= 0 (m/s)");
    const int mat = material_ref(r, s, n, path, "material");
    // Random sequential addition without overlap; reproducible from the scenario seed.
    core::Rng rng(s.seed, core::RngPurpose::Cloud, i);
    const size_t first = s.spheres.size();
    for (long long k = 0; k < count; ++k) {
      bool placed = false;
      for (int attempt = 0; attempt < 10000 && !placed; ++attempt) {
        SphereSpec sp;
        sp.radius_m = rmin + (rmax - rmin) * rng.uniform();
        for (int a = 0; a < 3; ++a) sp.position_m[a] = lo[a] + sp.radius_m + (hi[a] - lo[a] - 2 * sp.radius_m) * rng.uniform();
        placed = true;
        for (size_t q = first; q < s.spheres.size() && placed; ++q)
          placed = (s.spheres[q].position_m - sp.position_m).norm() > s.spheres[q].radius_m + sp.radius_m;
        if (!placed) continue;
        Eigen::Vector3d dir(rng.normal(), rng.normal(), rng.normal());
        sp.velocity_m_s = dir.normalized() * speed * rng.uniform();
        sp.material = mat;
        s.spheres.push_back(sp);
      }
      if (!placed) r.fail(n, path + ".count", fmt::format("could not place {} spheres without overlap in the box", count));
    }
  }
}

void read_bond_classes(const Reader& r, const YAML::Node& root, Scenario& s) {
  YAML::Node classes = root["bond_classes"];
  if (!classes.IsDefined() || classes.IsNull()) return;
  r.require_map(classes, "bond_classes");
  const BondLawRegistry& laws = *s.bond_laws;
  for (const auto& kv : classes) {
    BondClass c;
    c.name = kv.first.as<std::string>();
    const std::string path = "bond_classes." + c.name;
    const YAML::Node& n = kv.second;
    r.require_map(n, path);
    c.law = r.text(n, path, "law", std::string(ParallelBond::kName));
    const int law = laws.index_of(c.law);
    if (law < 0) r.fail(n["law"], path + ".law", fmt::format("expected a bond law, one of: {}", laws.names()));
    const BondLawEntry& e = laws.at(law);
    std::vector<std::string> allowed{"law", "normal_stiffness_n_m3", "shear_stiffness_n_m3", "normal_strength_pa",
                                     "shear_strength_pa", "disc_radius_m", "compression_relieves"};
    for (const auto& p : e.properties) allowed.emplace_back(p.key);
    r.keys(n, path, allowed);
    c.compression_relieves = r.flag(n, path, "compression_relieves", true);
    c.normal_stiffness_n_m3 = r.number(n, path, "normal_stiffness_n_m3", std::nullopt, kPositive, "> 0 (N/m^3)");
    c.shear_stiffness_n_m3 = r.number(n, path, "shear_stiffness_n_m3", std::nullopt, kPositive, "> 0 (N/m^3)");
    c.normal_strength_pa = r.number(n, path, "normal_strength_pa", std::nullopt, kPositive, "> 0 (Pa)");
    c.shear_strength_pa = r.number(n, path, "shear_strength_pa", std::nullopt, kPositive, "> 0 (Pa)");
    c.disc_radius_m = r.number(n, path, "disc_radius_m", std::nullopt, kPositive, "> 0 (m)");
    for (const auto& p : e.properties) {  // the law's own properties, in its declared order
      const std::string key(p.key), range = fmt::format("in [{:g}, {:g}] ({})", p.min_value, p.max_value, p.meaning);
      const std::optional<double> def = std::isnan(p.default_value) ? std::nullopt : std::optional<double>(p.default_value);
      const double lo = p.min_value, hi = p.max_value;
      c.properties.push_back(r.number(n, path, key.c_str(), def, [lo, hi](double v) { return v >= lo && v <= hi; }, range.c_str()));
    }
    s.bond_classes.push_back(c);
  }
}

int bond_class_ref(const Reader& r, const Scenario& s, const YAML::Node& map, const std::string& path) {
  const std::string name = r.text(map, path, "class", std::nullopt);
  const int idx = s.bond_class_index(name);
  if (idx < 0) r.fail(map["class"], path + ".class", fmt::format("expected the name of a bond class, '{}' is not one", name));
  return idx;
}

// Explicit bonds, and automatic ones: every pair closer than factor x (r_a + r_b) (EDEM's contact radius).
void read_bonds(const Reader& r, const YAML::Node& root, Scenario& s) {
  const long long ns = static_cast<long long>(s.spheres.size());
  std::set<std::pair<int, int>> seen;
  for (const auto& b : s.bonds) seen.insert({std::min(b.a, b.b), std::max(b.a, b.b)});
  YAML::Node bonds = r.sequence(root, "", "bonds");
  for (size_t i = 0; i < bonds.size(); ++i) {
    const std::string path = fmt::format("bonds.{}", i);
    const YAML::Node& n = bonds[i];
    r.keys(n, path, {"spheres", "class"});
    YAML::Node sp = r.child(n, path, "spheres", true);
    if (!sp.IsSequence() || sp.size() != 2) r.fail(sp, path + ".spheres", "expected [a, b], two sphere indices");
    BondSpec b;
    b.a = static_cast<int>(r.number(sp[0], path + ".spheres", [&](double v) { return v >= 0 && v < ns && v == std::floor(v); }, "(a sphere index)"));
    b.b = static_cast<int>(r.number(sp[1], path + ".spheres", [&](double v) { return v >= 0 && v < ns && v == std::floor(v); }, "(a sphere index)"));
    if (b.a == b.b) r.fail(sp, path + ".spheres", "expected two different spheres");
    if (!seen.insert({std::min(b.a, b.b), std::max(b.a, b.b)}).second) r.fail(sp, path + ".spheres", "this pair is already bonded");
    b.bond_class = bond_class_ref(r, s, n, path);
    s.bonds.push_back(b);
  }
  YAML::Node autos = r.sequence(root, "", "bond_pairs");
  for (size_t i = 0; i < autos.size(); ++i) {
    const std::string path = fmt::format("bond_pairs.{}", i);
    const YAML::Node& n = autos[i];
    r.keys(n, path, {"contact_radius_factor", "class"});
    const double f = r.number(n, path, "contact_radius_factor", std::nullopt, [](double v) { return v >= 1.0 && v <= 2.0; }, "in [1, 2]");
    const int cls = bond_class_ref(r, s, n, path);
    std::vector<double> x, y, z, rad;
    double rmax = 0.0;
    for (const auto& sp : s.spheres) {
      x.push_back(sp.position_m.x()); y.push_back(sp.position_m.y()); z.push_back(sp.position_m.z());
      rad.push_back(sp.radius_m);
      rmax = std::max(rmax, sp.radius_m);
    }
    PairTopology t;
    build_pairs(x.data(), y.data(), z.data(), rad.data(), static_cast<int>(ns), 2.0 * (f - 1.0) * rmax + 1e-12, 1, t);
    for (size_t k = 0; k < t.size(); ++k) {
      const int a = t.first[k], b = t.second[k];
      if ((s.spheres[a].position_m - s.spheres[b].position_m).norm() >= f * (rad[a] + rad[b])) continue;
      if (!seen.insert({a, b}).second) continue;
      s.bonds.push_back({a, b, cls});
    }
  }
}

std::vector<int> class_list(const Reader& r, const Scenario& s, const YAML::Node& map, const std::string& path,
                            const char* key, std::optional<std::vector<std::string>> def) {
  YAML::Node n = map[key];
  std::vector<std::string> names;
  if (!n.IsDefined() || n.IsNull()) {
    if (!def) r.fail(map, Reader::join(path, key), "required key is missing");
    names = *def;
  } else {
    if (!n.IsSequence() || n.size() == 0) r.fail(n, Reader::join(path, key), "expected a list of bond class names");
    for (const auto& e : n) names.push_back(e.as<std::string>());
  }
  std::vector<int> out;
  for (const auto& nm : names) {
    const int c = s.bond_class_index(nm);
    if (c < 0) r.fail(n.IsDefined() ? n : map, Reader::join(path, key), fmt::format("expected bond class names, '{}' is not one", nm));
    out.push_back(c);
  }
  return out;
}

// The cohesive particle and where it is shot from.
void read_cohesive_particle(const Reader& r, const YAML::Node& root, Scenario& s, bool build) {
  YAML::Node n = root["cohesive_particle"];
  if (!n.IsDefined() || n.IsNull()) return;
  const std::string path = "cohesive_particle";
  r.keys(n, path, {"diameter_m", "material", "sub_radii_m", "solid_fraction", "surface_protrusion", "contact_radius_factor",
                   "part_classes", "crack_class", "defect_fraction", "defect_classes", "max_iterations", "overlap_tolerance"});
  CohesiveParticleInfo& info = s.particle;
  CohesiveParticleSpec& sp = info.spec;
  info.present = true;
  sp.diameter_m = r.number(n, path, "diameter_m", std::nullopt, kPositive, "> 0 (m)");
  info.bulk_material = material_ref(r, s, n, path, "material");
  YAML::Node radii = r.child(n, path, "sub_radii_m", true);
  if (!radii.IsSequence() || radii.size() < 1 || radii.size() > 2) r.fail(radii, path + ".sub_radii_m", "expected [large, small] (m)");
  sp.sub_radii_m.clear();
  for (const auto& v : radii) sp.sub_radii_m.push_back(r.number(v, path + ".sub_radii_m", kPositive, "> 0 (m)"));
  for (double rr : sp.sub_radii_m)
    if (4.0 * rr > sp.diameter_m) r.fail(radii, path + ".sub_radii_m", "expected sub-spheres below a quarter of the diameter");
  sp.solid_fraction = r.number(n, path, "solid_fraction", 0.615, [](double v) { return v > 0.1 && v < 0.74; }, "in (0.1, 0.74)");
  sp.surface_protrusion = r.number(n, path, "surface_protrusion", 0.0, [](double v) { return v >= 0.0 && v <= 1.0; }, "in [0, 1]");
  sp.contact_radius_factor = r.number(n, path, "contact_radius_factor", 1.05, [](double v) { return v >= 1.0 && v <= 2.0; }, "in [1, 2]");
  sp.part_classes = class_list(r, s, n, path, "part_classes", std::nullopt);
  sp.parts = 4;
  {
    const std::string cname = r.text(n, path, "crack_class", std::nullopt);
    sp.crack_class = s.bond_class_index(cname);
    if (sp.crack_class < 0) r.fail(n["crack_class"], path + ".crack_class", fmt::format("expected a bond class name, '{}' is not one", cname));
  }
  sp.defect_fraction = r.number(n, path, "defect_fraction", 0.1, [](double v) { return v >= 0.0 && v <= 1.0; }, "in [0, 1]");
  std::vector<std::string> part_names;
  for (int c : sp.part_classes) part_names.push_back(s.bond_classes[c].name);
  sp.defect_classes = class_list(r, s, n, path, "defect_classes", part_names);
  sp.max_iterations = static_cast<int>(r.integer(n, path, "max_iterations", 6000, 10, 10'000'000));
  sp.overlap_tolerance = r.number(n, path, "overlap_tolerance", 0.005, kPositive, "> 0 (share of the smallest radius)");

  YAML::Node imp = r.child(root, "", "impact", true);
  r.keys(imp, "impact", {"speed_m_s", "gap_m", "direction", "target_m"});
  info.speed_m_s = r.number(imp, "impact", "speed_m_s", std::nullopt, kNonNegative, ">= 0 (m/s)");
  const double gap = r.number(imp, "impact", "gap_m", 5.0e-5, kNonNegative, ">= 0 (m)");
  info.gap_m = gap;
  info.direction = r.vec3(imp, "impact", "direction", Eigen::Vector3d(0, 0, -1));
  if (info.direction.norm() <= 0.0) r.fail(imp["direction"], "impact.direction", "expected a non-zero vector");
  info.direction.normalize();
  const Eigen::Vector3d target = r.vec3(imp, "impact", "target_m", Eigen::Vector3d::Zero());

  YAML::Node st = root["settle"];
  if (st.IsDefined() && !st.IsNull()) {
    r.keys(st, "settle", {"quiet_time_s", "check_every_s"});
    info.quiet_time_s = r.number(st, "settle", "quiet_time_s", 2.0e-4, kPositive, "> 0 (s)");
    info.settle_check_s = r.number(st, "settle", "check_every_s", 2.0e-5, kPositive, "> 0 (s)");
  }

  if (!build) return;  // validation only (campaigns check every condition before running any)
  const CohesiveParticle p = build_cohesive_particle(sp, s.bond_classes, s.seed);
  // Sub-sphere material: the bulk one with its density scaled so the particle's mass is the solid
  // sphere's; it interacts like the bulk material (same pair properties).
  const Material bulk = s.materials[info.bulk_material];  // a copy: materials grows below
  info.bulk_density_kg_m3 = bulk.density_kg_m3;
  Material sub = bulk;
  sub.name = bulk.name + "_subsphere";
  sub.density_kg_m3 = bulk.density_kg_m3 * p.density_scale;
  info.sub_material = static_cast<int>(s.materials.size());
  s.materials.push_back(sub);
  const size_t npairs = s.pairs.size();
  for (size_t k = 0; k < npairs; ++k) {
    PairSpec q = s.pairs[k];
    const bool a = q.material_a == info.bulk_material, b = q.material_b == info.bulk_material;
    if (!a && !b) continue;
    if (a && b) {
      s.pairs.push_back({info.sub_material, info.sub_material, q.props});
      s.pairs.push_back({info.sub_material, info.bulk_material, q.props});
    } else {
      s.pairs.push_back({info.sub_material, a ? q.material_b : q.material_a, q.props});
    }
  }
  // Place the particle so that its lowest point along the direction is `gap` before the target.
  double front = 0.0;
  for (size_t i = 0; i < p.x.size(); ++i) front = std::max(front, p.x[i].dot(info.direction) + p.r[i]);
  const Eigen::Vector3d centre = target - info.direction * (front + gap);
  info.centre_m = centre;
  info.first_sphere = static_cast<int>(s.spheres.size());
  info.sphere_count = static_cast<int>(p.x.size());
  for (size_t i = 0; i < p.x.size(); ++i) {
    SphereSpec q;
    q.position_m = centre + p.x[i];
    q.velocity_m_s = info.direction * info.speed_m_s;
    q.radius_m = p.r[i];
    q.material = info.sub_material;
    q.part = p.part[i];
    q.type = p.type[i];
    s.spheres.push_back(q);
  }
  info.first_bond = static_cast<int>(s.bonds.size());
  info.bond_count = static_cast<int>(p.bonds.size());
  for (const auto& b : p.bonds) s.bonds.push_back({info.first_sphere + b.a, info.first_sphere + b.b, b.bond_class, b.crack});
  info.mass_kg = bulk.density_kg_m3 * std::numbers::pi / 6.0 * std::pow(sp.diameter_m, 3);
  info.solid_fraction = p.solid_fraction;
  info.max_overlap_rel = p.max_overlap_rel;
  info.coordination = p.coordination;
  info.density_scale = p.density_scale;
  info.build_s = p.build_s;
  info.packing_iterations = p.iterations;
  info.crack_bonds = p.crack_bonds;
  info.defect_bonds = p.defect_bonds;
}

void read_walls(const Reader& r, const YAML::Node& root, const std::filesystem::path& base, Scenario& s) {
  YAML::Node walls = r.sequence(root, "", "walls");
  for (size_t i = 0; i < walls.size(); ++i) {
    const std::string path = fmt::format("walls.{}", i);
    const YAML::Node& n = walls[i];
    WallSpec w;
    const std::string type = r.text(n, path, "type", std::nullopt);
    if (type == "plane") {
      r.keys(n, path, {"type", "name", "material", "point_m", "normal"});
      w.type = WallType::Plane;
      w.point_m = r.vec3(n, path, "point_m", std::nullopt);
      w.normal = r.vec3(n, path, "normal", std::nullopt);
      if (w.normal.norm() <= 0.0) r.fail(n["normal"], path + ".normal", "expected a non-zero vector");
      w.normal.normalize();
    } else if (type == "mesh") {
      r.keys(n, path, {"type", "name", "material", "file", "scale", "translate_m"});
      w.type = WallType::Mesh;
      const std::filesystem::path file = std::filesystem::absolute(base / r.text(n, path, "file", std::nullopt)).lexically_normal();
      YAML::Node entry = walls[i];
      entry["file"] = file.string();  // the resolved scenario works from any folder
      const double scale = r.number(n, path, "scale", 1.0, kPositive, "> 0 (metres per file unit)");
      const Eigen::Vector3d t = r.vec3(n, path, "translate_m", Eigen::Vector3d::Zero());
      const int line = n["file"].Mark().is_null() ? 0 : n["file"].Mark().line + 1;
      w.mesh = load_mesh(file, scale, t, r.file(), line, path + ".file");
      w.mesh_file = file.lexically_normal().string();
    } else {
      r.fail(n["type"], path + ".type", fmt::format("expected 'plane' or 'mesh', got '{}'", type));
    }
    w.name = r.text(n, path, "name", fmt::format("wall{}", i));
    w.material = material_ref(r, s, n, path, "material");
    s.walls.push_back(std::move(w));
  }
}

void read_probes(const Reader& r, const YAML::Node& root, Scenario& s) {
  YAML::Node probes = r.sequence(root, "", "probes");
  const long long ns = static_cast<long long>(s.spheres.size());
  for (size_t i = 0; i < probes.size(); ++i) {
    const std::string path = fmt::format("probes.{}", i);
    const YAML::Node& n = probes[i];
    r.keys(n, path, {"name", "sphere", "other_sphere", "wall"});
    ProbeSpec p;
    p.name = r.text(n, path, "name", fmt::format("probe{}", i));
    for (char c : p.name)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
        r.fail(n["name"], path + ".name", "expected letters, digits, '_' or '-' (it names a file)");
    p.sphere = static_cast<int>(r.integer(n, path, "sphere", std::nullopt, 0, ns - 1));
    const bool has_o = n["other_sphere"].IsDefined(), has_w = n["wall"].IsDefined();
    if (has_o == has_w) r.fail(n, path, "expected exactly one of other_sphere or wall");
    if (has_o) {
      p.other_sphere = static_cast<int>(r.integer(n, path, "other_sphere", std::nullopt, 0, ns - 1));
      if (p.other_sphere == p.sphere) r.fail(n["other_sphere"], path + ".other_sphere", "expected a sphere other than 'sphere'");
    }
    if (has_w) p.wall = static_cast<int>(r.integer(n, path, "wall", std::nullopt, 0, static_cast<long long>(s.walls.size()) - 1));
    s.probes.push_back(p);
  }
}

// Two spheres at the same place have no contact normal: refuse them.
void check_coincident(const Reader& r, const YAML::Node& root, const Scenario& s) {
  const int n = static_cast<int>(s.spheres.size());
  std::vector<double> x(n), y(n), z(n), rad(n);
  for (int i = 0; i < n; ++i) {
    x[i] = s.spheres[i].position_m.x(); y[i] = s.spheres[i].position_m.y(); z[i] = s.spheres[i].position_m.z();
    rad[i] = s.spheres[i].radius_m;
  }
  PairTopology t;
  build_pairs(x.data(), y.data(), z.data(), rad.data(), n, 0.0, 1, t);
  for (size_t k = 0; k < t.size(); ++k) {
    const int a = t.first[k], b = t.second[k];
    if ((s.spheres[a].position_m - s.spheres[b].position_m).norm() <= 1e-9 * (rad[a] + rad[b]))
      r.fail(root["spheres"].IsDefined() ? root["spheres"] : root, "spheres",
             fmt::format("expected distinct sphere centres, spheres {} and {} coincide", a, b));
  }
}

// Candidate effects (effects.hpp): a sub-map turns an effect on.
void read_effects(const Reader& r, const YAML::Node& root, Scenario& s) {
  YAML::Node e = root["effects"];
  if (!e.IsDefined() || e.IsNull()) return;
  r.require_map(e, "effects");
  r.keys(e, "effects", {"size_strength", "rate_strength", "comminution"});
  if (YAML::Node n = e["size_strength"]; n.IsDefined() && !n.IsNull()) {
    r.keys(n, "effects.size_strength", {"weibull_modulus", "reference_diameter_m"});
    auto& x = s.effects.size_strength;
    x.on = true;
    x.weibull_modulus = r.number(n, "effects.size_strength", "weibull_modulus", 5.6, kPositive, "> 0");
    x.reference_diameter_m = r.number(n, "effects.size_strength", "reference_diameter_m", 0.015, kPositive, "> 0 (m)");
    if (!s.particle.present) r.fail(n, "effects.size_strength", "expected a cohesive_particle (the size is its diameter)");
    const double f = size_strength_factor(x, s.particle.spec.diameter_m);
    for (auto& c : s.bond_classes) {  // after the build: the defect ordering by strength is unchanged by one factor
      c.normal_strength_pa *= f;
      c.shear_strength_pa *= f;
    }
  }
  if (YAML::Node n = e["rate_strength"]; n.IsDefined() && !n.IsNull()) {
    r.keys(n, "effects.rate_strength", {"reference_rate_s", "exponent"});
    auto& x = s.effects.rate_strength;
    x.on = true;
    x.reference_rate_s = r.number(n, "effects.rate_strength", "reference_rate_s", 200.0, kPositive, "> 0 (1/s)");
    x.exponent = r.number(n, "effects.rate_strength", "exponent", 1.0, kPositive, "> 0");
  }
  if (YAML::Node n = e["comminution"]; n.IsDefined() && !n.IsNull()) {
    r.keys(n, "effects.comminution", {"threshold_j_kg", "energy_scale_j_kg", "t10"});
    auto& x = s.effects.comminution;
    x.on = true;
    x.threshold_j_kg = r.number(n, "effects.comminution", "threshold_j_kg", 0.0, kNonNegative, ">= 0 (J/kg)");
    x.energy_scale_j_kg = r.number(n, "effects.comminution", "energy_scale_j_kg", 2000.0, kPositive, "> 0 (J/kg)");
    x.t10 = r.number(n, "effects.comminution", "t10", 0.3, [](double v) { return v > 0.0 && v < 1.0; }, "in (0, 1)");
  }
}

// Every pair of materials that can touch must have pair properties.
void check_pairs_complete(const Reader& r, const YAML::Node& root, const Scenario& s) {
  std::set<int> sphere_mats;
  for (const auto& sp : s.spheres) sphere_mats.insert(sp.material);
  auto need = [&](int a, int b) {
    if (s.pair(a, b) == nullptr)
      r.fail(root["pairs"].IsDefined() ? root["pairs"] : root, "pairs",
             fmt::format("expected an entry with materials [{}, {}]", s.materials[a].name, s.materials[b].name));
  };
  for (int a : sphere_mats) {
    for (int b : sphere_mats)
      if (a <= b) need(a, b);
    for (const auto& w : s.walls) need(a, w.material);
  }
}

Scenario parse(YAML::Node root, const std::string& name, const std::filesystem::path& base,
               const std::vector<std::string>& overrides, std::optional<std::uint64_t> seed, bool build,
               const BondLawRegistry& laws) {
  std::set<std::string> overridden;
  for (const auto& o : overrides) overridden.insert(apply_override(root, o));
  const Reader r(name, overridden);
  r.keys(root, "", {"schema", "name", "seed", "materials", "pairs", "gravity_m_s2", "time", "neighbor", "spheres",
                    "sphere_files", "clouds", "bond_classes", "bonds", "bond_pairs", "cohesive_particle", "impact",
                    "settle", "walls", "probes", "output", "effects"});
  Scenario s;
  s.source_file = name;
  s.bond_laws = &laws;
  if (r.integer(root, "", "schema", 1, 1, 1) != 1) r.fail(root["schema"], "schema", "expected 1");
  s.name = r.text(root, "", "name", std::filesystem::path(name).stem().string());
  s.seed = seed ? *seed : static_cast<std::uint64_t>(r.integer(root, "", "seed", 1, 0, std::numeric_limits<long long>::max()));
  root["seed"] = s.seed;
  read_materials(r, root, s);
  read_pairs(r, root, s);
  s.gravity_m_s2 = r.vec3(root, "", "gravity_m_s2", Eigen::Vector3d(0.0, 0.0, -9.81));

  YAML::Node time = r.child(root, "", "time", true);
  r.keys(time, "time", {"duration_s", "step_s", "safety_factor", "steps_per_contact"});
  s.time.duration_s = r.number(time, "time", "duration_s", std::nullopt, kPositive, "> 0 (s)");
  if (time["step_s"].IsDefined() && !time["step_s"].IsNull() &&
      !(time["step_s"].IsScalar() && time["step_s"].Scalar() == "auto"))
  {
    s.time.step_s = r.number(time, "time", "step_s", std::nullopt, kPositive, "> 0 (s) or 'auto'");
    s.time.step_line = time["step_s"].Mark().is_null() ? 0 : time["step_s"].Mark().line + 1;
  }
  s.time.safety_factor = r.number(time, "time", "safety_factor", 0.2, [](double v) { return v > 0.0 && v <= 1.0; }, "in (0, 1]");
  s.time.steps_per_contact = r.number(time, "time", "steps_per_contact", 50.0, [](double v) { return v >= 10.0; }, ">= 10");

  YAML::Node nb = root["neighbor"];
  if (nb.IsDefined() && !nb.IsNull()) {
    r.keys(nb, "neighbor", {"skin_m"});
    s.skin_m = r.number(nb, "neighbor", "skin_m", 0.0, kNonNegative, ">= 0 (m); 0 = automatic");
  }

  YAML::Node spheres = r.sequence(root, "", "spheres");
  for (size_t i = 0; i < spheres.size(); ++i) s.spheres.push_back(read_sphere(r, s, spheres[i], fmt::format("spheres.{}", i)));
  read_sphere_files(r, root, base, s);
  read_clouds(r, root, s);
  read_bond_classes(r, root, s);
  read_bonds(r, root, s);
  read_cohesive_particle(r, root, s, build);
  read_effects(r, root, s);
  if (s.spheres.empty() && !(s.particle.present && !build)) r.fail(root, "spheres", "expected at least one sphere (spheres, sphere_files, clouds or cohesive_particle)");
  check_coincident(r, root, s);
  read_walls(r, root, base, s);
  read_probes(r, root, s);
  check_pairs_complete(r, root, s);

  YAML::Node out = root["output"];
  if (out.IsDefined() && !out.IsNull()) {
    r.keys(out, "output", {"energy_samples", "vtk_every_s", "state_times_s"});
    s.output.energy_samples = static_cast<int>(r.integer(out, "output", "energy_samples", 200, 1, 1'000'000));
    s.output.vtk_every_s = r.number(out, "output", "vtk_every_s", 0.0, kNonNegative, ">= 0 (s); 0 = no ParaView output");
    for (const auto& t : r.sequence(out, "output", "state_times_s"))
      s.output.state_times_s.push_back(r.number(t, "output.state_times_s", kNonNegative, ">= 0 (s)"));
    std::sort(s.output.state_times_s.begin(), s.output.state_times_s.end());
  }
  YAML::Emitter em;
  em << root;
  s.resolved_yaml = std::string(em.c_str()) + "\n";
  return s;
}

}  // namespace

Scenario load_scenario(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                       std::optional<std::uint64_t> seed, bool build, const BondLawRegistry& laws) {
  YAML::Node root = core::load_yaml_file(file, "scenario file");
  return parse(root, file.string(), file.parent_path(), overrides, seed, build, laws);
}

Scenario load_scenario_text(const std::string& yaml, const std::string& name, const std::filesystem::path& base_dir,
                            const std::vector<std::string>& overrides, std::optional<std::uint64_t> seed,
                            const BondLawRegistry& laws) {
  YAML::Node root = core::load_yaml_text(yaml, name);
  return parse(root, name, base_dir, overrides, seed, true, laws);
}

}  // namespace crushlab::sim
