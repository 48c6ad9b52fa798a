#pragma once
// The photo look's rock: the radical Voronoi tessellation (power diagram) of the cohesive particle's
// packing (Gellatly & Finney 1982; computed with voro++, Rycroft 2009), each cell clipped by the
// original sphere, so the union of a fragment's cells is a solid piece with flat fracture faces
// between sub-spheres and the particle's rounded skin outside. The skin is cut by tangent planes of
// the sphere at Fibonacci directions, skin_facet_m apart; the facets are shaded with the sphere's
// normal, so the skin looks round.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace crushlab::render {

struct RockCells {
  // Body frame: the particle's centre at the origin, sub-spheres where they were built.
  std::vector<Eigen::Vector3d> site_m;   // cell sites (sub-sphere centres)
  std::vector<double> volume_m3;         // per cell
  // Triangles for drawing, vertices repeated per face: position, shading normal (flat on fracture
  // faces, the sphere's on the skin), and the cell each belongs to.
  std::vector<Eigen::Vector3f> position_m, normal;
  std::vector<std::uint32_t> vertex_cell;
  struct Face {
    int cell = 0, neighbour = -1;        // neighbour < 0: the skin
    std::uint32_t first_index = 0, index_count = 0;  // into indices (triangles)
  };
  std::vector<Face> faces;
  std::vector<std::uint32_t> indices;
  double radius_m = 0.0;                 // of the clipping sphere
};

// Cells of spheres (centres relative to the particle's centre, radii) clipped by a sphere of radius_m.
RockCells build_rock_cells(const std::vector<Eigen::Vector3d>& centres_m, const std::vector<double>& radii_m,
                           double radius_m, double skin_facet_m = 3e-4);

// Per frame: where each cell is (body -> world: x_world = rotation * x_body + translation) and which
// group (fragment) it belongs to. Faces between two cells of one group are inside it and not drawn.
struct RockPose {
  std::vector<Eigen::Matrix3f> rotation;
  std::vector<Eigen::Vector3f> translation_m;
  std::vector<int> group;                 // fragment index per cell; < 0: not drawn
  std::vector<std::uint16_t> mask_id;     // written to the mask (0 = background)
};

// The best rotation of a fragment (cells `members`) from the body frame to now (Umeyama 1991, no
// scaling): identity for fewer than three, whose turn their centres do not fix.
Eigen::Matrix3d fragment_rotation(const std::vector<Eigen::Vector3d>& body_m, const std::vector<Eigen::Vector3d>& now_m,
                                  const std::vector<int>& members);

// Cells in flight: each follows its own sub-sphere (body_m -> now_m) and turns with its fragment.
// fragments: cell indices per fragment; mask_ids: one per fragment (empty: all 0).
RockPose fragment_pose(const std::vector<Eigen::Vector3d>& body_m, const std::vector<Eigen::Vector3d>& now_m,
                       const std::vector<std::vector<int>>& fragments, const std::vector<std::uint16_t>& mask_ids);

// The outer faces of each group as one closed triangle mesh per group, in the world frame.
struct FragmentMesh {
  int group = 0;
  std::vector<Eigen::Vector3f> vertices_m;   // three per triangle, counter-clockwise seen from outside
};
std::vector<FragmentMesh> fragment_meshes(const RockCells& cells, const RockPose& pose);

// Volume enclosed by a closed triangle mesh (divergence theorem), m^3.
double enclosed_volume(const std::vector<Eigen::Vector3f>& triangle_vertices_m);

// Writes the meshes through assimp: format "obj", "ply" or "gltf" (binary glTF 2, .glb); one mesh per
// fragment named fragment_<id>. Written under a temporary name and renamed.
void export_fragment_meshes(const std::vector<FragmentMesh>& meshes, const std::vector<int>& mesh_ids,
                            const std::filesystem::path& file, const std::string& format);
// The file extension of a format ("obj" -> ".obj", "gltf" -> ".glb"); throws on an unknown one.
std::string mesh_extension(const std::string& format);

}  // namespace crushlab::render
