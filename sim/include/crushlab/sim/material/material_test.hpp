#pragma once
// Virtual rock-mechanics tests of the bonded-particle material (what every BPM user calibrates with;
// Potyondy & Cundall 2004, sec. 3): a specimen of bonded sub-spheres, built with the sub-spheres,
// bonding rule and bond classes of a scenario's cohesive particle, loaded between two platens (mesh
// walls driven towards each other at a declared speed, no gravity):
//   ucs        uniaxial compression of a cylinder (axis z): sigma = F / (pi D^2 / 4); Young's modulus
//              and Poisson's ratio from the specimen's own strains (ISRM 1979 suggested method:
//              tangent values at 50 % of the peak, here the least-squares slope over 30-70 %)
//   brazilian  a disc (axis x) compressed across a diameter: sigma_t = 2 F / (pi D t)
//              (ISRM 1978, Brazilian test; Hondros 1959)
//   platen     the scenario's cohesive particle itself crushed between the platens:
//              sigma = 2.8 F / (pi d^2) (Hiramatsu & Oka 1966, Int. J. Rock Mech. Min. Sci. 3, 89)
//   tension    direct tension of a cylinder (axis z) pulled by its ends: the sub-spheres within
//              grip_length_m of either end are the grips (bonded end caps: they move at the grip
//              speed whatever the forces, ramped from rest); sigma_t = F / (pi D^2 / 4) at the peak
//              (ISRM 1978, direct tension), F the mean of the two grips' reactions; no platens
//   shpb       dynamic compression as in a split-Hopkinson bar (Kolsky 1949; ISRM 2012, Zhou et al.):
//              the far (bottom) platen at rest as the transmitter bar, the near one driven at
//              v = eps_dot L (the incident bar), so the nominal strain rate is eps_dot; the stress is
//              the far platen's force / (pi D^2 / 4); the two ends' forces are compared at the peak
//              (SHPB's equilibrium check, R = 2 |F_1 - F_2| / (F_1 + F_2)); the strain rate at failure
//              is the ends' (the platens' relative speed over L, as the bars measure it) over the pre-peak
//              rows from 50 % to 100 % of the peak, the middle half's gauge rate beside it.
//              Run at each of strain_rates_s, then at static_rate_s as the quasi-static reference,
//              and, when the material has a rate law, every rate again without it (the model's own
//              inertial rate effect, measured before any rate law).
// F is the mean of the two platens' forces (ucs, brazilian, platen). Every test but shpb runs to a
// drop after the peak (or a strain limit) and, unless told not to, again at half the speed: the peak
// changing by less than 3 % shows the test was quasi-static (stated in summary.json).
//
// Files (keys in assets/README.md, "Material tests"): the test file names the scenario it takes the
// material from (`material_from`), the specimen, the loading and the platens.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "crushlab/sim/scenario/scenario.hpp"

