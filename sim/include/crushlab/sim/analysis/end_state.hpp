#pragma once
// A run's bodies at its end, in scenario order, as the run directory records them: final_state.csv
// (every sphere's position and velocity at full precision, %.17g, so they read back bit for bit) and
// bonds_broken.csv (the bonds that broke). What the tray photo and the fragments need of a finished
// run, without simulating it again (render/src/tray_scene.cpp).
#include <filesystem>
#include <vector>

#include "crushlab/sim/engine/simulation.hpp"
#include "crushlab/sim/scenario/scenario.hpp"

namespace crushlab::sim {

struct EndState {
  std::vector<double> x_m, y_m, z_m, vx_m_s, vy_m_s, vz_m_s;  // per scenario sphere
  std::vector<double> radius_m, mass_kg;                     // the engine's: density x 4/3 pi r^3
  std::vector<char> bond_intact;                             // per scenario bond
};

// The state of a live simulation (scenario order).
EndState end_state(const Scenario& s, const Simulation& sim);

// The state a finished run wrote (run.status "complete"; final_state.csv and bonds_broken.csv), checked
// against the scenario it was run from (run_dir/scenario.yaml): one row per sphere in order, its
// material and radius as the scenario has them, finite numbers, bond indices in range and each once.
// Any mismatch is an InputError naming the file, line and column.
EndState read_end_state(const Scenario& s, const std::filesystem::path& run_dir);

}  // namespace crushlab::sim
