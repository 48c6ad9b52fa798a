#pragma once
// core: the lab's sieve series (mm, largest first, without the pan): the square-mesh apertures of
// ASTM E11 / ISO 3310-1 between 26.5 and 0.075 mm that the paper's sieve analysis uses (sec. 2.4).
// Shared by sim (sieve analysis of fragments), imaging (PSD of sized photos) and loop.
#include <vector>

namespace crushlab::core {

inline const std::vector<double>& sieve_series_mm() {
  static const std::vector<double> kSeries{26.5, 19.0, 16.0, 13.2, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075};
  return kSeries;
}

}  // namespace crushlab::core
