#pragma once
#include <string>
#include <vector>

#include "crushlab/sim.hpp"

namespace crushlab::test {

inline std::string asset(const std::string& rel) { return std::string(CRUSHLAB_ASSETS_DIR) + "/" + rel; }

// Runs a scenario to its duration in-process and returns the simulation.
struct Finished {
  sim::Scenario scenario;
  sim::TimeStepReport ts;
  std::unique_ptr<sim::Simulation> sim;
};

inline Finished run_scenario_file(const std::string& rel, const std::vector<std::string>& overrides = {},
                                  int threads = 1) {
  Finished f;
  f.scenario = sim::load_scenario(asset(rel), overrides);
  f.ts = sim::choose_time_step(f.scenario);
  f.sim = std::make_unique<sim::Simulation>(f.scenario, f.ts.step_s, threads);
  const long steps = static_cast<long>(std::ceil(f.scenario.time.duration_s / f.ts.step_s - 1e-9));
  f.sim->run_steps(steps);
  return f;
}

}  // namespace crushlab::test
