#pragma once
// Rolling friction, EDEM's "constant directional torque" model (Ai, Chen, Rotter & Ooi 2011,
// Powder Technology 206, model A, eq. 2):  tau = -mu_r F_n R_i omega_i / |omega_i|,
// with R_i the distance from the particle's centre to the contact point.
// The torque is applied so that it can never reverse the spin within one step (Engine::kick_particle, sim/src/engine/integrator.cpp).
#include <cmath>

namespace crushlab::sim {

class RollingFrictionCDT {
 public:
  static constexpr int kHistoryDoubles = 0;
  // Magnitude of the resisting torque (N m); its direction is -omega_hat of the particle.
  static inline double magnitude(double mu_r, double fn, double arm_m) {
    return fn > 0.0 ? mu_r * fn * arm_m : 0.0;
  }
};

}  // namespace crushlab::sim
