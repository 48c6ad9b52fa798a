// The loop on data with undeclared effects (`synth-lab --quick`: 5 conditions x 4 shots, finer than the
// loop's model, other seeds, measured through render and imaging). With nothing hidden it must answer
// `none` and no candidate may count; with effects from the library it must name every one, at least
// halve the error and fit each parameter where it is (the interval, widened by the known bias, holds the
// hidden value); with an effect outside the library it must answer `unexplained`, not a wrong name.
//
// Known bias: the lab's chain and resolution differ from the loop's model, so on data with nothing
// hidden each candidate fits a small value of its own (the null fit, e.g. the imaging's velocity
// error). A hidden effect composes with it: velocity_bias and fines_lost multiply (1 + b)(1 + b0) and
// (1 - f)(1 - f0); size and comminution exponents add. The tests assert the composed value lies within
// 3 sigma of the fit, sigma the two chi2 + 1 half-widths in quadrature.
//
// The lab's data sets are committed fixtures (tests/loop/identify_fixtures: each measured file and its
// truth), so the test command does not render and size synth-lab's 20 shots per set each time; so are
// the loop's model runs, a sample of them simulated again and compared (check_model_runs below).
// CRUSHLAB_REGENERATE_FIXTURES=1 makes the data sets again through
// the whole chain (`bash scripts/regenerate_fixtures.sh`; needed when the simulation at the lab's
// resolution, the renderer or the sizing changes). The data sets share the model's runs (`loop
// --cache`) and, when regenerated, the lab's shots (the measurement effects act after the shots, and
// every data set at seed 1 draws the same shots: `synth-lab --cache`); the first test (`none`) seeds the
// model's cache from the committed runs, or builds the caches afresh when regenerating, as a ctest
// fixture (tests/CMakeLists.txt).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "crushlab/core.hpp"
#include "crushlab/loop.hpp"

using namespace crushlab;
namespace fs = std::filesystem;

namespace {

const std::string kAssets = CRUSHLAB_ASSETS_DIR;
const fs::path kWork = CRUSHLAB_TEST_WORK_DIR;
const fs::path kFixtures = CRUSHLAB_IDENTIFY_FIXTURES;

int threads() {
  const char* t = std::getenv("CRUSHLAB_TEST_THREADS");
  return t ? std::max(1, std::atoi(t)) : 2;
}

std::string dir_name(std::string spec) {
  for (char& c : spec)
    if (c == '+' || c == '=' || c == '.') c = '_';
  return "identify_" + spec;
}

// The loop's settings with every candidate fitted (fit_leading = their number): the null data's fit of
// each is the known bias the hidden-effect cases compose with, whichever leads on the null residual.
fs::path fit_every_candidate(const fs::path& dir) {
  std::ifstream in(kAssets + "/loop/loop.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()), out;
  std::istringstream lines(text);
  bool in_candidates = false;
  int candidates = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("candidates:", 0) == 0) in_candidates = true;
    else if (in_candidates && line.rfind("  ", 0) == 0 && line.find(':') != std::string::npos && line[2] != ' ' && line[2] != '#') ++candidates;
    else if (in_candidates && !line.empty() && line[0] != ' ' && line[0] != '#') in_candidates = false;
  }
  std::istringstream again(text);
  for (std::string line; std::getline(again, line);) {
    const size_t at = line.find("fit_leading:");
    if (at != std::string::npos) line = line.substr(0, at) + "fit_leading: " + std::to_string(candidates);
    out += line + "\n";
  }
  const fs::path f = dir / "loop_fit_every_candidate.yaml";
  std::ofstream(f) << out;
  return f;
}

// CRUSHLAB_REGENERATE_FIXTURES=1: the lab's data sets and the model's runs made afresh; =model_runs: the
// model's runs only (after a change of the loop's settings or of the simulation at the model's resolution
// that leaves the lab's data as they are).
std::string regenerate_mode() {
  const char* r = std::getenv("CRUSHLAB_REGENERATE_FIXTURES");
  return r == nullptr ? "" : std::string(r);
}
bool regenerating() { return regenerate_mode() == "1"; }
bool regenerating_model_runs() { return regenerating() || regenerate_mode() == "model_runs"; }

