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
#include "crushlab/core/number_row.hpp"
#include "crushlab/sim/engine/neighbor_list.hpp"
#include "crushlab/core/random.hpp"
#include "crushlab/core/settings_reader.hpp"
#include "scenario_parts.hpp"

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

namespace scenario_parts {

int material_ref(const Reader& r, const Scenario& s, const YAML::Node& map, const std::string& path, const char* key) {
  const std::string name = r.text(map, path, key, std::nullopt);
  const int idx = s.material_index(name);
  if (idx < 0) r.fail(map[key], Reader::join(path, key), fmt::format("expected the name of a material, '{}' is not one", name));
  return idx;
}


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

}  // namespace scenario_parts

namespace {

using core::kNonNegative;
using core::kPositive;
using namespace scenario_parts;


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


void read_pairs(const Reader& r, const YAML::Node& root, Scenario& s) {
  YAML::Node pairs = r.sequence(root, "", "pairs");
  s.contact_law = std::string(s.laws.contact->default_name());  // a scenario without pairs still names one
  for (size_t i = 0; i < pairs.size(); ++i) {
    const std::string path = fmt::format("pairs.{}", i);
    const YAML::Node& n = pairs[i];
    r.keys(n, path, {"materials", "law", "restitution", "static_friction", "rolling_friction"});
    const std::string law = r.text(n, path, "law", std::string(s.laws.contact->default_name()));
    if (s.laws.contact->index_of(law) < 0) r.fail(n["law"], path + ".law", fmt::format("expected a contact law, one of: {}", s.laws.contact->names()));
    if (i > 0 && law != s.contact_law) r.fail(n["law"], path + ".law", fmt::format("expected the same contact law as pairs.0 ('{}'): one law runs per scenario", s.contact_law));
    s.contact_law = law;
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
    std::vector<double> v;
    constexpr const char* kRow = "four numbers 'x y z r' (m) with r > 0";
    while (std::getline(in, line)) {
      ++lineno;
      if (line.find('\0') != std::string::npos) throw InputError(file.string(), lineno, "", "expected a text file of rows 'x y z r' (m), found binary data");
      if (!core::read_number_row(line, file.string(), lineno, 4, kRow, v)) continue;  // blank or comment line
      if (!(v[3] > 0.0)) throw InputError(file.string(), lineno, "", fmt::format("expected {}, got r = {:g}", kRow, v[3]));
      SphereSpec sp;
      sp.position_m = Eigen::Vector3d(v[0], v[1], v[2]) + off;
      const double rad = v[3];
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

void read_walls(const Reader& r, const YAML::Node& root, const std::filesystem::path& base, Scenario& s) {
  YAML::Node walls = r.sequence(root, "", "walls");
  for (size_t i = 0; i < walls.size(); ++i) {
    const std::string path = fmt::format("walls.{}", i);
    const YAML::Node& n = walls[i];
    WallSpec w;
    const std::string type = r.text(n, path, "type", std::nullopt);
    if (type == "plane") {
      r.keys(n, path, {"type", "name", "material", "point_m", "normal", "velocity_m_s", "velocity_ramp_s"});
      w.type = WallType::Plane;
      w.point_m = r.vec3(n, path, "point_m", std::nullopt);
      w.normal = r.vec3(n, path, "normal", std::nullopt);
      if (w.normal.norm() <= 0.0) r.fail(n["normal"], path + ".normal", "expected a non-zero vector");
      w.normal.normalize();
    } else if (type == "mesh") {
      r.keys(n, path, {"type", "name", "material", "file", "scale", "translate_m", "velocity_m_s", "velocity_ramp_s"});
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
    w.velocity_m_s = r.vec3(n, path, "velocity_m_s", Eigen::Vector3d::Zero());
    w.velocity_ramp_s = r.number(n, path, "velocity_ramp_s", 0.0, kNonNegative, ">= 0 (s)");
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
               const LawRegistries& laws, PackCache* packs) {
  std::set<std::string> overridden;
  for (const auto& o : overrides) overridden.insert(apply_override(root, o));
  const Reader r(name, overridden);
  r.keys(root, "", {"schema", "name", "seed", "materials", "pairs", "gravity_m_s2", "time", "neighbor", "spheres",
                    "sphere_files", "clouds", "bond_classes", "bonds", "bond_pairs", "cohesive_particle", "impact",
                    "settle", "walls", "probes", "output", "effects", "initial_overlaps"});
  Scenario s;
  s.source_file = name;
  s.laws = laws;
  if (r.integer(root, "", "schema", 1, 1, 1) != 1) r.fail(root["schema"], "schema", "expected 1");
  s.name = r.text(root, "", "name", std::filesystem::path(name).stem().string());
  s.seed = seed ? *seed : static_cast<std::uint64_t>(r.integer(root, "", "seed", 1, 0, std::numeric_limits<long long>::max()));
  root["seed"] = s.seed;
  read_materials(r, root, s);
  read_pairs(r, root, s);
  s.gravity_m_s2 = r.vec3(root, "", "gravity_m_s2", Eigen::Vector3d(0.0, 0.0, -9.81));

  YAML::Node time = r.child(root, "", "time", true);
  r.keys(time, "time", {"duration_s", "step_s", "safety_factor", "bond_safety_factor", "steps_per_contact"});
  s.time.duration_s = r.number(time, "time", "duration_s", std::nullopt, kPositive, "> 0 (s)");
  if (time["step_s"].IsDefined() && !time["step_s"].IsNull() &&
      !(time["step_s"].IsScalar() && time["step_s"].Scalar() == "auto"))
  {
    s.time.step_s = r.number(time, "time", "step_s", std::nullopt, kPositive, "> 0 (s) or 'auto'");
    s.time.step_line = time["step_s"].Mark().is_null() ? 0 : time["step_s"].Mark().line + 1;
  }
  s.time.safety_factor = r.number(time, "time", "safety_factor", 0.2, [](double v) { return v > 0.0 && v <= 1.0; }, "in (0, 1]");
  if (time["bond_safety_factor"].IsDefined() && !time["bond_safety_factor"].IsNull())
    s.time.bond_safety_factor =
        r.number(time, "time", "bond_safety_factor", 0.5, [](double v) { return v > 0.0 && v <= 1.0; }, "in (0, 1]");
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
  read_cohesive_particle(r, root, s, build, packs);
  read_effects(r, root, s);
  if (s.spheres.empty() && !(s.particle.present && !build)) r.fail(root, "spheres", "expected at least one sphere (spheres, sphere_files, clouds or cohesive_particle)");
  check_coincident(r, root, s);
  read_walls(r, root, base, s);
  read_probes(r, root, s);
  check_pairs_complete(r, root, s);

  const std::string overlaps = r.text(root, "", "initial_overlaps", "refuse");
  if (overlaps != "refuse" && overlaps != "allow") r.fail(root["initial_overlaps"], "initial_overlaps", "expected refuse or allow, got " + overlaps);
  s.allow_initial_overlaps = overlaps == "allow";
  for (const char* key : {"initial_overlaps", "spheres", "cohesive_particle", "clouds", "sphere_files"})
    if (root[key].IsDefined() && !root[key].Mark().is_null()) {
      s.initial_overlaps_line = root[key].Mark().line + 1;
      break;
    }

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
                       std::optional<std::uint64_t> seed, bool build, const LawRegistries& laws, PackCache* packs) {
  YAML::Node root = core::load_yaml_file(file, "scenario file");
  return parse(root, file.string(), file.parent_path(), overrides, seed, build, laws, packs);
}

Scenario load_scenario_text(const std::string& yaml, const std::string& name, const std::filesystem::path& base_dir,
                            const std::vector<std::string>& overrides, std::optional<std::uint64_t> seed,
                            const LawRegistries& laws) {
  YAML::Node root = core::load_yaml_text(yaml, name);
  return parse(root, name, base_dir, overrides, seed, true, laws, nullptr);
}

}  // namespace crushlab::sim
