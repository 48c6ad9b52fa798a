#pragma once
// crushlab::loop — closes the loop between the model and measurements: the measurement chain
// (render -> imaging) validated against the simulation's exact truth, and the residual ->
// missing-effect -> refit loop (model_loop.hpp) with its synthetic lab. Uses sim, render and imaging.
#include "crushlab/loop/measured.hpp"
#include "crushlab/loop/measurement_effects.hpp"
#include "crushlab/loop/model_loop.hpp"