// The model's runs the cases share (`loop --cache`, keyed by the resolved scenario) are committed as well
// (identify_fixtures/model_runs), so the test command does not simulate ~500 quick impacts each time. The
// guard against a stale fixture (the simulation changed, the keys did not): a fixed sample, every run
// whose key ends in 0 (1 in 16), is left out of the seeded cache, simulated again by the loop and compared
// with its committed record (every field but the run's timings: performance, particle.build_s).
const fs::path kModelRuns = kFixtures / "model_runs";
bool in_stale_sample(const fs::path& run) { return run.stem().string().back() == '0'; }

void seed_model_cache(const fs::path& cache) {
  fs::remove_all(cache);
  fs::create_directories(cache);
  if (regenerating_model_runs() || !fs::exists(kModelRuns)) return;
  for (const auto& e : fs::directory_iterator(kModelRuns))
    if (e.path().extension() == ".json" && !in_stale_sample(e.path())) fs::copy_file(e.path(), cache / e.path().filename());
}

nlohmann::json without_timing(const fs::path& run) {
  nlohmann::json j = nlohmann::json::parse(std::ifstream(run));
  j.erase("performance");
  if (j.contains("particle")) j["particle"].erase("build_s");  // the particle's build time
  return j;
}

// After a loop: every sampled committed run simulated again must equal its record; runs the committed
// fixture lacks are counted (they were simulated: the fixture wants regenerating to keep the test quick).
void check_model_runs(const fs::path& cache) {
  if (regenerating_model_runs()) return;
  int checked = 0, missing = 0;
  for (const auto& e : fs::directory_iterator(cache)) {
    if (e.path().extension() != ".json") continue;
    const fs::path committed = kModelRuns / e.path().filename();
    if (!fs::exists(committed)) {
      ++missing;
      continue;
    }
    if (!in_stale_sample(committed)) continue;
    ++checked;
    EXPECT_TRUE(without_timing(e.path()) == without_timing(committed))
        << committed.string() << ": simulated again, this run differs from its committed record: the simulation changed; make the fixtures again "
        << "(bash scripts/regenerate_fixtures.sh --model-runs, or without the option when the lab's data change too)";
  }
  std::printf("[identify] %d committed model runs simulated again, each identical to its record; %d runs not in the committed fixtures simulated%s\n",
              checked, missing, missing > 0 ? " (bash scripts/regenerate_fixtures.sh --model-runs adds them)" : "");
}

// The committed fixture's truth holds no path of the machine that made it: the model relative to the
// assets, the measured file by name, the shots (not kept) without their run folders.
nlohmann::json portable_truth(nlohmann::json truth) {
  truth["measured"] = "measured.yaml";
  truth["model"] = fs::path(truth["model"].get<std::string>()).lexically_relative(kAssets).generic_string();
  for (auto& shot : truth["shots"]) shot.erase("run");
  return truth;
}

