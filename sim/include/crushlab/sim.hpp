#pragma once
// crushlab::sim — the DEM core. One public header for the module.
#include "crushlab/sim/error.hpp"
#include "crushlab/sim/hertz_mindlin.hpp"
#include "crushlab/sim/io.hpp"
#include "crushlab/sim/material.hpp"
#include "crushlab/sim/mesh.hpp"
#include "crushlab/sim/neighbor_list.hpp"
#include "crushlab/sim/random.hpp"
#include "crushlab/sim/rolling_friction_cdt.hpp"
#include "crushlab/sim/run.hpp"
#include "crushlab/sim/scenario.hpp"
#include "crushlab/sim/simulation.hpp"
#include "crushlab/sim/timestep.hpp"
