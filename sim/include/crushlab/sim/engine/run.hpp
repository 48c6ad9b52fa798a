#pragma once
// Runs a scenario to its end and writes the run directory:
//   scenario.yaml   the resolved scenario (overrides applied, seed filled in)
//   summary.json    final state, energies, time step, probes' summaries, performance (schema 1)
//   energy.csv      energies over time
//   probe_NAME.csv  contact history of each probe
//   final_state.csv one row per sphere
//   run.status      "running" while the run goes on, then "complete" or "interrupted"
#include <filesystem>
#include <functional>

#include <nlohmann/json.hpp>

#include "crushlab/sim/scenario/scenario.hpp"
#include "crushlab/sim/engine/simulation.hpp"
#include "crushlab/sim/engine/timestep.hpp"

namespace crushlab::sim {

struct RunProgress {
  double fraction;  // 0..1
  double time_s;
  long steps;
};

struct RunOptions {
  std::filesystem::path out_dir;
  // The output directory must be new or empty; true: an earlier crushlab output there is removed first
  // (core/run_dir.hpp). Internal callers that own the directory (campaign jobs, the loop) set it.
  bool replace_outputs = false;
  int threads = 1;
  bool light = false;  // campaigns: skip final_state.csv and energy.csv
  bool end_state = false;  // final_state.csv even when light (a run whose tray photo is rendered: render reads its end)
  bool breakage_record = false;  // summary.json keeps the fragments' sizes and masses and the loaded sub-spheres (comminution.hpp)
  // Called at least 200 times over the run and every 2,000 steps; return false to stop (the run is
  // then marked interrupted, and its partial results are written).
  std::function<bool(const RunProgress&)> progress;
};

struct RunResult {
  nlohmann::json summary;
  bool complete = true;
};

RunResult run_scenario(const Scenario& s, const RunOptions& opt);

// The summary.json body for a simulation (used by run_scenario and tests).
nlohmann::json make_summary(const Scenario& s, const Simulation& sim, const TimeStepReport& ts, const Energies& e0,
                            bool with_bodies = true);

}  // namespace crushlab::sim