// The lab's data set for a spec, in `dir`: the committed fixture (tests/loop/identify_fixtures), or,
// with CRUSHLAB_REGENERATE_FIXTURES=1, made afresh by synth-lab through the whole chain (simulation at
// the lab's resolution, rendering, image sizing, sieving) and written back as the fixture.
nlohmann::json lab_data(const std::string& spec, const fs::path& dir) {
  const fs::path fixture = kFixtures / dir_name(spec);
  if (!regenerating()) {
    if (!fs::exists(fixture / "measured.yaml") || !fs::exists(fixture / "measured.truth.json"))
      throw std::runtime_error(fixture.string() + ": no fixture for " + spec + "; make it with CRUSHLAB_REGENERATE_FIXTURES=1 ctest -L identify");
    fs::copy_file(fixture / "measured.yaml", dir / "measured.yaml");
    fs::copy_file(fixture / "measured.truth.json", dir / "measured.truth.json");
    return nlohmann::json::parse(std::ifstream(dir / "measured.truth.json"));
  }
  loop::SynthOptions so;
  so.effect = spec;
  so.seed = 1;
  so.quick = true;
  so.out_file = dir / "measured.yaml";
  so.model = kAssets + "/scenarios/impact.yaml";
  so.settings = kAssets + "/loop/loop.yaml";
  so.flight_camera = kAssets + "/cameras/highspeed.yaml";
  so.tray_camera = kAssets + "/cameras/tray.yaml";
  so.sizing_file = kAssets + "/imaging/lab_chain.yaml";
  so.cache_dir = kWork / "lab_cache";
  so.threads = threads();
  const nlohmann::json truth = portable_truth(loop::synth_lab(so));
  fs::create_directories(fixture);
  std::ifstream made(dir / "measured.yaml");
  write_file_atomic(fixture / "measured.yaml", std::string((std::istreambuf_iterator<char>(made)), std::istreambuf_iterator<char>()));
  write_file_atomic(fixture / "measured.truth.json", truth.dump(2) + "\n");
  std::printf("[identify] regenerated the fixture %s\n", fixture.string().c_str());
  return truth;
}

nlohmann::json synth_and_loop(const std::string& spec, nlohmann::json& truth) {
  const fs::path dir = kWork / dir_name(spec);
  fs::remove_all(dir);
  fs::create_directories(dir);
  truth = lab_data(spec, dir);
  const fs::path measured = dir / "measured.yaml", model = kAssets + "/scenarios/impact.yaml", settings = kAssets + "/loop/loop.yaml";
  loop::LoopOptions lo;
  lo.measured = {measured};
  lo.out_dir = dir / "loop";
  lo.model = model;
  lo.settings = settings;
  if (spec == "none") lo.settings = fit_every_candidate(dir);  // the known bias of every candidate
  lo.cache_dir = kWork / "loop_cache";
  lo.quick = true;
  lo.threads = threads();
  const nlohmann::json r = loop::run_loop(lo);
  check_model_runs(lo.cache_dir);
  std::printf("[identify] hidden %s -> loop says %s; error %.3f -> %.3f (held out %.3f); %d of %d numbers informative; %s\n", spec.c_str(),
              r["effect"].get<std::string>().c_str(), r["error_before"].get<double>(), r["error_after"].get<double>(), r["error_after_held_out"].get<double>(),
              r["dof"].get<int>(), r["numbers"]["measured"].get<int>(), r["reason"].get<std::string>().c_str());
  for (const auto& c : r["candidates"])
    if (c["fitted"].get<bool>())
      std::printf("[identify]   %-14s share %.2f  theta %.4g  held-out chi2 %.1f  %s\n", c["name"].get<std::string>().c_str(), c["residual_share"].get<double>(),
                  c["parameters"][c["parameter"].get<std::string>()]["value"].get<double>(), c["chi2_held_out"].get<double>(), c["note"].get<std::string>().c_str());
  for (const auto& [name, p] : r["parameters"].items())
    std::printf("[identify]   fitted %s = %.4g (%.4g .. %.4g)\n", name.c_str(), p["value"].get<double>(), p["lo"].get<double>(), p["hi"].get<double>());
  EXPECT_TRUE(fs::exists(lo.out_dir / "loop.json"));
  EXPECT_TRUE(fs::exists(lo.out_dir / "report.md"));
  std::ifstream in(measured);  // the measured file names no effect
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const auto& e : truth["effects"]) EXPECT_EQ(text.find(e["effect"].get<std::string>()), std::string::npos);
  return r;
}

// The null data's fit of a candidate (value, chi2 + 1 half-width): the known bias.
std::pair<double, double> null_fit(const std::string& name) {
  std::ifstream in(kWork / dir_name("none") / "loop" / "loop.json");
  if (!in) throw std::runtime_error("the null data's loop.json is missing: the fixture Loop_Identify.AnswersNoneWithoutAHiddenEffect runs first");
  const nlohmann::json r = nlohmann::json::parse(in);
  for (const auto& c : r["candidates"])
    if (c["name"] == name && c["fitted"].get<bool>()) {
      const auto& p = c["parameters"][c["parameter"].get<std::string>()];
      return {p["value"].get<double>(), 0.5 * (p["hi"].get<double>() - p["lo"].get<double>())};
    }
  throw std::runtime_error("the null data's loop did not fit " + name + " (the fixture fits every candidate)");
}

