#pragma once
// crushlab::sim — the DEM core. One public header for the module; its rooms:
//   contact/  contact laws between bodies (Hertz-Mindlin, rolling friction), materials, their registry
//   bond/     bond laws (parallel bond) and their registry, the bond-strength effects
//   wall/     walls (planes, triangle meshes)
//   engine/   state, pair list, integrator, time step, probes, the run and its outputs
//   particle/ the cohesive particle (packing, bonds, cracks, defects)
//   analysis/ fragments, sieve analysis, comminution
//   campaign/ conditions x repeats over threads and MPI ranks, plots, comparison with the paper
//   scenario/ the scenario file (every parameter of a run)
#include "crushlab/core.hpp"
#include "crushlab/core/sieve_series.hpp"
#include "crushlab/sim/analysis/comminution.hpp"
#include "crushlab/sim/analysis/end_state.hpp"
#include "crushlab/sim/analysis/fragments.hpp"
#include "crushlab/sim/bond/effects.hpp"
#include "crushlab/sim/bond/parallel_bond.hpp"
#include "crushlab/sim/campaign/campaign.hpp"
#include "crushlab/sim/contact/hertz_mindlin.hpp"
#include "crushlab/sim/contact/material.hpp"
#include "crushlab/sim/contact/rolling_friction_cdt.hpp"
#include "crushlab/sim/engine/neighbor_list.hpp"
#include "crushlab/sim/engine/run.hpp"
#include "crushlab/sim/engine/simulation.hpp"
#include "crushlab/sim/engine/timestep.hpp"
#include "crushlab/sim/engine/vtk.hpp"
#include "crushlab/sim/material/material_test.hpp"
#include "crushlab/sim/particle/cohesive_particle.hpp"
#include "crushlab/sim/particle/pack_cache.hpp"
#include "crushlab/sim/particle/packing.hpp"
#include "crushlab/sim/scenario/scenario.hpp"
#include "crushlab/sim/vector_kernels.hpp"
#include "crushlab/sim/wall/mesh.hpp"