namespace crushlab::sim {

enum class MaterialTestKind { Ucs, Brazilian, Platen, Tension, Shpb };

// A measured strength table (the Savonnieres data's strength.csv form): one row per test.
struct MeasuredStrength {
  std::string test, method;           // method: UCS or SHPB
  double strength_pa = 0.0, strength_sd_pa = 0.0, strain_rate_s = 0.0, strain_rate_sd_s = 0.0;
  bool failed = true;
};
// Reads it strictly (header with at least test, method, strength_mpa, strength_sd_mpa, strain_rate_s,
// strain_rate_sd_s, failed; every row's required fields numbers, every other column but test, method and
// failed a number or empty); InputError with file, line, column.
std::vector<MeasuredStrength> read_measured_strengths(const std::filesystem::path& file);

struct MaterialTestSpec {
  std::string source_file, name;
  MaterialTestKind kind = MaterialTestKind::Ucs;
  std::uint64_t seed = 1;
  Scenario material;                  // the scenario it takes the material from (the particle built only for `platen`)
  // Specimen (ucs, brazilian).
  double diameter_m = 0.010;
  double length_m = 0.020;            // cylinder length (ucs) or disc thickness (brazilian)
  bool cubic = false;                 // simple-cubic lattice of the first sub-sphere radius (closed-form checks)
  double lattice_spacing = 1.025;     // cubic: centre distance / (2 r)
  std::vector<int> classes;           // bond classes drawn per bond (default: the particle's part classes)
  double defect_fraction = 0.0;       // share of bonds given a weaker class (default: the particle's)
  // Loading.
  double platen_speed_m_s = 0.05;     // each platen, towards the other
  double ramp_s = 2.0e-4;             // the speed is reached linearly over this time
  double gap_m = 1.0e-5;              // platen to specimen at t = 0
  double stop_below_peak = 0.7;       // stop once the stress falls below this share of the peak
  double max_strain = 0.05;           // ... or at this platen strain
  int samples = 500;                  // rows of the stress-strain curve up to max_strain
  bool quasi_static_check = true;     // run again at half the speed
  double grip_length_m = 0.0;         // tension: sub-spheres whose centres lie this close to an end grip it
  std::vector<double> strain_rates_s; // shpb: the nominal strain rates, one run each (1/s)
  double static_rate_s = 5.0;         // shpb: the quasi-static reference's rate (1/s)
  // The lab test's strain rate (1/s) that the quasi-static run stands for (ucs, brazilian, tension,
  // platen: loading.physical_rate_s; shpb's static reference: loading.static_physical_rate_s); the rate
  // law sees each bond's rate x physical / nominal simulated rate. 0: the run's own rate.
  double physical_rate_s = 0.0;
  std::filesystem::path measured_file;  // shpb: measured strengths (CSV: method, strength_mpa, strain_rate_s, ...), optional ...
  std::vector<MeasuredStrength> measured;  // ... as read (and checked) with the test file
  // Platens.
  std::filesystem::path platen_file;  // a flat mesh, normal along z, placed centred on the axis
  double platen_scale = 1.0;
  int platen_material = -1;           // index into material.materials
  int line_of_specimen = 0, line_of_loading = 0, line_of_platens = 0;
};

// Reads and checks a test file: `overrides` apply to it, `material_overrides` to the scenario it
// names (both "dotted.key=value"); every problem is an InputError with file, line and key.
MaterialTestSpec load_material_test(const std::filesystem::path& file, const std::vector<std::string>& overrides = {},
                                    const std::vector<std::string>& material_overrides = {},
                                    std::optional<std::uint64_t> seed = std::nullopt);

// The test's scenario: specimen, platens (moving at `speed_m_s` each), no gravity. Refuses a
// specimen without bonds and platens that do not cover it. `packs` (optional): packed specimens shared
// with other tests (pack_cache.hpp; the same specimen as packed afresh).
Scenario material_test_scenario(const MaterialTestSpec& t, double speed_m_s, PackCache* packs = nullptr);
// The same set-up with the platens at another speed (each), the run's duration to max_strain with it;
// tension: the grips at that speed (each), shpb: the near platen at that speed, the far one at rest.
// A quasi-static run (not shpb) with physical_rate_s set: the rate law's rate_scale = physical_rate_s /
// the nominal rate, 2 v / (the specimen's extent along the load, less the grips).
Scenario with_platen_speed(const Scenario& s, const MaterialTestSpec& t, double speed_m_s);
// The rate law of `s` seeing `physical_rate_s` where the run loads at `simulated_rate_s` (nothing when
// physical_rate_s is 0).
void set_physical_rate(Scenario& s, double simulated_rate_s, double physical_rate_s);
// shpb: the near platen's speed for a nominal strain rate, v = eps_dot L (L the specimen's length).
double shpb_platen_speed_m_s(const MaterialTestSpec& t, double strain_rate_s);

struct MaterialTestProgress {
  double strain;     // platen strain reached
  double fraction;   // of the stopping strain (an estimate while the peak is ahead)
  int pass;          // 1: at the test's speed, 2: the half-speed check
};

struct MaterialTestOptions {
  std::filesystem::path out_dir;      // created; must be new or empty
  int threads = 1;
  std::function<bool(const MaterialTestProgress&)> progress;  // false stops (marked interrupted)
};

// One loading curve: a row per sample.
struct MaterialCurve {
  std::vector<double> t_s, platen_strain, axial_strain, lateral_strain, force_n, stress_pa;
  std::vector<double> force_near_n, force_far_n;  // the two ends' forces (top platen or grip, bottom), tension > 0 in tension
  std::vector<long> bonds_broken;
  long broken_tension = 0, broken_shear = 0;  // bonds broken by the end, by failure mode
  bool complete = true;
};

struct MaterialTestResult {
  nlohmann::json summary;             // as written to summary.json
  MaterialCurve curve, half_speed;    // shpb: the first rate's curve (every rate's is in the run directory)
  bool complete = true;
};

// Runs the test and writes the run directory: stress_strain.csv (and stress_strain_half_speed.csv),
// stress_strain.png (gnuplot; the script and data stay beside it), summary.json, run.status.
MaterialTestResult run_material_test(const MaterialTestSpec& t, const MaterialTestOptions& opt);

// Loads one curve at a platen speed without writing anything (tests, calibration).
MaterialCurve load_specimen(const MaterialTestSpec& t, double speed_m_s, int threads,
                            const std::function<bool(const MaterialTestProgress&)>& progress = {}, PackCache* packs = nullptr);
// ... of a set-up already built (material_test_scenario / with_platen_speed): the specimen is packed once.
MaterialCurve load_specimen(const MaterialTestSpec& t, const Scenario& s, int threads,
                            const std::function<bool(const MaterialTestProgress&)>& progress = {});

// The macro values of one curve: peak stress and strain, and for ucs E and nu (nlohmann::json object);
// shpb: the strain rate at failure and the equilibrium ratio at the peak.
nlohmann::json material_macro_values(const MaterialTestSpec& t, const MaterialCurve& c);

// shpb (material_test_dynamic.cpp): every rate, the static reference, the runs without the rate law,
// and the measured strengths near each rate; fills summary["shpb"] and writes one curve per run.
void run_shpb_series(const MaterialTestSpec& t, const MaterialTestOptions& opt, MaterialTestResult& res);



const char* material_test_name(MaterialTestKind k);

// A curve as stress_strain.csv has it (header and one row per sample).
std::string material_curve_csv(const MaterialCurve& c);

}  // namespace crushlab::sim
