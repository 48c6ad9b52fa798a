#pragma once
// The step's per-particle loops on vectors (kick_vector.cpp): the first half kick and drift, and the
// rolling torque with the second half kick; bit for bit Engine's scalar code (integrator.cpp). Private
// to the engine.
#include <limits>

#include "crushlab/sim/contact/pair_kernel.hpp"

namespace crushlab::sim {

inline constexpr double kDriftInf = std::numeric_limits<double>::infinity();

// The particles' arrays the loops read and write (State's, by slot).
struct ParticleArrays {
  double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz;
  const double *fx, *fy, *fz, *tx, *ty, *tz;
  double *rx, *ry, *rz;  // the rolling torque's magnitude in rx, then its vector (FinishParticles)
  const double *inv_mass, *inv_inertia;
};

struct DriftInput {
  EndVelocity* vend;                      // written: the end-of-step estimate
  const double *ref_x, *ref_y, *ref_z;    // positions when the pair list was built
  const double *mref_x, *mref_y, *mref_z; // ... when the mesh candidates were found (read if has_mesh)
  bool has_mesh;
  double dt_s;
};

// The skin tests' extremes over the particles done (kick_drift's), and where the vector loop stopped.
struct DriftExtremes {
  double lo[3] = {kDriftInf, kDriftInf, kDriftInf}, hi[3] = {-kDriftInf, -kDriftInf, -kDriftInf};
  double pair_max2 = 0.0, mesh_max2 = 0.0;
  int done = 0;
};

// Particles begin .. out.done (whole vectors) kicked by dt/2 and drifted by dt, their extremes taken
// into out; the caller does out.done .. end with the scalar code.
void kick_drift_vector(const ParticleArrays& a, const DriftInput& in, int begin, int end, DriftExtremes& out);
// Particles begin .. (the returned slot, whole vectors): the rolling torque's direction, then, with
// then_kick, the second half kick; the caller does the rest with the scalar code.
int finish_particles_vector(const ParticleArrays& a, int begin, int end, double half_dt_s, bool then_kick);

}  // namespace crushlab::sim