double composed(const std::string& effect, double hidden, double bias) {
  if (effect == "velocity_bias") return (1.0 + hidden) * (1.0 + bias) - 1.0;
  if (effect == "fines_lost") return 1.0 - (1.0 - hidden) * (1.0 - bias);
  return hidden + bias;
}

// Every hidden effect named, each fitted within 3 sigma of its hidden value composed with the known bias;
// the error at least halved (where `halve`).
void expect_identified(const nlohmann::json& r, const nlohmann::json& truth, bool halve = true) {
  // An adopted effect beyond the hidden ones must be a known bias of the lab itself: one the null
  // data's fit finds away from 0 (beyond 2 sigma: synth-lab's imaging measures velocities 0.7 % low),
  // fitted here within 3 sigma of it. Since the selection no longer stops at a fit within the noise,
  // such a real bias of the chain is found once the hidden effect is explained.
  size_t extra = 0;
  for (const auto& name : r["effects"]) {
    bool hidden = false;
    for (const auto& h : truth["effects"]) hidden = hidden || h["effect"] == name;
    if (hidden) continue;
    bool substitute = false;  // adopted in place of a hidden effect the conditions cannot tell it from
    for (const auto& a : r["alternatives"])
      for (const auto& h : truth["effects"]) substitute = substitute || (a["instead_of"] == name && a["alternative"] == h["effect"]);
    if (substitute) continue;
    ++extra;
    const auto [b0, s0] = null_fit(name);
    std::string param;
    for (const auto& c : r["candidates"])
      if (c["name"] == name) param = c["parameter"];
    ASSERT_TRUE(r["parameters"].contains(param)) << name;
    const double v = r["parameters"][param]["value"], s = 0.5 * (r["parameters"][param]["hi"].get<double>() - r["parameters"][param]["lo"].get<double>());
    std::printf("[identify]   also adopted %s = %.4g +- %.2g; the lab's known bias %.4g +- %.2g\n", name.get<std::string>().c_str(), v, s, b0, s0);
    EXPECT_GT(std::abs(b0), 2.0 * s0) << name << ": adopted, but no known bias of the lab";
    EXPECT_LE(std::abs(v - b0), 3.0 * std::hypot(s, s0)) << name;
  }
  std::printf("[identify]   %zu adopted beyond the hidden effects and their substitutes (known biases of the lab)\n", extra);
  // An alternative is listed only within the settings' margin of the adopted effect's in-sample chi2.
  const double margin = loop::load_loop_settings(kAssets + "/loop/loop.yaml").alternative_margin;
  for (const auto& a : r["alternatives"]) {
    EXPECT_EQ(a["margin"].get<double>(), margin);
    EXPECT_LE(a["chi2_in_sample"].get<double>(), a["adopted_chi2_in_sample"].get<double>() + margin) << a.dump();
  }
  for (const auto& h : truth["effects"]) {
    const std::string name = h["effect"], param = h["parameter"];
    // Named, or — where the conditions cannot tell it from another candidate — reported as the
    // alternative that fits as well (the outcome then partial), with its own fit and interval.
    const bool named = std::find(r["effects"].begin(), r["effects"].end(), name) != r["effects"].end();
    nlohmann::json p;
    if (named) {
      ASSERT_TRUE(r["parameters"].contains(param)) << param;
      p = r["parameters"][param];
      p["identifiable"] = r["parameters"][param]["identifiable"];
    } else {
      for (const auto& a : r["alternatives"])
        if (a["alternative"] == name) p = a, p["identifiable"] = true;
      ASSERT_FALSE(p.is_null()) << name << " neither named nor an alternative: " << r["effect"] << " " << r["reason"];
      EXPECT_EQ(r["effect"], "partial");
      std::printf("[identify]   %s not named but reported as fitting as well as %s\n", name.c_str(), p["instead_of"].get<std::string>().c_str());
    }
    EXPECT_TRUE(p["identifiable"].get<bool>()) << param;
    const auto [b0, s0] = null_fit(name);
    const double expect = composed(name, h["value"].get<double>(), b0), s = 0.5 * (p["hi"].get<double>() - p["lo"].get<double>());
    std::printf("[identify]   %s: fitted %.4g +- %.2g, hidden %.4g, with the known bias %.4g +- %.2g: %.4g\n", param.c_str(), p["value"].get<double>(), s,
                h["value"].get<double>(), b0, s0, expect);
    EXPECT_LE(std::abs(p["value"].get<double>() - expect), 3.0 * std::hypot(s, s0)) << param;
  }
  if (halve) {
    EXPECT_LE(r["error_after"].get<double>(), 0.5 * r["error_before"].get<double>());
  }
}

