// Benchmarks of the DEM core. Speed is measured here, never asserted in tests.
//   ./build/crushlab_bench                       all
//   ./build/crushlab_bench --benchmark_filter=Impact
// Counter particle_steps_per_s = N x steps / wall time of the time loop (the peers' definition).
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <filesystem>
#include <fmt/format.h>
#include <string>

#include "crushlab/sim.hpp"

using namespace crushlab::sim;

namespace {
std::string asset(const std::string& rel) { return std::string(CRUSHLAB_ASSETS_DIR) + "/" + rel; }
}  // namespace

// The peers' throughput case: 1,500 unbonded limestone spheres (r 0.5-0.6 mm, 15 mm ball) at 40 m/s
// onto the steel plate, dt = 1e-7 s, 5,000 steps (LIGGGHTS 3.8: 9.5 M particle-steps/s on 1 core).
static void BM_UnbondedBallImpact(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const Scenario s = load_scenario(asset("scenarios/default.yaml"));
  const double dt = choose_time_step(s).step_s;
  const long steps = 5000;
  for (auto _ : state) {
    state.PauseTiming();
    Simulation sim(s, dt, threads);
    state.ResumeTiming();
    sim.run_steps(steps);
    benchmark::DoNotOptimize(sim.state().x.data());
  }
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(s.spheres.size()) * steps * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["threads"] = threads;
}
BENCHMARK(BM_UnbondedBallImpact)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// Pair-list construction alone (linked cells + skin) for the same ball.
static void BM_BuildPairs(benchmark::State& state) {
  const Scenario s = load_scenario(asset("scenarios/default.yaml"));
  std::vector<double> x, y, z, r;
  for (const auto& sp : s.spheres) {
    x.push_back(sp.position_m.x()); y.push_back(sp.position_m.y()); z.push_back(sp.position_m.z()); r.push_back(sp.radius_m);
  }
  PairTopology t;
  for (auto _ : state) build_pairs(x.data(), y.data(), z.data(), r.data(), static_cast<int>(x.size()), 2e-4, 1, t);
  state.counters["pairs"] = static_cast<double>(t.size());
}
BENCHMARK(BM_BuildPairs)->Unit(benchmark::kMicrosecond);

// The default cohesive impact (assets/scenarios/impact.yaml: 15 mm, ~1,500 bonded sub-spheres,
// 40 m/s) from t = 0 to settled fragmentation, outputs included; the packing is timed apart.
static void BM_CohesiveImpactToSettled(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const Scenario s = load_scenario(asset("scenarios/impact.yaml"));
  double steps = 0.0, wall = 0.0;
  for (auto _ : state) {
    RunOptions ro;
    ro.out_dir = std::filesystem::temp_directory_path() / "crushlab_bench_impact";
    ro.threads = threads;
    ro.light = true;
    const RunResult r = run_scenario(s, ro);
    steps += r.summary["time"]["steps"].get<double>();
    wall += r.summary["performance"]["wall_s"].get<double>();
  }
  state.counters["particle_steps_per_s"] = static_cast<double>(s.spheres.size()) * steps / wall;
  state.counters["steps"] = steps / static_cast<double>(state.iterations());
  state.counters["threads"] = threads;
}
BENCHMARK(BM_CohesiveImpactToSettled)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// Building (packing + bonding) a cohesive particle of D mm at the default resolution.
static void BM_BuildCohesiveParticle(benchmark::State& state) {
  const std::string d = fmt::format("cohesive_particle.diameter_m={}", static_cast<double>(state.range(0)) * 1e-3);
  for (auto _ : state) {
    const Scenario s = load_scenario(asset("scenarios/impact.yaml"), {d});
    benchmark::DoNotOptimize(s.spheres.data());
    state.counters["sub_spheres"] = s.particle.sphere_count;
    state.counters["solid_fraction"] = s.particle.solid_fraction;
  }
}
BENCHMARK(BM_BuildCohesiveParticle)->Arg(10)->Arg(15)->Arg(22)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);  // as the crushlab executable does (cli/main.cpp)
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

// The UCS test of the default material (assets/material_tests/ucs.yaml: a 10 x 20 mm cylinder of
// about 1,300 bonded sub-spheres to 70 % past its peak), one pass without the half-speed check.
static void BM_MaterialTestUcs(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const MaterialTestSpec t = load_material_test(asset("material_tests/ucs.yaml"));
  double peak = 0.0;
  for (auto _ : state) {
    const MaterialCurve c = load_specimen(t, t.platen_speed_m_s, threads);
    peak = material_macro_values(t, c)["peak_stress_pa"].get<double>();
    benchmark::DoNotOptimize(peak);
  }
  state.counters["ucs_mpa"] = peak * 1e-6;
}
BENCHMARK(BM_MaterialTestUcs)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
