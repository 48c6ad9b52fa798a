#pragma once
// Scenario files (YAML, SI units): every parameter of a run. Keys are documented in assets/README.md.
// load_scenario validates everything (files it names included) before anything is written.
#include <Eigen/Dense>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "crushlab/sim/particle/cohesive_particle.hpp"
#include "crushlab/sim/bond/effects.hpp"
#include "crushlab/sim/contact/material.hpp"
#include "crushlab/sim/wall/mesh.hpp"
#include "crushlab/sim/bond/bond_registry.hpp"
#include "crushlab/sim/contact/contact_registry.hpp"

namespace crushlab::sim {

struct SphereSpec {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  int material = 0;
  bool fixed = false;                                  // moves with its initial velocity and spin, whatever the forces
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();   // constant external force (N) ...
  double force_ramp_s = 0.0;                           // ... reached linearly over this time (s)
  int part = -1;                                       // cohesive particle: part (crack-bounded region)
  int type = -1;                                       // cohesive particle: particle type (two per part)
};

struct BondSpec {
  int a = 0, b = 0;   // sphere indices
  int bond_class = 0;
  bool crack = false;  // across an internal crack surface of a cohesive particle
};

struct PairSpec {
  int material_a = 0, material_b = 0;
  PairProperties props;
};

enum class WallType { Plane, Mesh };

struct WallSpec {
  WallType type = WallType::Plane;
  std::string name;
  int material = 0;
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();   // plane: a point on it
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // plane: unit normal towards the particles
  TriangleMesh mesh;                                   // mesh walls
  std::string mesh_file;                               // as resolved, for the record
  // Rigid translation (platens of the material tests): the wall moves with this velocity, reached
  // linearly over velocity_ramp_s from rest. Its contacts see the particle's velocity relative to it.
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  double velocity_ramp_s = 0.0;
  bool moving() const { return velocity_m_s.squaredNorm() > 0.0; }
  // Displacement from the position in the file at time t (m), and the velocity then (m/s).
  Eigen::Vector3d offset_at(double t_s) const {
    if (velocity_ramp_s > 0.0 && t_s < velocity_ramp_s) return velocity_m_s * (0.5 * t_s * t_s / velocity_ramp_s);
    return velocity_m_s * (t_s - 0.5 * velocity_ramp_s);
  }
  Eigen::Vector3d velocity_at(double t_s) const {
    return velocity_ramp_s > 0.0 && t_s < velocity_ramp_s ? Eigen::Vector3d(velocity_m_s * (t_s / velocity_ramp_s)) : velocity_m_s;
  }
};

struct ProbeSpec {
  std::string name;
  int sphere = 0;          // index into the sphere list
  int other_sphere = -1;   // either another sphere ...
  int wall = -1;           // ... or a wall
};

struct TimeSpec {
  double duration_s = 0.0;
  std::optional<double> step_s;      // fixed step; refused above the stability bound
  int step_line = 0;                 // line of time.step_s in the file (for messages)
  double safety_factor = 0.2;        // auto step: fraction of the Rayleigh time
  // auto step, opt-in: this fraction of the bonded network's true stability bound (Lanczos) instead of
  // safety_factor x the per-sphere bond bound (the default, kept while the loop's calibrations use it)
  std::optional<double> bond_safety_factor;
  double steps_per_contact = 50.0;   // auto step: at least this many steps per Hertz contact
};

// The cohesive particle of the impact experiment, as built (see cohesive_particle.hpp).
struct CohesiveParticleInfo {
  bool present = false;
  CohesiveParticleSpec spec;
  int bulk_material = 0, sub_material = 0;   // sub_material: bulk elastic constants, scaled density
  int first_sphere = 0, sphere_count = 0, first_bond = 0, bond_count = 0;
  double bulk_density_kg_m3 = 0.0, mass_kg = 0.0;
  double solid_fraction = 0.0, max_overlap_rel = 0.0, coordination = 0.0, density_scale = 1.0, build_s = 0.0;
  int packing_iterations = 0, crack_bonds = 0, defect_bonds = 0;
  double speed_m_s = 0.0;                     // impact speed
  double gap_m = 0.0;                         // from the particle's front to the target at t = 0
  Eigen::Vector3d direction = -Eigen::Vector3d::UnitZ();
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  // the particle's centre at t = 0 (sphere of diameter_m)
  double quiet_time_s = 2.0e-4;               // settled: no bond broken for this long ...
  double settle_check_s = 2.0e-5;             // ... checked this often, fragments separating
};

struct OutputSpec {
  int energy_samples = 200;          // rows of energy.csv over the run
  double vtk_every_s = 0.0;          // ParaView frames (vtk/, run.pvd) this often; 0 = none
  std::vector<double> state_times_s; // also a frame at the first step at or after each of these times
};

// The law registries a scenario's names are read from (the built-in ones, or copies with more). A
// caller's own registry must outlive the scenario and every Simulation made from it, and gets no
// more laws after loading (the engine keeps pointers to its entries). A run directory records law
// names only: `render` and the loop reread it with the built-in registries.
class PackCache;

struct LawRegistries {
  const ContactLawRegistry* contact = &builtin_contact_laws();
  const BondLawRegistry* bond = &builtin_bond_laws();
};

struct Scenario {
  std::string source_file;           // path of the YAML file
  std::string name;
  std::uint64_t seed = 1;
  std::vector<Material> materials;
  std::vector<PairSpec> pairs;
  Eigen::Vector3d gravity_m_s2 = Eigen::Vector3d(0.0, 0.0, -9.81);
  TimeSpec time;
  double skin_m = 0.0;               // Verlet skin; <= 0: 0.4 x smallest radius
  std::vector<SphereSpec> spheres;
  std::vector<BondClass> bond_classes;
  std::string contact_law;    // pairs[].law (the registry's default_name() if unnamed): one contact law for every pair
  LawRegistries laws;                         // the registries the laws were read from (they must outlive the scenario)
  std::vector<BondSpec> bonds;       // created at t = 0 with zero force
  std::vector<WallSpec> walls;
  std::vector<ProbeSpec> probes;
  CohesiveParticleInfo particle;
  EffectsSpec effects;               // candidate effects, all off unless the scenario names them
  OutputSpec output;
  // Bodies that overlap at t = 0 without a bond between them (a sphere in a wall, two spheres in
  // each other) start with stored energy that no input asked for: refused unless the scenario says
  // `initial_overlaps: allow` (then the run reports them). A cohesive particle's bonded sub-spheres
  // may overlap (the packing's residual); they are not counted.
  bool allow_initial_overlaps = false;
  int initial_overlaps_line = 0;     // line of initial_overlaps (or of spheres) for messages
  std::string resolved_yaml;         // the scenario after overrides, as YAML (written to the run dir)

