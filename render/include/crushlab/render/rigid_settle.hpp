#pragma once
// A short DEM settle of one rigid fragment (bonds intact: the fragment moves as one body) on a flat,
// horizontal tray at z = 0 under gravity, until it rests. Contacts are the body's hull points against
// the plane: a linear spring–dashpot normal force (Cundall & Strack 1979) and Coulomb friction with a
// viscous regularisation below the sliding limit. The settle is quasi-static: its stiffness is chosen
// for a static sink of size / stiffness_factor under the body's weight, not the rock's modulus, which
// changes the rest pose by less than that sink. Cundall's local damping (Cundall 1987, as in PFC and
// Yade's NewtonIntegrator) removes the kinetic energy of rocking. Rigid-body motion: Newton–Euler equations with the
// world-frame inertia R I R^T, orientation as a unit quaternion.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <vector>

namespace crushlab::render {

struct RigidBody {
  std::vector<Eigen::Vector3d> points_m;       // contact points (body frame, m)
  double mass_kg = 0.0;
  Eigen::Vector3d centre_of_mass_m = Eigen::Vector3d::Zero();  // body frame
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Zero();    // about the centre of mass, body frame
};

// Mass properties of a clump of solid spheres (centres in the body frame, m; masses kg).
RigidBody clump_body(const std::vector<Eigen::Vector3d>& centres_m, const std::vector<double>& radii_m,
                     const std::vector<double>& masses_kg);

// The points of `points` extreme along one of `directions` Fibonacci directions: vertices of the
// convex hull, the only points a body can rest on.
std::vector<Eigen::Vector3d> extreme_points(const std::vector<Eigen::Vector3d>& points, int directions = 256);

struct SettleParams {
  double gravity_m_s2 = 9.81;
  double friction = 0.6;            // Coulomb coefficient, body on tray
  double stiffness_factor = 500.0;  // static sink = size / stiffness_factor
  double local_damping = 0.2;       // Cundall's local damping coefficient (quasi-static settling)
  double damping_ratio = 0.7;       // of the contacts (normal and tangential), see rigid_settle.cpp
  double max_time_s = 1.0;
  double rest_speed_m_s = 1e-4;     // at rest: every point slower than this ...
  double rest_time_s = 0.01;        // ... for this long
};

struct SettleResult {
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body -> world
  Eigen::Vector3d centre_of_mass_m = Eigen::Vector3d::Zero();      // world, lowest point on z = 0
  double time_s = 0.0;
  long steps = 0;
  bool settled = false;             // false: max_time_s ran out first
  int contacts = 0;                 // points within the sink of the plane at rest
};

// Drops the body, starting in `orientation` with its lowest point on the tray, and lets it come to rest.
// The result's pose is shifted so that its lowest point lies exactly on z = 0 (nothing floats or sinks).
SettleResult settle_on_plane(const RigidBody& body, const Eigen::Quaterniond& orientation, const SettleParams& p);

// Many bodies, each on its own tray (they never meet), over `threads` OpenMP threads; results in order,
// the same whatever the thread count.
std::vector<SettleResult> settle_on_plane(const std::vector<RigidBody>& bodies, const SettleParams& p, int threads);

}  // namespace crushlab::render
