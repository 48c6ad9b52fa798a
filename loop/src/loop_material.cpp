// The loop's material conditions (loop_engine.hpp): the model's material — at the mode's resolution,
// with the candidate's overrides — in the virtual rock tests a condition names
// (sim/material/material_test.hpp), a new specimen every repeat (seed_base + r, the impacts' seeds),
// at the test file's platen speed without its half-speed check; each result cached by the resolved
// test and material, as the impacts are by their scenario.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/sim/campaign/campaign.hpp"
#include "crushlab/sim/material/material_test.hpp"
#include "crushlab/sim/particle/pack_cache.hpp"
#include "loop_engine.hpp"

namespace crushlab::loop {

namespace fs = std::filesystem;
using detail::Shot;

namespace {

constexpr const char* kMaterialCacheVersion = "material_values 2 (peak to the stop rule; E, nu over 30-70 % of the peak on the rising branch)";

// A loop's run whose curve still rises at the test's strain limit is run again to twice the limit (and
// twice the rows: about the same strain per row, the ramp's and gap's time aside), at most
// kStrainExtensions times and never past the reader's own limit kMaxStrain: the loop chooses the
// parameters, and a stronger or softer material than the test was written for peaks later. Refused
// past that (a peak at the limit is a lower bound, not a strength).
constexpr int kStrainExtensions = 2;
constexpr double kMaxStrain = 0.5;  // loading.max_strain's upper bound (material_test_spec.cpp)
constexpr int kMaxSamples = 100000;  // loading.samples' upper bound

// The macro values of one curve of the test at a platen speed, checked: the run complete and its peak
// before the strain limit (extended as above). `at`: where, in words, for the messages ("" or "at 50 /s").
nlohmann::json checked_curve_values(const sim::MaterialTestSpec& spec, double speed_m_s, const fs::path& test, std::uint64_t seed,
                                    const std::vector<std::string>& material_overrides, int threads, const std::function<bool(double)>& progress,
                                    sim::PackCache& packs, const std::string& at) {
  sim::MaterialTestSpec run = spec;
  for (int extension = 0;; ++extension) {
    const sim::MaterialCurve c =
        sim::load_specimen(run, speed_m_s, threads, [&](const sim::MaterialTestProgress& q) { return !progress || progress(q.fraction); }, &packs);
    const std::string where = at.empty() ? std::string() : " " + at;
    if (!c.complete) throw std::runtime_error(fmt::format("loop: material test {}{} (seed {}) was interrupted; run the loop again to go on", test.string(), where, seed));
    nlohmann::json m = sim::material_macro_values(run, c);
    if (!m["peak_is_last_row"].get<bool>()) return m;
    if (extension == kStrainExtensions || run.max_strain >= kMaxStrain) {
      // The strains it ran to, in words: "0.5" alone where the test was written at the reader's limit.
      const std::string strains = extension == 0 ? fmt::format("at {:g}", spec.max_strain)
                                                 : fmt::format("at {:g}, and run again to {:g}", spec.max_strain, run.max_strain);
      throw InputError(test.string(), spec.line_of_loading, "loading.max_strain",
                       fmt::format("expected a strain limit past the peak: the curve still rises {} ({}seed {}, material overrides: {})", strains,
                                   at.empty() ? std::string() : at + ", ", seed, fmt::join(material_overrides, " ")));
    }
    run.max_strain = std::min(2.0 * run.max_strain, kMaxStrain);
    run.samples = std::min(2 * run.samples, kMaxSamples);
  }
}

// An shpb test of the model's material at each of the test's nominal rates (no static reference, no
// run without the rate law: the loop compares strengths): {"dynamic": [{nominal_rate_s,
// strain_rate_at_failure_s, strength_mpa}, ...]}.
nlohmann::json shpb_values(const sim::MaterialTestSpec& spec, const fs::path& test, std::uint64_t seed, const std::vector<std::string>& material_overrides, int threads,
                           const std::function<bool(double)>& progress, sim::PackCache& packs) {
  nlohmann::json rows = nlohmann::json::array();
  for (const double rate : spec.strain_rates_s) {
    const nlohmann::json m = checked_curve_values(spec, sim::shpb_platen_speed_m_s(spec, rate), test, seed, material_overrides, threads, progress, packs,
                                                  fmt::format("at {:g} /s", rate));
    // The bar-end (platen) strain rate over the rise to the peak, as the SHPB's own from its bar signals;
    // the nominal v / L where too few rows precede the peak to fit one (a peak within two samples).
    const nlohmann::json& fr = m["strain_rate_at_failure_s"];
    const double at_failure = fr.is_number() && std::isfinite(fr.get<double>()) && fr.get<double>() > 0.0 ? fr.get<double>() : rate;
    rows.push_back({{"nominal_rate_s", rate}, {"strain_rate_at_failure_s", at_failure}, {"strength_mpa", 1e-6 * m["peak_stress_pa"].get<double>()}});
  }
  return {{"dynamic", rows}};
}

// A quasi-static test's macro values: {"ucs_mpa", "young_gpa", "poisson_ratio"} or {"tensile_mpa"}.
nlohmann::json static_values(const sim::MaterialTestSpec& spec, const fs::path& test, std::uint64_t seed, const std::vector<std::string>& material_overrides, int threads,
                             const std::function<bool(double)>& progress, sim::PackCache& packs) {
  const nlohmann::json m = checked_curve_values(spec, spec.platen_speed_m_s, test, seed, material_overrides, threads, progress, packs, "");
  if (spec.kind != sim::MaterialTestKind::Ucs) return {{"tensile_mpa", 1e-6 * m["tensile_strength_pa"].get<double>()}};
  if (m["young_modulus_pa"].is_null())
    throw std::runtime_error(fmt::format("loop: material test {} (seed {}): no modulus ({})", test.string(), seed, m.value("note", "")));
  return {{"ucs_mpa", 1e-6 * m["ucs_pa"].get<double>()}, {"young_gpa", 1e-9 * m["young_modulus_pa"].get<double>()}, {"poisson_ratio", m["poisson_ratio"].get<double>()}};
}

// The macro values of one test of the model's material: {"ucs_mpa", "young_gpa", "poisson_ratio"},
// {"tensile_mpa"} or shpb's {"dynamic": [...]}; read from the cache when this test, material and seed were run before.
nlohmann::json material_values(bool dynamic, const fs::path& test, const fs::path& model, const std::vector<std::string>& material_overrides, std::uint64_t seed,
                               const fs::path& cache_dir, int threads, const std::function<bool(double)>& progress, sim::PackCache& packs) {
  std::vector<std::string> test_overrides{"material_from=" + fs::absolute(model).string()};
  if (!dynamic) test_overrides.push_back("loading.quasi_static_check=false");  // shpb has no half-speed check
  const sim::MaterialTestSpec spec = sim::load_material_test(test, test_overrides, material_overrides, seed);
  // What the result depends on: the test file, its platen mesh (by path and content), the resolved
  // material, the seed and the overrides; kMaterialCacheVersion changes with the macro-value rules.
  std::string what = fmt::format("# {}\n", kMaterialCacheVersion) + detail::file_text(test) + "\n# platen " + spec.platen_file.string() + "\n" +
                     detail::file_text(spec.platen_file) + "\n# material\n" + spec.material.resolved_yaml + fmt::format("\n# seed {}\n", seed);
  for (const auto& o : material_overrides) what += o + "\n";
  const fs::path cached = cache_dir / ("material_" + sim::scenario_key(what) + ".json");
  if (fs::exists(cached)) return nlohmann::json::parse(detail::file_text(cached));
  const nlohmann::json v = spec.kind == sim::MaterialTestKind::Shpb ? shpb_values(spec, test, seed, material_overrides, threads, progress, packs)
                                                                    : static_values(spec, test, seed, material_overrides, threads, progress, packs);
  fs::create_directories(cache_dir);
  write_file_atomic(cached, v.dump(1) + "\n");
  return v;
}

}  // namespace

void Loop::simulate_material(const std::vector<RunConfig>& configs, const std::string& stage, const std::vector<int>& conds) {
  const int n_all = static_cast<int>(data_.conditions.size() + design_.size());
  struct Todo {
    const RunConfig* config;
    int k, r;
  };
  std::vector<Todo> todo;
  for (const RunConfig& rc : configs) {
    const std::string& key = rc.key;
    auto& recs = records_[key];
    if (recs.empty()) recs.resize(n_all);
    auto& shots = material_[key];
    if (shots.empty()) shots.resize(n_all);
    for (int k : conds)
      if (shots[k].empty())
        for (int r = 0; r < repeats_of(rc); ++r) todo.push_back({&rc, k, r});
  }
  int done = 0;
  const std::string what = stage + " (material tests)";
  const int total = static_cast<int>(todo.size());
  for (const auto& [rc, k, r] : todo) {
    const std::string& key = rc->key;
    const MeasuredCondition& c = condition(k);
    std::vector<std::string> o = rc->reference ? reference_ : resolution_;
    for (const auto& x : rc->overrides) o.push_back(x);
    auto last = std::chrono::steady_clock::now();
    auto progress = [&](double) {  // during a test: at most once a second (false: stop)
      const auto now = std::chrono::steady_clock::now();
      if (!opt_.progress || now - last < std::chrono::seconds(1)) return true;
      last = now;
      return opt_.progress(what, done, total);
    };
    Shot s;
    const std::uint64_t seed = mode_.seed_base + r;
    if (!c.ucs_test.empty()) {
      const nlohmann::json v = material_values(false, c.ucs_test, model_, o, seed, cache_, opt_.threads, progress, packs_);
      s.ucs_mpa = v["ucs_mpa"], s.young_gpa = v["young_gpa"], s.poisson_ratio = v["poisson_ratio"];
    }
    if (!c.brazilian_test.empty()) s.tensile_mpa = material_values(false, c.brazilian_test, model_, o, seed, cache_, opt_.threads, progress, packs_)["tensile_mpa"];
    if (!c.shpb_test.empty()) {
      const nlohmann::json v = material_values(true, c.shpb_test, model_, o, seed, cache_, opt_.threads, progress, packs_);  // kept: the rows are read from it
      for (const auto& row : v["dynamic"]) {
        s.dynamic_rate_s.push_back(row["strain_rate_at_failure_s"].get<double>());
        s.dynamic_mpa.push_back(row["strength_mpa"].get<double>());
      }
    }
    if (s.tensile_mpa > 0.0) s.strength_ratio = s.ucs_mpa / s.tensile_mpa;
    auto& shots = material_[key][k];
    if (shots.empty()) shots.resize(repeats_of(*rc));
    shots[r] = s;
    ++done;
    if (opt_.progress && !opt_.progress(what, done, total))
      throw std::runtime_error("loop: interrupted during the material tests (the completed ones are in the cache, " + cache_.string() + "; run the loop again to go on)");
  }
  runs_done_ += total;
}

// The SHPB strengths' rates against the model's: each material condition's base-model rates at failure
// (the range every seed covers) and the measured tests outside it, whose strengths the model gives by
// extrapolation in log rate along its log-linear trend (detail::dynamic_strength_at). The measured file is
// checked against the test's nominal rates; a rising pulse fails the specimen below them (at 60 us,
// 400 /s fails near 240 /s), which only the runs show.
nlohmann::json Loop::rate_coverage() const {
  nlohmann::json out = {{"conditions", nlohmann::json::array()}, {"extrapolated", nlohmann::json::array()}};
  const detail::PostParams post = detail::candidate_post(st_, "", 0.0);
  for (int k : all_) {
    const MeasuredCondition& c = data_.conditions[k];
    if (c.dynamic_strength.empty()) continue;
    double lo = 0.0, hi = std::numeric_limits<double>::infinity();
    for (const Shot& s : shots("base", k, post)) {
      if (s.dynamic_rate_s.empty()) continue;
      lo = std::max(lo, *std::min_element(s.dynamic_rate_s.begin(), s.dynamic_rate_s.end()));
      hi = std::min(hi, *std::max_element(s.dynamic_rate_s.begin(), s.dynamic_rate_s.end()));
    }
    if (!std::isfinite(hi)) continue;
    out["conditions"].push_back({{"condition", c.name}, {"model_rates_at_failure_s", {lo, hi}}});
    for (const auto& d : c.dynamic_strength)
      if (d.strain_rate_s < lo || d.strain_rate_s > hi)
        out["extrapolated"].push_back({{"condition", c.name}, {"test", d.test}, {"strain_rate_s", d.strain_rate_s}, {"model_rates_at_failure_s", {lo, hi}},
                                       {"decades_beyond", std::abs(std::log10(d.strain_rate_s / (d.strain_rate_s < lo ? lo : hi)))}});
  }
  return out;
}

}  // namespace crushlab::loop
