// The model-measurement loop's wall time (`crushlab loop --quick`), each iteration from an empty run
// cache (the smoke run: one shared cache, so its second case runs from the first's runs), and how it grows with the number of measured conditions and of candidate effects. The
// measured data are made once per process by synth-lab (quick, a hidden velocity bias) in the
// bench's scratch folder; the smoke run reads the identification cases' velocity-bias data set
// instead (tests/loop/identify_fixtures: synth-lab at seed 1, where the benchmark uses seed 7).
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "bench_common.hpp"
#include "crushlab/loop.hpp"

namespace fs = std::filesystem;
namespace crushlab::bench {

namespace {

const std::string kAssets = CRUSHLAB_ASSETS_DIR;

const fs::path& work(const Context& ctx) {
  static const fs::path w = [&] {
    const fs::path d = ctx.scratch->fresh("loop");
    fs::create_directories(d);
    return d;
  }();
  return w;
}

const fs::path& measured(const Context& ctx) {
  static const fs::path m = [&] {
    const fs::path f = work(ctx) / "measured.yaml";
    if (ctx.smoke) {  // the smoke run checks the loop runs, not synth-lab: a committed data set of the same kind
      fs::copy_file(fs::path(CRUSHLAB_IDENTIFY_FIXTURES) / "identify_velocity_bias" / "measured.yaml", f);
    } else {
      crushlab::loop::SynthOptions so;
      so.effect = "velocity_bias";
      so.seed = 7;
      so.quick = true;
      so.out_file = f;
      so.model = kAssets + "/scenarios/impact.yaml";
      so.settings = kAssets + "/loop/loop.yaml";
      so.flight_camera = kAssets + "/cameras/highspeed.yaml";
      so.tray_camera = kAssets + "/cameras/tray.yaml";
      so.sizing_file = kAssets + "/imaging/lab_chain.yaml";
      so.threads = 2;
      crushlab::loop::synth_lab(so);
    }
    return f;
  }();
  return m;
}

// The first n conditions of the measured file.
fs::path first_conditions(const Context& ctx, int n) {
  std::ifstream in(measured(ctx));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  size_t pos = text.find("  - name:");
  for (int k = 0; k < n && pos != std::string::npos; ++k) pos = text.find("  - name:", pos + 1);
  const fs::path f = work(ctx) / fmt::format("measured_{}.yaml", n);
  std::ofstream(f) << text.substr(0, pos);
  return f;
}

// The settings with only the first n candidates (the simulated ones first).
fs::path first_candidates(const Context& ctx, int n) {
  std::ifstream in(kAssets + "/loop/loop.yaml");
  std::string line, out;
  bool in_candidates = false;
  int kept = 0;
  while (std::getline(in, line)) {
    if (line.rfind("candidates:", 0) == 0) in_candidates = true;
    else if (in_candidates && line.rfind("  ", 0) == 0 && ++kept > n) continue;
    out += line + "\n";
  }
  const fs::path f = work(ctx) / fmt::format("loop_{}.yaml", n);
  std::ofstream(f) << out;
  return f;
}

void run_loop(benchmark::State& state, const Context& ctx, const fs::path& m, const fs::path& settings) {
  for (auto _ : state) {
    const fs::path out = ctx.scratch->fresh("loop_out");
    crushlab::loop::LoopOptions lo;
    lo.measured = {m};
    lo.out_dir = out;
    lo.model = kAssets + "/scenarios/impact.yaml";
    lo.settings = settings;
    lo.quick = true;
    lo.threads = 2;
    if (ctx.smoke) lo.cache_dir = work(ctx) / "smoke_cache";  // smoke: the second case reads the first's runs (the cached path)
    const auto r = crushlab::loop::run_loop(lo);
    state.counters["runs"] = r["runs"]["simulated_or_cached"].get<int>();
  }
}

void loop_quick_conditions(benchmark::State& state, const Context& ctx) {
  const fs::path m = first_conditions(ctx, static_cast<int>(state.range(0)));
  run_loop(state, ctx, m, ctx.smoke ? first_candidates(ctx, 1) : fs::path(kAssets + "/loop/loop.yaml"));  // smoke: one candidate
}

void loop_quick_candidates(benchmark::State& state, const Context& ctx) {
  const fs::path m = ctx.smoke ? first_conditions(ctx, 1) : measured(ctx);  // smoke: its smallest size, one condition
  run_loop(state, ctx, m, first_candidates(ctx, static_cast<int>(state.range(0))));
}

}  // namespace

void register_loop(const Context& ctx) {
  add(ctx, "BM_LoopQuick_Conditions", loop_quick_conditions, {{1}, {2}, {4}}, {.iterations = 1})->Unit(benchmark::kSecond)->UseRealTime();
  add(ctx, "BM_LoopQuick_Candidates", loop_quick_candidates, {{1}, {2}, {6}}, {.iterations = 1})->Unit(benchmark::kSecond)->UseRealTime();
}

}  // namespace crushlab::bench
