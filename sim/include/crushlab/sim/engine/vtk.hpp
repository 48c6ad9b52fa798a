#pragma once
// ParaView output: VTK XML PolyData (ASCII) of the spheres (points with radius, velocity, fragment,
// part, type, material) and of the bonds (lines with class, broken flag, break mode), and a .pvd
// collection with both as parts of each time step.
#include <filesystem>
#include <string>
#include <vector>

#include "crushlab/sim/scenario/scenario.hpp"
#include "crushlab/sim/engine/simulation.hpp"

namespace crushlab::sim {

class VtkSeries {
 public:
  explicit VtkSeries(std::filesystem::path run_dir) : dir_(std::move(run_dir)) {}
  // Writes vtk/spheres_NNNN.vtp and vtk/bonds_NNNN.vtp for the current state, and rewrites run.pvd.
  void write(const Scenario& s, const Simulation& sim);
  size_t frames() const { return times_.size(); }

 private:
  std::filesystem::path dir_;
  std::vector<double> times_;
};

}  // namespace crushlab::sim
