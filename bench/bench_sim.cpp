// Benchmarks of the DEM core. Counter particle_steps_per_s = N x steps / wall time of the time loop
// (the peers' definition). --smoke: each once, at its first argument set and its smallest size.
#include <fmt/format.h>

#include <string>

#include "bench_common.hpp"
#include "crushlab/sim.hpp"

using namespace crushlab::sim;

namespace crushlab::bench {

namespace {

std::string asset(const std::string& rel) { return std::string(CRUSHLAB_ASSETS_DIR) + "/" + rel; }

// The peers' throughput case: 1,500 unbonded limestone spheres (r 0.5-0.6 mm, 15 mm ball) at 40 m/s
// onto the steel plate, dt = 1e-7 s, 5,000 steps (LIGGGHTS 3.8: 9.5 M particle-steps/s on 1 core).
// Argument: threads. Smoke: 50 steps.
void unbonded_ball_impact(benchmark::State& state, const Context& ctx) {
  const int threads = static_cast<int>(state.range(0));
  const long steps = ctx.smoke ? 50 : 5000;
  const Scenario s = load_scenario(asset("scenarios/default.yaml"));
  const double dt = choose_time_step(s).step_s;
  for (auto _ : state) {
    state.PauseTiming();
    Simulation sim(s, dt, threads);
    state.ResumeTiming();
    sim.run_steps(steps);
    benchmark::DoNotOptimize(sim.state().x.data());
  }
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(s.spheres.size()) * static_cast<double>(steps) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["threads"] = threads;
}

// Pair-list construction alone (linked cells + skin) for the same ball.
void build_pairs_of_ball(benchmark::State& state, const Context&) {
  const Scenario s = load_scenario(asset("scenarios/default.yaml"));
  std::vector<double> x, y, z, r;
  for (const auto& sp : s.spheres) {
    x.push_back(sp.position_m.x()); y.push_back(sp.position_m.y()); z.push_back(sp.position_m.z()); r.push_back(sp.radius_m);
  }
  PairTopology t;
  for (auto _ : state) build_pairs(x.data(), y.data(), z.data(), r.data(), static_cast<int>(x.size()), 2e-4, 1, t);
  state.counters["pairs"] = static_cast<double>(t.size());
}

// The default cohesive impact (assets/scenarios/impact.yaml: 15 mm, ~1,500 bonded sub-spheres,
// 40 m/s) from t = 0 to settled fragmentation, outputs included; the packing is timed apart.
// Arguments: threads, kernels (1: the laws' vector loops, as runs use them; 0: their scalar loops,
// the same bits: the vector loops' speed-up in one run). Each run writes to a new folder. Smoke: the
// first 20 us.
void cohesive_impact_to_settled(benchmark::State& state, const Context& ctx) {
  const int threads = static_cast<int>(state.range(0));
  ContactLawRegistry contact = builtin_contact_laws();
  BondLawRegistry bond = builtin_bond_laws();
  if (state.range(1) == 0) {
    contact.use_scalar_kernels();
    bond.use_scalar_kernels();
  }
  LawRegistries laws;
  laws.contact = &contact;
  laws.bond = &bond;
  const Scenario s = load_scenario(asset("scenarios/impact.yaml"), ctx.smoke ? std::vector<std::string>{"time.duration_s=2e-5"}
                                                                             : std::vector<std::string>{},
                                   std::nullopt, true, laws);
  double steps = 0.0, wall = 0.0;
  for (auto _ : state) {
    RunOptions ro;
    ro.out_dir = ctx.scratch->fresh("impact");
    ro.threads = threads;
    ro.light = true;
    const RunResult r = run_scenario(s, ro);
    steps += r.summary["time"]["steps"].get<double>();
    wall += r.summary["performance"]["wall_s"].get<double>();
  }
  state.counters["particle_steps_per_s"] = static_cast<double>(s.spheres.size()) * steps / wall;
  state.counters["steps"] = steps / static_cast<double>(state.iterations());
  state.counters["threads"] = threads;
  state.counters["vector_kernels"] = static_cast<double>(state.range(1));
}

// Building (packing + bonding) a cohesive particle of D mm at the default resolution.
void build_cohesive_particle(benchmark::State& state, const Context&) {
  const std::string d = fmt::format("cohesive_particle.diameter_m={}", static_cast<double>(state.range(0)) * 1e-3);
  for (auto _ : state) {
    const Scenario s = load_scenario(asset("scenarios/impact.yaml"), {d});
    benchmark::DoNotOptimize(s.spheres.data());
    state.counters["sub_spheres"] = s.particle.sphere_count;
    state.counters["solid_fraction"] = s.particle.solid_fraction;
  }
}

// The UCS test of the default material (assets/material_tests/ucs.yaml: a 10 x 20 mm cylinder of
// about 1,300 bonded sub-spheres to 70 % past its peak), one pass without the half-speed check.
// Argument: threads. Smoke: a 5 x 10 mm specimen to 0.5 % strain.
void material_test_ucs(benchmark::State& state, const Context& ctx) {
  const int threads = static_cast<int>(state.range(0));
  const std::vector<std::string> smaller{"specimen.diameter_m=0.005", "specimen.length_m=0.01", "loading.max_strain=0.005"};
  const MaterialTestSpec t = load_material_test(asset("material_tests/ucs.yaml"), ctx.smoke ? smaller : std::vector<std::string>{});
  double peak = 0.0;
  for (auto _ : state) {
    const MaterialCurve c = load_specimen(t, t.platen_speed_m_s, threads);
    peak = material_macro_values(t, c)["peak_stress_pa"].get<double>();
    benchmark::DoNotOptimize(peak);
  }
  state.counters["ucs_mpa"] = peak * 1e-6;
}

}  // namespace

void register_sim(const Context& ctx) {
  add(ctx, "BM_UnbondedBallImpact", unbonded_ball_impact, {{1}, {2}}, {.min_time_s = 2.0})->Unit(benchmark::kMillisecond)->UseRealTime();
  add(ctx, "BM_BuildPairs", build_pairs_of_ball, {})->Unit(benchmark::kMicrosecond);
  add(ctx, "BM_CohesiveImpactToSettled", cohesive_impact_to_settled, {{1, 1}, {2, 1}, {1, 0}, {2, 0}}, {.min_time_s = 3.0})->Unit(benchmark::kMillisecond)->UseRealTime();
  add(ctx, "BM_BuildCohesiveParticle", build_cohesive_particle, {{10}, {15}, {22}})->Unit(benchmark::kMillisecond)->UseRealTime();
  add(ctx, "BM_MaterialTestUcs", material_test_ucs, {{1}, {2}}, {.iterations = 1})->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace crushlab::bench
