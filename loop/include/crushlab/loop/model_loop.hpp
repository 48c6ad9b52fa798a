#pragma once
// The model-measurement loop: `crushlab loop --measured M.yaml --out DIR [--model SCENARIO] [--quick]`.
//
//   1. Residuals. The model runs at every measured condition, R repeats with recorded seeds (the same
//      seeds for every candidate: common random numbers). For every measured number (each sieve class
//      a piece of the feed can be retained on — the classes the model's sub-sphere diameters fall in
//      merged into one, a single sub-sphere's size being the model's resolution —, pieces, crushing ratio, sand ratio, velocity, mass share;
//      for a material condition the macro values of the model's material in virtual rock tests, every
//      repeat a new specimen: UCS, E, nu, BTS, UCS/BTS)
//        z = (model mean - measured mean) / sqrt(sem_model^2 + sem_data^2 + floor^2)
//      (sem from the repeat scatter of each side; floor the larger of the settings file's minimum — the
//      scale's precision; for a sieve class abs + rel x measured share — and the measured resolution
//      floor: the base model at the mode's reference_scale against its own resolution, per group).
//      chi2 sums z^2 over the numbers. N counts the informative ones: a number equal on both sides
//      without scatter in every repeat and every model run (an empty class on both sides, a velocity the
//      model takes as given) has z = 0 by construction and is no degree of freedom; the report lists
//      them. A condition left with none is refused (file, line, key). error = sqrt(chi2 / N).
//   2. Candidates (effects.hpp in sim/, measurement_effects.hpp here), one parameter each, 0 = off;
//      simulated ones (new runs: a piecewise-linear surrogate between their grid points) and post-run
//      ones (comminution and the measurement chain, applied to the kept breakage records at any
//      parameter). Several compose: post-run effects act together on the records of at most one
//      simulated effect — or, with `joint:` in the settings (loop_joint.cpp), every candidate is a
//      parameter of one emulated model: a Latin hypercube of joint runs, a Gaussian process per measured
//      number whose variance enters the likelihood, history-matching waves, a fit run that checks it;
//      the steps below then run on the emulator with any set of candidates together.
//   3. Statistics calibrated on null data (loop_null.cpp): null sets from the base model's own repeats
//      (bootstrapped seeds at the reference resolution, plus the data's stated noise) scale every floor
//      so their median chi2 is chi2_N's, give the observed chi2's p, and — the first decision_sets of
//      them through the whole selection — the false-find rate at alpha (loop.json -> null).
//   4. Forward stepwise selection (loop_select.hpp): rank the candidates by the share of the current
//      residual their signature explains, fit the leading ones jointly with the adopted set (coordinate
//      descent), score each by leave-one-condition-out (held-out chi2 + penalty per parameter), adopt the
//      best while it lowers the held-out chi2 by more than min_improvement — asked even of a fit within
//      the noise, whose omnibus chi2 a coherent shift can hide in —; a candidate whose chi2 is flat or
//      piecewise constant at its minimum is not identifiable and not adopted. Intervals: profile
//      likelihood, chi2 <= chi2_min + 1, each crossing resolved by bisection.
//   5. Outcome (loop_verdict.cpp): none when nothing is adopted and the base chi2 is within the noise
//      (p > alpha: calibrated, or chi2 with N degrees of freedom, Wilson-Hilferty); every adopted effect ("a+b") if the fit is then within the
//      noise (in-sample chi2 on N - k) and no parameter sits at its range's bound; partial, with the
//      reasons, when a parameter is within 1 % of a bound, a measurement effect deletes model output
//      wholesale or its interval reaches that value (a model discrepancy), or the fit stays beyond the noise (the largest remaining
//      residuals named); unexplained when no candidate is adopted and the residual is significant.
//      Never a forced fit. Each candidate's largest signature over its evaluated range says whether the
//      measured conditions could reveal it at all (below min_improvement: not identifiable at these
//      conditions).
// Writes DIR/loop.json, DIR/report.md, DIR/residuals.csv, DIR/fitted_scenario.yaml (the fitted model, loop_fitted.cpp), DIR/plots/*.png (gnuplot), DIR/cache/ (run summaries by
// scenario hash: a second loop over the same model reuses them), DIR/runs/.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace crushlab::loop {

