#pragma once
// A test-only bond law, to show what adding a law takes: this one file and one registry line
// (test_law_registries.cpp adds it to a copy of the built-in registry).
// A brittle normal spring (Hooke): F_n = -S_n A delta, delta the stretch since bonding (m),
// integrated from the closing speed; no shear force, no moments. Breaks in tension when
// delta > break_stretch_m. Properties: break_stretch_m (required). History: delta.
#include <array>
#include <limits>
#include <string_view>

#include "crushlab/sim/bond/bond_law.hpp"

namespace crushlab::test {

class BrittleSpringBond {
 public:
  static constexpr std::string_view kName = "brittle_spring";
  static constexpr std::string_view kSource = "test-only: a linear spring with a stretch limit (Hooke)";
  static constexpr std::array<sim::BondLawProperty, 1> kProperties{
      sim::BondLawProperty{"break_stretch_m", std::numeric_limits<double>::quiet_NaN(), 1e-12, 1.0, "m"}};
  static constexpr int kHistoryDoubles = 1;

  static sim::BondBreakMode update(const sim::BondClass& c, const sim::BondGeometry& g, const sim::BondKinematics& q,
                                   sim::BondForceState& s, double* history, sim::BondStresses& out) {
    const double un = q.u[0] * q.n[0] + q.u[1] * q.n[1] + q.u[2] * q.n[2];
    history[0] -= un * q.dt_s;
    s.fn = -c.normal_stiffness_n_m3 * g.area_m2 * history[0];
    s.ft = {0.0, 0.0, 0.0};
    s.mn = 0.0;
    s.mt = {0.0, 0.0, 0.0};
    out.sigma_pa = -s.fn / g.area_m2;
    out.tau_pa = 0.0;
    return history[0] > c.properties[sim::property_index(kProperties, "break_stretch_m")] ? sim::BondBreakMode::TensionBending
                                                                                         : sim::BondBreakMode::None;
  }
  static double energy(const sim::BondClass& c, const sim::BondGeometry& g, const sim::BondForceState&, const double* history) {
    return 0.5 * c.normal_stiffness_n_m3 * g.area_m2 * history[0] * history[0];
  }
  // Only the normal spring: k_n = S_n A (the time step asks; no shear, bending or twist).
  static sim::BondStiffness stiffness(const sim::BondClass& c, const sim::BondGeometry& g) {
    return {c.normal_stiffness_n_m3 * g.area_m2, 0.0, 0.0, 0.0};
  }
};

}  // namespace crushlab::test