TEST(Loop_Identify, AnswersNoneWithoutAHiddenEffect) {
  // The ctest fixture: the model's run cache seeded from the committed runs less the stale-check
  // sample (made afresh when regenerating, and the lab's shots too with =1), so a changed simulation is
  // never read from an earlier build's runs.
  if (regenerating()) fs::remove_all(kWork / "lab_cache");
  seed_model_cache(kWork / "loop_cache");
  nlohmann::json truth;
  const nlohmann::json r = synth_and_loop("none", truth);
  EXPECT_EQ(r["effect"], "none");
  EXPECT_GT(r["p_before"].get<double>(), 0.01);
  EXPECT_TRUE(r["parameters"].empty());
  // Numbers zero on both sides (empty classes) are not degrees of freedom; the report says how many.
  int informative = 0;
  for (const auto& c : r["conditions"])
    for (const auto& o : c["observables"]) informative += o["informative"].get<bool>();
  EXPECT_EQ(r["dof"].get<int>(), informative);
  EXPECT_LT(r["dof"].get<int>(), r["numbers"]["measured"].get<int>());
  EXPECT_EQ(r["numbers"]["dropped"].get<int>(), r["numbers"]["measured"].get<int>() - r["dof"].get<int>());
  // No candidate lowers the held-out chi2 by more than the threshold (the model's discrepancy is not
  // absorbed by an effect).
  const double threshold = loop::load_loop_settings(kAssets + "/loop/loop.yaml").min_improvement;
  for (const auto& c : r["candidates"]) {
    if (c["fitted"].get<bool>()) {
      EXPECT_GT(c["chi2_held_out"].get<double>(), r["chi2_before"].get<double>() - threshold) << c["name"];
    }
  }
}