struct LoopCandidate {
  std::string name, parameter, unit, meaning, source;
  double lo = 0.0, hi = 0.0;          // the fitted parameter's range (0 = off lies inside)
  std::vector<double> grid;           // simulated effects: the parameter values run (besides 0)
  bool simulated = false;             // true: needs new runs; false: applied to kept records
  bool acts_alone = true;             // false: changes nothing without another candidate (rate_threshold without rate_strength)
  // A measurement effect that at this value deletes model output wholesale (fines_lost = 1): fitted
  // there it is a model discrepancy, not a lab effect. NaN: none.
  double wholesale_at = std::numeric_limits<double>::quiet_NaN();
  std::string wholesale_means;        // what it deletes, in words
  // keys: the simulated effect's other parameters (sim's effect library), held at these values in its runs.
  std::vector<std::pair<std::string, double>> fixed_keys;
};

struct ModeSettings {
  double resolution_scale = 1.0;      // sub-sphere radii and bond disc radii x s, bond stiffness x 1/s
  int repeats = 4;
  std::uint64_t seed_base = 1000;
  double reference_scale = 0.0;       // > 0: the base model also runs at this (finer) resolution; the difference sets the floors
  int floor_repeats = 0;              // seeds of the floors' paired runs (base and reference); 0: repeats
  // true: the model's predictions corrected by the base model's paired difference from the reference
  // resolution (Kennedy & O'Hagan 2000's additive discrepancy between two levels of a code), its standard
  // error in the likelihood, in place of the measured resolution floor (docs/loop.md)
  bool resolution_correction = false;
  int floor_seeds() const { return floor_repeats > repeats ? floor_repeats : repeats; }
};

// Joint calibration (loop_joint.cpp): every candidate a parameter of one emulated model — a Latin
// hypercube of joint runs, a Gaussian process per measured number, history-matching waves.
struct JointSettings {
  bool on = false;
  int design_points = 12;             // the first wave's Latin hypercube (the base model is run besides)
  int waves = 2;                      // history-matching waves after it
  int wave_points = 6;                // runs per wave: the best fit and maximin points of the non-implausible region
  double implausibility = 3.0;        // a point is implausible where some number's |z| exceeds this (Pukelsheim's 3 sigma)
  int refits = 3;                     // fit runs that may join the design where the emulator missed the fit
  int validation_points = 0;          // Latin-hypercube points run after the waves, predicted first, never trained on
  std::uint64_t seed = 11;
};

