#pragma once
// Triangle meshes for walls: loading (assimp: OBJ, STL, PLY, glTF, ...), adjacency for
// feature-aware contact, and closest points on triangles.
#include <Eigen/Dense>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace crushlab::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;        // m
  std::vector<std::array<int, 3>> triangles;    // vertex indices
  // Adjacency: for triangle t and its edge k (vertices k, k+1), the triangles sharing that edge.
  std::vector<std::array<std::vector<int>, 3>> edge_neighbors;
  // For every vertex, the triangles that use it (CSR).
  std::vector<int> vertex_tri_offsets, vertex_tris;

  void build_adjacency();
  double area_m2() const;
  Eigen::Vector3d bbox_min() const;
  Eigen::Vector3d bbox_max() const;
};

// Loads a mesh file; vertices are scaled by `scale` (file units -> m), then translated.
// Throws InputError naming `scenario_file`/`line`/`key` when the file is missing or has no triangles.
TriangleMesh load_mesh(const std::filesystem::path& file, double scale, const Eigen::Vector3d& translate_m,
                       const std::string& scenario_file, int line, const std::string& key);

// Where the closest point of a triangle lies.
enum class TriangleRegion : int { Face = 0, Edge0 = 1, Edge1 = 2, Edge2 = 3, Vertex0 = 4, Vertex1 = 5, Vertex2 = 6 };

struct ClosestPoint {
  Eigen::Vector3d point;
  TriangleRegion region;
};

// Closest point on triangle (a, b, c) to p, by Voronoi regions of the triangle
// (Ericson 2005, Real-Time Collision Detection, sec. 5.1.5). Edge k joins vertex k and k+1.
ClosestPoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c);

}  // namespace crushlab::sim
