#pragma once
// The comminution effect (effects.hpp, ComminutionEffect): crushing below the sub-sphere size, which
// a bonded-particle model cannot resolve. A run keeps what it needs — each fragment's sieve size and
// mass, and the sub-spheres loaded by wall contacts with their mass, diameter and loading energy — so
// the fines follow for any comminution parameters without running again (the fines' feedback on the
// dynamics is neglected). Sources: Narayanan & Whiten 1988 (t10 model, Trans. IMM C 97, 115) for the
// crushed share; Gaudin 1926 / Schuhmann 1940 for the progeny's size distribution.
#include <vector>

#include <nlohmann/json.hpp>

#include "crushlab/sim/bond/effects.hpp"
#include "crushlab/sim/analysis/fragments.hpp"

namespace crushlab::sim {

struct BreakageRecord {
  double feed_diameter_m = 0.0;
  std::vector<SizedMass> fragments;  // as find_fragments orders them
  struct Loaded {
    int fragment = 0;                // index into fragments
    double mass_kg = 0.0, diameter_m = 0.0, energy_j = 0.0;
  };
  std::vector<Loaded> loaded;        // sub-spheres with wall-contact loading energy > 0
};

BreakageRecord breakage_record(const Scenario& s, const Simulation& sim, const std::vector<Fragment>& fragments);

// The fragments after comminution (each loses its sub-spheres' crushed mass, its sieve size scaled by
// the cube root of the mass it keeps) and the fines (one progeny per crushed sub-sphere).
void comminute(const BreakageRecord& r, const ComminutionEffect& e, std::vector<SizedMass>& pieces, std::vector<Progeny>& fines);

// Sieve analysis of a record under the comminution effect (off: the fragments as they are).
SieveAnalysis sieve_analysis(const BreakageRecord& r, const ComminutionEffect& e, double pieces_threshold_mm = 4.75);

nlohmann::json to_json(const BreakageRecord& r);
BreakageRecord breakage_record_from_json(const nlohmann::json& j);

}  // namespace crushlab::sim