  int material_index(const std::string& name) const;  // -1 if absent
  int bond_class_index(const std::string& name) const;  // -1 if absent
  const PairProperties* pair(int a, int b) const;      // nullptr if absent
};

// The sub-sphere material of a bonded body (the cohesive particle, a material-test specimen): the bulk
// material with its density x density_scale (so the body weighs what the solid would), interacting
// like the bulk (its pair entries copied). Appended to s.materials; returns its index.
int add_subsphere_material(Scenario& s, int bulk_material, double density_scale);

// Loads and validates a scenario. `overrides` are "dotted.key=value" strings (value in YAML syntax),
// applied before validation; `seed` replaces the file's seed. Throws InputError on any problem.
// build = false validates without building the cohesive particle (fast; its spheres are then absent).
// `laws`: the contact and bond laws the file may name (the built-in ones, or copies with more).
// `packs` (optional): packed cohesive particles shared with other loads (pack_cache.hpp; same result).
Scenario load_scenario(const std::filesystem::path& file, const std::vector<std::string>& overrides = {},
                       std::optional<std::uint64_t> seed = std::nullopt, bool build = true, const LawRegistries& laws = {},
                       PackCache* packs = nullptr);

// The same from YAML text (tests); `name` stands for the file in messages, relative paths resolve against base_dir.
Scenario load_scenario_text(const std::string& yaml, const std::string& name, const std::filesystem::path& base_dir,
                            const std::vector<std::string>& overrides = {},
                            std::optional<std::uint64_t> seed = std::nullopt, const LawRegistries& laws = {});

}  // namespace crushlab::sim
