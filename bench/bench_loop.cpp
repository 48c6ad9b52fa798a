// The model-measurement loop's wall time (`crushlab loop --quick`), each iteration from an empty run
// cache, and how it grows with the number of measured conditions and of candidate effects. The
// measured data are made once by synth-lab (quick, a hidden velocity bias) in the build tree.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "crushlab/loop.hpp"

namespace fs = std::filesystem;
namespace {

const std::string kAssets = CRUSHLAB_ASSETS_DIR;
const fs::path kWork = fs::temp_directory_path() / "crushlab_bench_loop";

const fs::path& measured() {
  static const fs::path m = [] {
    fs::create_directories(kWork);
    const fs::path f = kWork / "measured.yaml";
    if (!fs::exists(f)) {
      crushlab::loop::SynthOptions so;
      so.effect = "velocity_bias";
      so.seed = 7;
      so.quick = true;
      so.out_file = f;
      so.model = kAssets + "/scenarios/impact.yaml";
      so.settings = kAssets + "/loop/loop.yaml";
      so.flight_camera = kAssets + "/cameras/highspeed.yaml";
      so.tray_camera = kAssets + "/cameras/tray.yaml";
      so.sizing_file = kAssets + "/imaging/sizing.yaml";
      so.threads = 2;
      crushlab::loop::synth_lab(so);
    }
    return f;
  }();
  return m;
}

// The first n conditions of the measured file.
fs::path first_conditions(int n) {
  std::ifstream in(measured());
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  size_t pos = text.find("  - name:");
  for (int k = 0; k < n && pos != std::string::npos; ++k) pos = text.find("  - name:", pos + 1);
  const fs::path f = kWork / fmt::format("measured_{}.yaml", n);
  std::ofstream(f) << text.substr(0, pos);
  return f;
}

// The settings with only the first n candidates (the simulated ones first).
fs::path first_candidates(int n) {
  std::ifstream in(kAssets + "/loop/loop.yaml");
  std::string line, out;
  bool in_candidates = false;
  int kept = 0;
  while (std::getline(in, line)) {
    if (line.rfind("candidates:", 0) == 0) in_candidates = true;
    else if (in_candidates && line.rfind("  ", 0) == 0 && ++kept > n) continue;
    out += line + "\n";
  }
  const fs::path f = kWork / fmt::format("loop_{}.yaml", n);
  std::ofstream(f) << out;
  return f;
}

void run_loop(benchmark::State& state, const fs::path& m, const fs::path& settings) {
  for (auto _ : state) {
    const fs::path out = kWork / "out";
    fs::remove_all(out);
    crushlab::loop::LoopOptions lo;
    lo.measured = {m};
    lo.out_dir = out;
    lo.model = kAssets + "/scenarios/impact.yaml";
    lo.settings = settings;
    lo.quick = true;
    lo.threads = 2;
    const auto r = crushlab::loop::run_loop(lo);
    state.counters["runs"] = r["runs"]["simulated_or_cached"].get<int>();
  }
}

void BM_LoopQuick_Conditions(benchmark::State& state) {
  const fs::path m = first_conditions(static_cast<int>(state.range(0)));
  run_loop(state, m, kAssets + "/loop/loop.yaml");
}
BENCHMARK(BM_LoopQuick_Conditions)->Arg(1)->Arg(2)->Arg(4)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_LoopQuick_Candidates(benchmark::State& state) {
  run_loop(state, measured(), first_candidates(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_LoopQuick_Candidates)->Arg(1)->Arg(2)->Arg(6)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
