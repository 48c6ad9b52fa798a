#pragma once
// Test-only contact laws, to show what adding a law takes: this one file and one registry line
// (test_law_registries.cpp adds them to a copy of the built-in registry).
// An undamped, frictionless linear spring (Cundall & Strack 1979, normal part): F_n = k d with
// k = E* L_ref, L_ref = kReferenceLength_um micrometres (a test law: a stiffness from the pair's E*
// without a new key). Closed form for a sphere of mass m on a rigid plane: contact duration
// pi sqrt(m / k), rebound at the incident speed; highest stiffness k. No history.
// LinearSpringContact (1 mm) is softer than Hertz on the tests' sphere; StiffSpringContact (1 m)
// is stiffer, so the engine must shrink its time step (it asks the law: time_scales).
#include <array>
#include <cmath>
#include <numbers>
#include <string_view>

#include "crushlab/sim/contact/contact_law.hpp"
#include "crushlab/sim/contact/hertz_mindlin.hpp"

namespace crushlab::test {

template <long kReferenceLength_um>
struct LinearSpringLaw {
  static constexpr double kReferenceLength_m = static_cast<double>(kReferenceLength_um) * 1e-6;
  static constexpr std::array<std::string_view, 1> kMaterialProperties{"young_modulus_pa"};
  static constexpr std::array<std::string_view, 0> kPairProperties{};
  static constexpr int kHistoryDoubles = 0;

  static sim::ContactCoefficients coefficients(const sim::Material& a, const sim::Material& b, const sim::PairProperties& p) {
    sim::ContactCoefficients c = sim::HertzMindlin::coefficients(a, b, p);  // E*; damping and friction unused
    c.extra[0] = c.e_star_pa * kReferenceLength_m;                         // k (N/m)
    return c;
  }
  static void evaluate(const sim::ContactCoefficients& c, const sim::ContactKinematics& k, double*, sim::ContactResult& out) {
    const double overlap = k.overlap_m;
    out.fn = c.extra[0] * overlap;
    out.ft = {0.0, 0.0, 0.0};
    out.energy_n = 0.5 * c.extra[0] * overlap * overlap;
    out.sliding = false;
  }
  static double energy(const sim::ContactCoefficients& c, double, double overlap) { return 0.5 * c.extra[0] * overlap * overlap; }
  // Half a period of m* on k, and k itself (the spring's stiffness does not depend on the overlap).
  static sim::ContactTimeScales time_scales(const sim::ContactCoefficients& c, double, double m_eff, double) {
    return {std::numbers::pi * std::sqrt(m_eff / c.extra[0]), c.extra[0]};
  }
};

struct LinearSpringContact : LinearSpringLaw<1000> {
  static constexpr std::string_view kName = "linear_spring";
  static constexpr std::string_view kSource = "test-only: Cundall & Strack 1979, linear normal spring, k = E* x 1 mm";
};

struct StiffSpringContact : LinearSpringLaw<1000000> {
  static constexpr std::string_view kName = "stiff_spring";
  static constexpr std::string_view kSource = "test-only: Cundall & Strack 1979, linear normal spring, k = E* x 1 m";
};

}  // namespace crushlab::test
