#pragma once
// crushlab::loop — closes the loop between the model and measurements: the measurement chain
// (render -> imaging) validated against the simulation's exact truth, and (next) the residual ->
// missing-effect -> refit loop. Uses sim, render and imaging.
#include "crushlab/loop/measured.hpp"
#include "crushlab/loop/measurement_effects.hpp"
#include "crushlab/loop/validate_sizing.hpp"
