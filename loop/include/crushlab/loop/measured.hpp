#pragma once
// Measured data for the model-measurement loop (format in assets/measured/README.md): per condition —
// material, feed size, impact velocity, repeats — any of: mass retained per sieve class (per repeat, or
// mean with its standard deviation), pieces, crushing ratio, sand-forming ratio, measured velocity, and
// optionally flight frames or a tray photo for imaging/ to measure. A material condition instead names
// virtual rock tests (sim/material/material_test.hpp) and the macro values measured on the rock: UCS,
// Young's modulus, Poisson's ratio, Brazilian tensile strength, their ratio, and dynamic (SHPB)
// strengths at their strain rates.
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace crushlab::loop {

// A measured quantity: its repeats' values, or their mean and standard deviation over n repeats.
struct Stat {
  double mean = 0.0, std = 0.0;
  int n = 0;
  double sem() const { return n > 1 ? std / std::sqrt(static_cast<double>(n)) : std; }  // standard error of the mean
  static Stat of(const std::vector<double>& values);
};

// One dynamic (SHPB) test's strength at its strain rate at failure. strength.std holds every scatter
// the loader combined (see load_measured: the gauges', the specimens', the strain rate's).
struct DynamicStrength {
  std::string test;                      // the test's name (the source's)
  double strain_rate_s = 0.0, strain_rate_sd_s = 0.0;
  Stat strength_mpa;
  int line = 0;
};

struct MeasuredCondition {
  std::string name;
  std::string material;
  std::string file;                      // the measured-data file it comes from
  int line = 0;                          // where the condition starts in its file (1-based)
  double diameter_m = 0.0, speed_m_s = 0.0;
  int repeats = 1;
  std::vector<double> sieve_mm;          // apertures, largest first; the pan (0) last
  std::vector<Stat> retained_fraction;   // per class, over repeats (empty: no PSD measured)
  std::optional<Stat> pieces, crushing_ratio, sand_ratio, velocity_mps;
  std::optional<Stat> mass_share;        // mass share of the sieve classes inside mass_share_range_mm
  double mass_share_lo_mm = 0.0, mass_share_hi_mm = 0.0;
  std::filesystem::path frames, tray_photo;  // optional raw data (absolute)
  // A material condition (no diameter, speed or impact observables): the test files the model's
  // material is run in (absolute; at most one ucs and one brazilian) and the rock's macro values.
  std::filesystem::path ucs_test, brazilian_test, shpb_test;
  std::optional<Stat> ucs_mpa, young_gpa, poisson_ratio, tensile_mpa, strength_ratio;  // strength_ratio = UCS / BTS
  std::vector<DynamicStrength> dynamic_strength;  // SHPB strengths at their strain rates (shpb_test)
  std::vector<double> shpb_rates_s;      // the shpb test's nominal rates: the model's points, interpolated in log rate
  bool is_material() const { return !ucs_test.empty() || !brazilian_test.empty() || !shpb_test.empty(); }
};

struct MeasuredData {
  std::string source_file, name;         // several files: their names joined with " + "
  std::vector<MeasuredCondition> conditions;
};

// Throws InputError with file, line and key on any problem.
MeasuredData load_measured(const std::filesystem::path& file);
// Several files read as one data set (an impact lab's report and a rock-test report, say): the
// conditions in order, names unique across the files.
MeasuredData load_measured(const std::vector<std::filesystem::path>& files);

}  // namespace crushlab::loop
