// The photo look's rock: radical Voronoi cells of the packing clipped by the particle's sphere, as
// closed fragment meshes (volumes by the divergence theorem), exported and read back through assimp,
// and drawn with a mask that holds exactly the fragments in view.
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>

#include "crushlab/render.hpp"
#include "crushlab/sim.hpp"

using namespace crushlab;
using namespace crushlab::render;

namespace {

struct Packing {
  std::vector<Eigen::Vector3d> centre;
  std::vector<double> radius;
  double sphere_radius = 0.0;
};

// The default impact's particle, 8 mm across to keep the test small.
const Packing& packing() {
  static const Packing p = [] {
    const sim::Scenario s = sim::load_scenario(std::string(CRUSHLAB_ASSETS_DIR) + "/scenarios/impact.yaml",
                                               {"cohesive_particle.diameter_m=0.008"});
    Packing out;
    for (int i = 0; i < s.particle.sphere_count; ++i) {
      const auto& sp = s.spheres[s.particle.first_sphere + i];
      out.centre.push_back(sp.position_m - s.particle.centre_m);
      out.radius.push_back(sp.radius_m);
    }
    out.sphere_radius = 0.5 * s.particle.spec.diameter_m;
    return out;
  }();
  return p;
}

const RockCells& cells() {
  static const RockCells c = build_rock_cells(packing().centre, packing().radius, packing().sphere_radius);
  return c;
}

RockPose rest_pose(const std::vector<int>& group) {
  RockPose p;
  for (size_t i = 0; i < group.size(); ++i) {
    p.rotation.push_back(Eigen::Matrix3f::Identity());
    p.translation_m.emplace_back(0.f, 0.f, 0.f);
    p.group.push_back(group[i]);
    p.mask_id.push_back(static_cast<std::uint16_t>(group[i] + 1));
  }
  return p;
}

std::vector<int> halves() {  // two fragments: x < 0 and x >= 0
  std::vector<int> g;
  for (const auto& c : cells().site_m) g.push_back(c.x() < 0.0 ? 0 : 1);
  return g;
}

TEST(Render_Rock, CellsFillTheSphere) {
  const RockCells& c = cells();
  double total = 0.0;
  for (double v : c.volume_m3) {
    EXPECT_GT(v, 0.0);
    total += v;
  }
  const double sphere = 4.0 / 3.0 * std::numbers::pi * std::pow(c.radius_m, 3);
  // Tangent-plane facets 0.3 mm apart enclose slightly more than the sphere (their sagitta is ~1.4 um).
  EXPECT_NEAR(total / sphere, 1.0, 2e-3) << total << " vs " << sphere;
  // Every inner face has its twin on the neighbouring cell.
  std::set<std::pair<int, int>> pairs;
  for (const auto& f : c.faces)
    if (f.neighbour >= 0) pairs.insert({f.cell, f.neighbour});
  for (const auto& [a, b] : pairs) EXPECT_TRUE(pairs.count({b, a})) << a << "-" << b;
  // No vertex lies outside the sphere by more than the facets' sagitta.
  for (const auto& v : c.position_m) ASSERT_LT(v.norm(), c.radius_m * 1.002);
}

TEST(Render_Rock, FragmentMeshesAreClosedAndHoldTheirCells) {
  const RockCells& c = cells();
  const std::vector<int> g = halves();
  const auto meshes = fragment_meshes(c, rest_pose(g));
  ASSERT_EQ(meshes.size(), 2u);
  for (const auto& m : meshes) {
    double cell_volume = 0.0;
    for (size_t i = 0; i < g.size(); ++i)
      if (g[i] == m.group) cell_volume += c.volume_m3[i];
    EXPECT_NEAR(enclosed_volume(m.vertices_m) / cell_volume, 1.0, 1e-4);  // closed, outward-facing
  }
}

TEST(Render_Rock, MeshExportReadsBackThroughAssimp) {
  const auto meshes = fragment_meshes(cells(), rest_pose(halves()));
  const auto dir = std::filesystem::temp_directory_path() / "crushlab_rock_export";
  std::filesystem::create_directories(dir);
  for (const std::string fmt : {"obj", "ply", "gltf"}) {
    const auto file = dir / ("fragments" + mesh_extension(fmt));
    export_fragment_meshes(meshes, {1, 2}, file, fmt);
    Assimp::Importer imp;
    const aiScene* sc = imp.ReadFile(file.string(), aiProcess_Triangulate);
    ASSERT_NE(sc, nullptr) << fmt << ": " << imp.GetErrorString();
    double volume = 0.0, expected = 0.0;
    for (const auto& m : meshes) expected += enclosed_volume(m.vertices_m);
    unsigned faces = 0;
    for (unsigned i = 0; i < sc->mNumMeshes; ++i) {
      const aiMesh* m = sc->mMeshes[i];
      for (unsigned f = 0; f < m->mNumFaces; ++f) {
        std::vector<Eigen::Vector3f> t;
        for (unsigned k = 0; k < 3; ++k) {
          const aiVector3D& v = m->mVertices[m->mFaces[f].mIndices[k]];
          t.emplace_back(v.x, v.y, v.z);
        }
        volume += enclosed_volume(t);
        ++faces;
      }
    }
    if (fmt != "ply") {  // PLY holds one mesh: the fragments merge
      EXPECT_EQ(sc->mNumMeshes, 2u) << fmt;
    }
    EXPECT_NEAR(volume / expected, 1.0, 1e-5) << fmt;
    EXPECT_GT(faces, 100u);
  }
  EXPECT_THROW(mesh_extension("stl"), InputError);
}

TEST(Render_Rock, PhotoMaskHoldsExactlyTheFragmentsInView) {
  auto ctx = make_osmesa_context(1);
  SceneRenderer r(*ctx);
  r.set_rock(cells());
  const Camera cam = Camera::look_at(512, 512, 0.1, 20e-6, Eigen::Vector3d(0, -0.3, 0), Eigen::Vector3d::Zero(),
                                     Eigen::Vector3d::UnitZ());
  RockPose pose = rest_pose(halves());
  for (size_t i = 0; i < pose.group.size(); ++i)  // the halves 3 mm apart
    pose.translation_m[i].x() += pose.group[i] == 0 ? -1.5e-3f : 1.5e-3f;
  const Frame f = r.render_rock(cam, pose, {});
  std::set<int> seen;
  for (int v = 0; v < f.id.rows; ++v)
    for (int u = 0; u < f.id.cols; ++u) seen.insert(f.id.at<std::uint16_t>(v, u));
  EXPECT_EQ(seen, (std::set<int>{0, 1, 2}));
  // The right half moved out of view: only the left one remains.
  for (size_t i = 0; i < pose.group.size(); ++i)
    if (pose.group[i] == 1) pose.translation_m[i].x() += 0.5f;
  const Frame g = r.render_rock(cam, pose, {});
  seen.clear();
  for (int v = 0; v < g.id.rows; ++v)
    for (int u = 0; u < g.id.cols; ++u) seen.insert(g.id.at<std::uint16_t>(v, u));
  EXPECT_EQ(seen, (std::set<int>{0, 1}));
}

TEST(Render_Rock, IntactRockProjectsAsItsSphere) {
  // One group: the silhouette is the sphere's (facets 1.4 um deep on a 4 mm radius: below 0.1 %).
  auto ctx = make_osmesa_context(1);
  SceneRenderer r(*ctx);
  r.set_rock(cells());
  const Camera cam = Camera::look_at(512, 512, 0.1, 20e-6, Eigen::Vector3d(0, -0.3, 0), Eigen::Vector3d::Zero(),
                                     Eigen::Vector3d::UnitZ());
  const Frame f = r.render_rock(cam, rest_pose(std::vector<int>(cells().site_m.size(), 0)), {});
  double n = 0, su = 0, sv = 0;
  for (int v = 0; v < f.id.rows; ++v)
    for (int u = 0; u < f.id.cols; ++u)
      if (f.id.at<std::uint16_t>(v, u) == 1) {
        ++n;
        su += u;
        sv += v;
      }
  const double d = 0.3, rr = cells().radius_m;
  const double r_px = cam.fx_px * rr / std::sqrt(d * d - rr * rr);  // tangent-cone radius on the image
  EXPECT_NEAR(n / (std::numbers::pi * r_px * r_px), 1.0, 0.01);
  EXPECT_NEAR(su / n, cam.cx_px, 0.25);
  EXPECT_NEAR(sv / n, cam.cy_px, 0.25);
}

}  // namespace

