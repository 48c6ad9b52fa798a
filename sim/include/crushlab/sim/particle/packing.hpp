#pragma once
// Random dense packings of sub-spheres in a container: the ball of the cohesive particle
// (cohesive_particle.hpp) and the specimens of the virtual material tests (material/material_test.hpp).
// Protocol (pack_spheres):
//  1. equal numbers of each radius at random positions, N from the target solid fraction;
//  2. slow compression: radii grown from 0.5/phi_target^(1/3) in small steps, each followed by FIRE
//     minimisation (Bitzek et al. 2006, PRL 97, 170201) of the harmonic overlap energy
//     E = 1/2 sum ov^2 (pairs and container), as in Lubachevsky-Stillinger-type protocols;
//  3. where the target is above what the protocol can reach (it jams near 0.60-0.61 for D/d ~ 14),
//     the most overlapped spheres are removed in small batches until every overlap is below the
//     tolerance. The solid fraction actually reached is reported.
#include <Eigen/Dense>
#include <vector>

#include "crushlab/core/random.hpp"

namespace crushlab::sim {

enum class PackShape { Sphere, Cylinder };

// Centred at the origin; a cylinder's axis is z (a disc is a short cylinder).
struct PackContainer {
  PackShape shape = PackShape::Sphere;
  double radius_m = 0.0;
  double half_length_m = 0.0;  // cylinder only
  double volume_m3() const;
};

struct PackSettings {
  std::vector<double> sub_radii_m;    // one per particle type, equal numbers of each
  double solid_fraction = 0.62;       // target
  double surface_protrusion = 0.0;    // share of a radius a sub-sphere may stick out of the container
  int max_iterations = 6000;
  double overlap_tolerance = 0.005;   // largest residual overlap / smallest radius accepted
};

struct PackedSpheres {
  std::vector<Eigen::Vector3d> x;     // centres (m)
  std::vector<double> r;              // radii (m)
  std::vector<int> type;              // index into sub_radii_m
  int iterations = 0;
  double max_overlap_rel = 0.0;       // largest overlap / smallest radius
  double solid_fraction = 0.0;        // reached
  double density_scale = 1.0;         // container volume / sub-sphere volume
};

PackedSpheres pack_spheres(const PackContainer& c, const PackSettings& s, core::Rng& rng);

}  // namespace crushlab::sim