struct LoopSettings {
  std::string source_file;
  ModeSettings quick{1.5, 3, 1000}, full{1.0, 5, 1000};
  ModeSettings lab_quick{1.3, 4, 500000}, lab_full{0.85, 5, 500000};  // synth-lab: finer, other seeds
  double floor_psd_abs = 0.003, floor_psd_rel = 0.05, floor_pieces = 0.5, floor_crushing_ratio_rel = 0.05, floor_sand_ratio = 0.01, floor_velocity_rel = 0.003,
         floor_mass_share = 0.02;
  double floor_material_rel = 0.05;   // material tests' macro values (UCS, E, nu, BTS, UCS/BTS), relative
  double alpha = 0.01;                // significance level of the chi2 tests
  double min_improvement = 8.6;       // held-out chi2 drop that counts (6.63, chi2_1 at 1 %, + 2 per parameter)
  double penalty_per_parameter = 2.0;
  // Another candidate "as good" as an adopted one (not unique) when its in-sample chi2 is within this of
  // the adopted one's at the step (equal parameter counts, so a difference of AIC): Burnham & Anderson
  // 2002, sec. 2.6, "Delta_i > 10: essentially no support".
  double alternative_margin = 10.0;
  int fit_leading = 4;                // candidates fitted per step, by projection share
  int max_effects = 3;                // effects adopted at most (forward stepwise selection)
  // The adopted parameters' parametric-bootstrap intervals (loop_bootstrap.cpp): data sets drawn about
  // the fitted model with the likelihood's own errors, each refitted; 0: none.
  int bootstrap_sets = 100;
  // The statistics calibrated on null data (loop_null.cpp): null sets for the floors and p, of them the
  // first decision_sets through the whole selection (the false-find rate); 0 floor sets: no calibration.
  int null_floor_sets = 200, null_decision_sets = 50;
  double null_min_floor_scale = 1.0;  // the floors are scaled by at least this (1: widened where the null needs, never narrowed)
  std::uint64_t null_seed = 7;
  double fines_below_mm = 2.36;       // fines_lost acts on the mass passing this sieve
  double reference_diameter_m = 0.015;  // size_strength's D_ref
  std::vector<double> design_diameters_m, design_speeds_m_s;  // the grid searched for the shot to make next
  std::vector<LoopCandidate> candidates;
  JointSettings joint;
};

// assets/loop/loop.yaml (documented there); throws InputError with file, line and key.
LoopSettings load_loop_settings(const std::filesystem::path& file);

// Scenario overrides that coarsen (s > 1) or refine (s < 1) the cohesive particle's resolution while
// keeping its bulk stiffness and strength: radii x s, bond stiffness per area x 1/s (a bond's
// stiffness k A / (r_a + r_b) ~ E is then kept), strengths (Pa) unchanged.
std::vector<std::string> resolution_overrides(const std::filesystem::path& scenario, double scale);

struct LoopOptions {
  std::vector<std::filesystem::path> measured;  // measured-data files, read as one data set: required
  std::filesystem::path out_dir, model, settings;  // model scenario, loop settings (assets/loop/loop.yaml): required
  std::filesystem::path cache_dir;    // default out_dir / cache
  std::filesystem::path sizing_file;  // imaging/'s sizing parameters, for conditions given as frames or a tray photo
  bool quick = false;
  int threads = 1;
  int mpi_rank = 0, mpi_size = 1;
  // Exchanges run results between ranks; must return all results on every rank (MPI allgather).
  std::function<std::vector<std::pair<int, std::string>>(const std::vector<std::pair<int, std::string>>&)> allgather;
  std::function<bool(const std::string& stage, int done, int total)> progress;  // return false to stop
};

// Runs the loop; every rank computes the same result, rank 0 writes the outputs. Returns loop.json.
nlohmann::json run_loop(const LoopOptions& opt);

// `crushlab synth-lab`: measured data with a hidden effect, made through the whole chain.
struct SynthOptions {
  std::string effect = "none";        // none, or NAME[=VALUE][+NAME[=VALUE]...]: several at once, a value given or drawn
  std::filesystem::path cache_dir;    // non-empty: each measured shot (record, velocity, photo sizes) kept by its scenario's hash
  std::uint64_t seed = 1;
  std::filesystem::path out_file, model, settings, work_dir;  // work_dir default: <out_file stem>_lab/
  std::filesystem::path flight_camera, tray_camera, sizing_file;  // the lab's rigs and sizing parameters (assets/)
  bool quick = false;
  int threads = 1;
  std::function<bool(const std::string& stage, int done, int total)> progress;
};

// Effects synth-lab can hide: every loop candidate and one outside the library (batch_strength).
std::vector<std::string> synth_effect_names();

// Writes out_file (schema 2, naming no effect) and <out_file stem>.truth.json; returns the truth.
nlohmann::json synth_lab(const SynthOptions& opt);

}  // namespace crushlab::loop
