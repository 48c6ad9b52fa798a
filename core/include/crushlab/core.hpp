#pragma once
// crushlab::core — errors, atomic writes, the settings reader, random numbers. One public header.
#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/gnuplot.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/core/random.hpp"
#include "crushlab/core/settings_reader.hpp"