TEST(Loop_Identify, VelocityBiasWithItsClosedFormInterval) {
  nlohmann::json truth;
  const nlohmann::json r = synth_and_loop("velocity_bias", truth);
  EXPECT_EQ(r["effect"], "velocity_bias");
  expect_identified(r, truth);
  // chi2 is quadratic in b (only the velocities move, by v_model b): the chi2 + 1 half-width is
  // 1 / sqrt(sum v^2 / sd^2), sd^2 = sem_data^2 + sem_model^2 + (floor_rel v_measured)^2.
  // The floor as the loop used it: the settings' times the factor the null data gave (loop.json -> null).
  const double floor_rel = loop::load_loop_settings(kAssets + "/loop/loop.yaml").floor_velocity_rel * r["null"]["floor_scale"].get<double>();
  double a = 0.0;
  for (const auto& c : r["conditions"])
    for (const auto& o : c["observables"])
      if (o["observable"] == "velocity") {
        const double v = o["model_before"], sd2 = std::pow(o["measured_sem"].get<double>(), 2) + std::pow(o["model_before_sem"].get<double>(), 2) +
                                                      std::pow(floor_rel * o["measured"].get<double>(), 2);
        a += v * v / sd2;
      }
  ASSERT_GT(a, 0.0);
  const auto& p = r["parameters"]["velocity_bias"];
  EXPECT_NEAR(0.5 * (p["hi"].get<double>() - p["lo"].get<double>()), 1.0 / std::sqrt(a), 2e-3 / std::sqrt(a));
  // The parametric bootstrap (loop_bootstrap.cpp) on a quadratic chi2: the refitted b are normal with
  // sd 1 / sqrt(a), so the 95 % percentile interval's half-width is 1.96 / sqrt(a). From the settings'
  // sets (100) the sd's relative standard error is 1 / sqrt(2 x 99) = 7 %, a 2.5 % quantile's about 12 %:
  // the tolerances are 3.5 of them.
  const auto& b = p["bootstrap"];
  ASSERT_TRUE(b.is_object()) << p.dump();
  EXPECT_EQ(b["sets"].get<int>(), loop::load_loop_settings(kAssets + "/loop/loop.yaml").bootstrap_sets);
  EXPECT_NEAR(b["sd"].get<double>() * std::sqrt(a), 1.0, 0.25);
  EXPECT_NEAR(0.5 * (b["hi_95"].get<double>() - b["lo_95"].get<double>()) * std::sqrt(a), 1.96, 0.4 * 1.96);
  EXPECT_NEAR(b["width_ratio"].get<double>(), 1.0, 0.4);  // against the profile's 95 %: the same on a quadratic chi2
  EXPECT_FALSE(b.contains("note")) << b.dump();          // not called understated
  EXPECT_LT(b["lo_95"].get<double>(), p["value"].get<double>());
  EXPECT_GT(b["hi_95"].get<double>(), p["value"].get<double>());
}

class Loop_IdentifyOne : public ::testing::TestWithParam<const char*> {};

TEST_P(Loop_IdentifyOne, NamesTheHiddenEffectAndFitsIt) {
  nlohmann::json truth;
  const nlohmann::json r = synth_and_loop(GetParam(), truth);
  // A size effect alone is weak against the noise (error before ~1.3): it must be named and fitted;
  // its error after is printed, not required halved. At 0.75 (m = 4) it is at the quick lab's
  // detection limit: found on one lab draw (the old time step's), `none` on another (docs/loop.md).
  expect_identified(r, truth, std::string(GetParam()) != "size_strength=1");
}

// A size effect at theta 1.0 (Weibull m = 3), two measurement effects at once, a size effect with
// comminution, a measurement effect alone, comminution alone, an interaction range (bonds up to
// 1.25 (r_a + r_b)) and a material 2.83 times stiffer and stronger (material_scale, theta = log2 k = 1.5). Bond friction is not here: hidden at tan(phi_b) = 0.8 or 1.2 it moves the quick
// lab's numbers by less than their noise (the loop answers none, p = 0.84-0.91; docs/loop.md, "Identification").
INSTANTIATE_TEST_SUITE_P(HiddenEffects, Loop_IdentifyOne,
                         ::testing::Values("fines_lost", "comminution", "size_strength=1", "velocity_bias+fines_lost", "size_strength=1+comminution",
                                           "interaction_range=0.2", "material_scale=1.5"),
                         [](const ::testing::TestParamInfo<const char*>& p) { return dir_name(p.param).substr(9); });

TEST(Loop_Identify, AnswersUnexplainedOrPartialForAnEffectOutsideTheLibrary) {
  nlohmann::json truth;
  const nlohmann::json r = synth_and_loop("batch_strength", truth);
  // Never a clean name: unexplained, or partial with the residual left beyond the noise (a candidate
  // that removes a share of it is adopted, its remaining residuals named).
  const std::string e = r["effect"];
  EXPECT_TRUE(e == "unexplained" || e == "partial") << e << ": " << r["reason"];
  if (e == "partial") {
    bool beyond = false;
    for (const auto& why : r["partial_reasons"]) beyond = beyond || why.get<std::string>().find("beyond the noise") != std::string::npos;
    EXPECT_TRUE(beyond) << r["reason"];
  }
  EXPECT_LT(r["p_before"].get<double>(), 0.01);  // the residual is real
}

}  // namespace
