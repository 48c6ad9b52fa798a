#pragma once
// The engine's bonds as structures of arrays, in storage order: grouped by law (the registry's
// order), then by (first slot, second slot). Each bond's force and moment act on its first sphere
// (the lower storage slot); the per-particle incidence lists give the gather a fixed order.
#include <cstdint>
#include <vector>

#include "crushlab/sim/bond/bond_law.hpp"
#include "crushlab/sim/bond/effects.hpp"

namespace crushlab::sim {

struct BondLawEntry;

struct BondSet {
  std::vector<int> first, second, cls;      // storage slots, class index
  std::vector<int> scenario_index;          // storage -> Scenario::bonds
  std::vector<int> slot;                    // Scenario::bonds -> storage
  std::vector<std::uint8_t> intact;
  std::vector<BondForceState> state;
  std::vector<double> rate_avg;             // per bond: its averaged normal strain rate (1/s; rate_strength's averaging_time_s); empty when off
  std::vector<double> flaw;                 // per bond: its strengths' factor (effects.hpp, bond_flaws); empty when off
  std::vector<double> history;              // history_stride doubles per bond (the laws' own history)
  int history_stride = 0;
  std::vector<BondGeometry> geometry;       // per class ...
  bool per_bond_geometry = false;           // ... or per bond (a class with a radius multiplier)
  std::vector<BondGeometry> bond_geometry;  // per bond when per_bond_geometry
  const BondGeometry& geometry_of(int k) const { return per_bond_geometry ? bond_geometry[k] : geometry[cls[k]]; }
  // Per-bond results of a step, one record each (written by the bond loop, read whole by the gather).
  struct Out {
    double f[3];     // force on first (N)
    double t[3];     // n x F_t (N)
    double m[3];     // moment on first (N m)
    double overlap;  // m (negative across a gap)
  };
  std::vector<Out> out;
  // What broke each bond: time, where (its centre), how, and the stresses.
  std::vector<double> break_t, break_x, break_y, break_z, break_sigma, break_tau;
  std::vector<int> break_mode;
  // Incidence: for particle i, entries inc[inc_offsets[i] .. inc_offsets[i+1]) = 2 k (first) or 2 k + 1 (second).
  std::vector<int> inc_offsets, inc;
  // Law groups: bonds [group_begin[g], group_begin[g + 1]) follow group_law[g].
  std::vector<int> group_begin;
  std::vector<const BondLawEntry*> group_law;
  size_t size() const { return first.size(); }
};

// What a bond kernel reads of the particles and the step.
struct BondStepInput {
  const double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz, *radius;
  const BondClass* classes;
  double dt_s, t_s;
  const RateStrengthEffect* rate;  // the rate effect (effects.hpp)
};

}  // namespace crushlab::sim
