#pragma once
// lab/: image sizing validated against the simulation's truth (validate-sizing, the sweep).
#include "crushlab/lab/validate_sizing.hpp"
