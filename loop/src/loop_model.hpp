#pragma once
// Internal to loop/: what the loop and synth-lab share — the settings, the candidates' scenario
// overrides and post-run parameters, and the observables of one shot.
#include <filesystem>
#include <string>
#include <vector>

#include "crushlab/loop/measured.hpp"
#include "crushlab/loop/measurement_effects.hpp"
#include "crushlab/loop/model_loop.hpp"
#include "crushlab/sim/analysis/comminution.hpp"

namespace crushlab::loop::detail {

// Post-run parameters: comminution and the measurement chain.
struct PostParams {
  sim::ComminutionEffect comminution;
  MeasurementEffects measurement;
};

// A candidate at parameter theta: scenario overrides (simulated effects) or post-run parameters.
std::vector<std::string> candidate_overrides(const LoopSettings& st, const std::string& name, double theta);
// The same without the candidate's fixed keys (candidates.NAME.keys).
std::vector<std::string> candidate_overrides_plain(const LoopSettings& st, const std::string& name, double theta);
// The overrides of candidates set together (names[i] at thetas[i]; post-run ones add none): each one's own,
// and the rate law's threshold (rate_threshold) merged into rate_strength's (alone it changes nothing).
std::vector<std::string> set_overrides(const LoopSettings& st, const std::vector<std::string>& names, const std::vector<double>& thetas);
PostParams candidate_post(const LoopSettings& st, const std::string& name, double theta);
// A measurement effect fitted at (within tol), or with its chi2 + 1 interval [lo, hi] reaching, the value
// that deletes model output wholesale (fines_lost = 1): the model discrepancy, in words; empty otherwise
// (loop_verdict.cpp).
std::string wholesale_discrepancy(const LoopCandidate& c, double theta, double lo, double hi, double tol);
// Adds a post-run candidate at theta to p (several post-run effects compose); simulated ones add nothing.
void apply_post(const std::string& name, double theta, PostParams& p);

// The observables of one shot, as the lab reports them.
struct Shot {
  std::vector<double> psd;   // retained fraction per class of the condition's sieve series (pan last)
  double pieces = 0.0, crushing_ratio = 0.0, sand_ratio = 0.0, velocity_mps = 0.0, mass_share = 0.0;
  // A material condition's repeat: the macro values of one specimen (per test) of the model's material.
  double ucs_mpa = 0.0, young_gpa = 0.0, poisson_ratio = 0.0, tensile_mpa = 0.0, strength_ratio = 0.0;
  // ... and its SHPB strengths: per nominal rate of the test, the strain rate at failure and the strength.
  std::vector<double> dynamic_rate_s, dynamic_mpa;
};

// A shot's dynamic strength at a strain rate: the least-squares line of its strengths in log10 of its
// rates at failure, there — the log-linear trend the measured file's scatter is stated about
// (measured.cpp), so model and data are compared alike. A rising pulse fails a weak specimen well below
// its nominal rate (a 140 /s test near 95 /s at half the bonds' strength), so the rates at failure move
// with the parameters; a line through them moves smoothly, where interpolation between them bent each
// time a measured rate crossed one (the emulator's misses at the weak corner: docs/loop.md). A measured
// rate outside the model's rates at failure is extrapolated along the line: loop.json -> shpb_rates.
double dynamic_strength_at(const Shot& s, double rate_s);

// A file's bytes ("" when it cannot be read): what the loop's and synth-lab's cache keys hash.
std::string file_text(const std::filesystem::path& f);

// The series a condition is sieved on (its own, or the default), the pan last.
std::vector<double> sieve_series(const MeasuredCondition& c);

// Mass share of the classes inside [lo, hi] mm.
double mass_share(const std::vector<double>& sieve_mm, const std::vector<double>& fraction, double lo_mm, double hi_mm);

// A model shot: the record's fragments after comminution, sized with the sizing bias, sieved on the
// series, fines lost, the velocity as measured.
Shot observe(const sim::BreakageRecord& r, double speed_m_s, const MeasuredCondition& c, const PostParams& p);
// observe in its two parts: the record comminuted, its optical sizes biased and sieved (what depends on
// the comminution and the sizing bias only: the loop keeps it per record and those parameters,
// Loop::shots), then the fines lost, the ratios and the velocity (cheap; every other parameter).
sim::SieveAnalysis sieve_shot(const sim::BreakageRecord& r, const MeasuredCondition& c, const PostParams& p);
Shot observe_sieved(const sim::SieveAnalysis& a, double feed_diameter_m, double speed_m_s, const MeasuredCondition& c, const PostParams& p);
// What sieve_shot depends on in p, as a key ("on|e_0|e_c|t10|sizing_bias|optical_above_mm").
std::string sieve_key(const PostParams& p);

// Ratios (paper eqs. 10, 11) from fractions on a series.
void ratios(const std::vector<double>& sieve_mm, const std::vector<double>& fraction, double feed_diameter_m, Shot& s);

}  // namespace crushlab::loop::detail
