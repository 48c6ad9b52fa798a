#pragma once
// Fragments poured onto a tray one after another, each settling as a rigid body (a clump, as in PFC
// and Yade) on the tray and on those poured before it: sequential deposition (Visscher & Bolsterli
// 1972) with DEM contacts (Cundall & Strack 1979). Against the tray each body's hull points push as in
// settle_on_plane (rigid_settle.hpp); against the bodies already at rest, its spheres (the fragment's
// sub-spheres; the tray scene inflates them to fill the rock cells in the photo look) push on theirs, which stay put. Each contact: a linear
// spring–dashpot normal force and a tangential spring capped by Coulomb friction (Cundall & Strack
// 1979, eqs. 6–8), so a body can lean on another and stay. Bodies at rest are not moved by later ones
// (a pour onto a pile: the pile does not rearrange) — the simplification of sequential deposition.
//
// Properties (SettleParams plus):
//   friction_between   -   Coulomb coefficient, body on body (>= 0; the tray rig's fragment_friction, 0.6)
//   coverage           -   the bodies' footprint areas over the area of the disc they are poured on, (0, 1]
// Stiffness, damping and time step per body as in settle_on_plane: the body's static sink under its
// own weight is size / stiffness_factor, against the tray and against the pile alike. Failure: none
// (rigid). Rest: on the tray or the pile, every hull point slower than rest_speed_m_s for rest_time_s;
// settled false when max_time_s runs out first.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "crushlab/render/rigid_settle.hpp"

namespace crushlab::render {

struct PileBody {
  RigidBody body;                                // mass, centre of mass, inertia; points_m: hull points (tray contacts)
  std::vector<Eigen::Vector3d> sphere_centre_m;  // body frame, for contacts with other bodies
  std::vector<double> sphere_radius_m;
};

struct PilePose {
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body -> world
  Eigen::Vector3d centre_of_mass_m = Eigen::Vector3d::Zero();      // world
};

// The spheres of the bodies at rest, in the world, in columns of a square grid on the tray.
class PileSpheres {
 public:
  explicit PileSpheres(double cell_m);  // cell_m: at least the largest sphere diameter
  void add(const PileBody& body, const PilePose& pose, int id);
  // Spheres whose centre lies within reach_m of (x, y) in the tray's plane, in the order they were added.
  void near(const Eigen::Vector2d& xy, double reach_m, std::vector<int>& out) const;
  std::vector<Eigen::Vector3d> centre_m;
  std::vector<double> radius_m;
  std::vector<int> owner;
  double max_radius_m = 0.0;

 private:
  long long key(long long ix, long long iy) const { return (ix + (1LL << 30)) << 31 | (iy + (1LL << 30)); }
  double cell_m_;
  std::unordered_map<long long, std::vector<int>> columns_;
};

struct PileSettle {
  SettleResult rest;       // the pose at rest (not shifted onto z = 0: it sinks by its static sink), its tray contact points
  std::vector<int> touching;  // ids of the pile's bodies it rests against
};

// One body from `start`, on the tray and against `pile` (which does not move).
PileSettle settle_on_pile(const PileBody& body, const PilePose& start, const PileSpheres& pile, const SettleParams& p, double friction_between);

// The pour: bodies in a random order, each at a uniform random point of a disc whose area is the
// footprint areas / coverage, turned by a random angle about the vertical from its `rest` orientation,
// lowered until its lowest hull point is on the tray or its spheres rest on the pile's, then settled.
// Deterministic for a seed.
struct PileResult {
  std::vector<SettleResult> bodies;  // per body, in the input order
  std::vector<int> bodies_touching;  // per body: other bodies it touches at rest (before or after it)
  std::vector<PilePose> start;       // where each was dropped
  double time_s = 0.0;               // summed over the bodies
  long steps = 0;
  bool settled = false;              // every body
};
PileResult pour_pile(const std::vector<PileBody>& bodies, const std::vector<Eigen::Quaterniond>& rest,
                     const std::vector<double>& footprint_area_m2, double coverage, std::uint64_t seed, const SettleParams& p,
                     double friction_between);

}  // namespace crushlab::render
