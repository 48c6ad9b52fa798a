#pragma once
// Fragments and sieve analysis of a broken cohesive particle.
// Fragments are the connected components of intact bonds. Sizes follow the lab: a fragment's sieve
// size is the smallest square aperture it passes, from its intermediate and smallest principal
// dimensions b and c: an ellipse of axes b >= c fits a square of side w, turned 45 degrees, exactly
// when w >= sqrt((b^2 + c^2) / 2) (the tightest orientation).
// PSD on the paper's sieve series; crushing ratio i = D_M / d_M (paper eq. 10, d_M the mass-weighted
// arithmetic mean of the class mean sizes); sand-forming ratio S_p = m(< 4.75 mm) / m (eq. 11).
#include <Eigen/Dense>
#include <vector>

#include "crushlab/core/sieve_series.hpp"
#include "crushlab/sim/scenario/scenario.hpp"
#include "crushlab/sim/analysis/end_state.hpp"
#include "crushlab/sim/engine/simulation.hpp"

namespace crushlab::sim {

struct Fragment {
  int id = 0;                      // by decreasing mass
  std::vector<int> spheres;        // scenario indices
  double mass_kg = 0.0;
  double volume_m3 = 0.0;          // mass / bulk density (solid volume represented)
  double equivalent_diameter_m = 0.0;
  double a_m = 0.0, b_m = 0.0, c_m = 0.0;  // principal dimensions a >= b >= c
  double sieve_size_m = 0.0;
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
};

// Fragments of the cohesive particle (its spheres only): the components of its intact bonds, largest first.
std::vector<Fragment> find_fragments(const Scenario& s, const Simulation& sim);
// The same from a run's end state (end_state.hpp: a live simulation's or the run directory's).
std::vector<Fragment> find_fragments(const Scenario& s, const EndState& e);

// The sieve series of the paper (mm), largest first; the pan is below the last one (core/sieve_series.hpp).
using core::sieve_series_mm;

struct SieveAnalysis {
  std::vector<double> sieve_mm;                // apertures, largest first, then 0 for the pan
  std::vector<double> retained_mass_kg, retained_mass_fraction, cumulative_passing;
  double mass_kg = 0.0;
  double mean_size_mm = 0.0;                   // d_M
  double crushing_ratio = 0.0;                 // i = D_M / d_M
  double sand_ratio = 0.0;                     // S_p, mass share below 4.75 mm
  int pieces = 0;                              // fragments retained on the pieces threshold
  double pieces_threshold_mm = 4.75;
};

SieveAnalysis sieve_analysis(const std::vector<Fragment>& fragments, double feed_diameter_m,
                             double pieces_threshold_mm = 4.75);

// A piece by its sieve size and mass.
struct SizedMass {
  double sieve_size_m = 0.0, mass_kg = 0.0;
};
// Mass spread below a top size as P(x) = min(1, (x / top)^exponent) (Gaudin-Schuhmann): fines.
struct Progeny {
  double top_size_m = 0.0, mass_kg = 0.0, exponent = 1.0;
};
// The sieve analysis of pieces plus fines (the fines never count as pieces) on a sieve series
// (apertures in mm, largest first; empty: sieve_series_mm(); the pan is added).
SieveAnalysis sieve_analysis(const std::vector<SizedMass>& pieces, const std::vector<Progeny>& fines, double feed_diameter_m,
                             double pieces_threshold_mm = 4.75, const std::vector<double>& sieve_mm = {});

// d_M, crushing ratio i = D_M / d_M (paper eq. 10) and S_p (eq. 11) from retained fractions on a sieve
// series (largest first, the pan 0 last); fills a's mean_size_mm, crushing_ratio and sand_ratio.
void ratios_from_fractions(SieveAnalysis& a, double feed_diameter_m);

}  // namespace crushlab::sim