namespace {
TEST(Render_Scenery, ChamberMeshesCarryTheirMaterialsAndBadFilesAreRefused) {
  const auto meshes = load_scenery(std::string(CRUSHLAB_ASSETS_DIR) + "/meshes/chamber.obj", 1e-3, "scenery_file");
  ASSERT_GE(meshes.size(), 3u);  // one per material (assimp joins a material's objects)
  bool wall = false, frame = false;
  size_t triangles = 0;
  for (const auto& m : meshes) {
    EXPECT_EQ(m.triangles_m.size() % 3, 0u);
    triangles += m.triangles_m.size() / 3;
    if (std::abs(m.albedo.x() - 0.02f) < 1e-4f) wall = true;   // chamber_wall in chamber.mtl
    if (std::abs(m.albedo.x() - 0.25f) < 1e-4f) frame = true;  // frame_steel
  }
  EXPECT_TRUE(wall);
  EXPECT_TRUE(frame);
  EXPECT_EQ(triangles, 7u * 12u);  // back wall, floor, plate mount, four frame bars: boxes of 12 triangles
  EXPECT_THROW(load_scenery("/nonexistent/chamber.obj", 1e-3, "scenery_file"), InputError);
  const auto broken = std::filesystem::temp_directory_path() / "crushlab_broken_scenery.obj";
  { std::ofstream(broken) << "this is not a mesh\n\x01\x02\n"; }
  try {
    load_scenery(broken, 1e-3, "scenery_file");
    ADD_FAILURE() << "a broken mesh was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "scenery_file");
  }
  // A camera file naming a missing scenery file is refused with the key.
  const auto rig = std::filesystem::temp_directory_path() / "crushlab_rig_missing_scenery.yaml";
  { std::ofstream(rig) << "%YAML:1.0\n---\nimage_width: 64\nimage_height: 64\nfocal_length_m: 0.1\npixel_pitch_m: 2.0e-5\nscenery_file: \"nothere.obj\"\n"; }
  try {
    load_camera_rig(rig);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "scenery_file");
  }
}
}  // namespace
