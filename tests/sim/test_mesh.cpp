// Triangle meshes: closest points by region, adjacency, loading in several formats through assimp.
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <filesystem>
#include <fstream>

#include "crushlab/core/error.hpp"
#include "crushlab/sim/wall/mesh.hpp"
#include "test_util.hpp"

using namespace crushlab::sim;
using Eigen::Vector3d;

TEST(Sim_MeshClosestPoint, Regions) {
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  auto cp = closest_point_on_triangle(Vector3d(0.2, 0.2, 1), a, b, c);
  EXPECT_EQ(cp.region, TriangleRegion::Face);
  EXPECT_TRUE(cp.point.isApprox(Vector3d(0.2, 0.2, 0)));
  cp = closest_point_on_triangle(Vector3d(0.5, -1, 0.3), a, b, c);
  EXPECT_EQ(cp.region, TriangleRegion::Edge0);
  EXPECT_TRUE(cp.point.isApprox(Vector3d(0.5, 0, 0)));
  cp = closest_point_on_triangle(Vector3d(1, 1, 0), a, b, c);
  EXPECT_EQ(cp.region, TriangleRegion::Edge1);
  EXPECT_TRUE(cp.point.isApprox(Vector3d(0.5, 0.5, 0)));
  cp = closest_point_on_triangle(Vector3d(-1, 0.5, 0), a, b, c);
  EXPECT_EQ(cp.region, TriangleRegion::Edge2);
  cp = closest_point_on_triangle(Vector3d(-1, -1, 2), a, b, c);
  EXPECT_EQ(cp.region, TriangleRegion::Vertex0);
  EXPECT_EQ(closest_point_on_triangle(Vector3d(2, -0.1, 0), a, b, c).region, TriangleRegion::Vertex1);
  EXPECT_EQ(closest_point_on_triangle(Vector3d(-0.1, 2, 0), a, b, c).region, TriangleRegion::Vertex2);
}

TEST(Sim_MeshLoad, PlateAdjacency) {
  const auto m = load_mesh(crushlab::test::asset("meshes/plate.obj"), 0.001, Vector3d::Zero(), "t", 0, "k");
  EXPECT_EQ(m.triangles.size(), 66u);
  // Top face 0.1 x 0.1 m, bottom the same, four sides 0.1 x 0.01 m.
  EXPECT_NEAR(m.area_m2(), 2 * 0.01 + 4 * 0.001, 1e-12);
  EXPECT_NEAR(m.bbox_max().z(), 0.0, 1e-15);
  EXPECT_NEAR(m.bbox_min().z(), -0.01, 1e-15);
  // The centre vertex is shared by eight top triangles.
  int centre = -1;
  for (size_t v = 0; v < m.vertices.size(); ++v)
    if (m.vertices[v].norm() < 1e-12) centre = static_cast<int>(v);
  ASSERT_GE(centre, 0);
  EXPECT_EQ(m.vertex_tri_offsets[centre + 1] - m.vertex_tri_offsets[centre], 8);
  // Interior top edges have exactly one neighbour.
  int interior = 0;
  for (const auto& t : m.edge_neighbors)
    for (const auto& e : t) interior += e.size() == 1;
  EXPECT_GT(interior, 40);
}

TEST(Sim_MeshLoad, FormatsThroughAssimp) {
  Assimp::Importer imp;
  const aiScene* scene = imp.ReadFile(crushlab::test::asset("meshes/plate.obj"), aiProcess_Triangulate);
  ASSERT_NE(scene, nullptr);
  Assimp::Exporter exp;
  const auto dir = std::filesystem::temp_directory_path() / "crushlab_mesh_formats";
  std::filesystem::create_directories(dir);
  const double area = load_mesh(crushlab::test::asset("meshes/plate.obj"), 1.0, Vector3d::Zero(), "t", 0, "k").area_m2();
  for (const auto& [id, ext] : std::vector<std::pair<std::string, std::string>>{{"stl", "stl"}, {"ply", "ply"}, {"gltf2", "gltf"}}) {
    const auto file = dir / ("plate." + ext);
    ASSERT_EQ(exp.Export(scene, id, file.string()), AI_SUCCESS) << id << ": " << exp.GetErrorString();
    const auto m = load_mesh(file, 1.0, Vector3d::Zero(), "t", 0, "k");
    EXPECT_EQ(m.triangles.size(), 66u) << ext;
    EXPECT_NEAR(m.area_m2(), area, 1e-6 * area) << ext;
    // STL repeats vertices per face: welding must restore the shared ones.
    EXPECT_EQ(m.vertices.size(), 41u) << ext;
  }
}

TEST(Sim_MeshLoad, MissingOrEmptyFileIsAnInputError) {
  EXPECT_THROW(load_mesh("/nonexistent/plate.obj", 1.0, Vector3d::Zero(), "s.yaml", 3, "walls.0.file"), crushlab::InputError);
  const auto f = std::filesystem::temp_directory_path() / "crushlab_empty.obj";
  { std::ofstream(f) << "# nothing\n"; }
  try {
    load_mesh(f, 1.0, Vector3d::Zero(), "s.yaml", 3, "walls.0.file");
    ADD_FAILURE() << "empty mesh accepted";
  } catch (const crushlab::InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.key(), "walls.0.file");
  }
  // Broken: a face naming vertices the file does not have.
  const auto b = std::filesystem::temp_directory_path() / "crushlab_broken.obj";
  { std::ofstream(b) << "v 0 0 0\nv 1 0 0\nf 1 2 7\n"; }
  EXPECT_THROW(load_mesh(b, 1.0, Vector3d::Zero(), "s.yaml", 3, "walls.0.file"), crushlab::InputError);
}
