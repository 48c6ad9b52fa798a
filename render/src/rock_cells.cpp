#include "crushlab/render/rock_cells.hpp"

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>
#include <Eigen/Geometry>
#include <voro++/voro++.hh>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

#include "crushlab/core/error.hpp"

namespace crushlab::render {

namespace {

constexpr int kSkin = -10;  // voro++ neighbour id of the faces cut by the sphere's tangent planes

std::vector<Eigen::Vector3d> fibonacci_directions(int n) {
  std::vector<Eigen::Vector3d> d;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / n, s = std::sqrt(std::max(0.0, 1.0 - z * z));
    d.emplace_back(s * std::cos(golden * k), s * std::sin(golden * k), z);
  }
  return d;
}

}  // namespace

RockCells build_rock_cells(const std::vector<Eigen::Vector3d>& c, const std::vector<double>& r, double radius_m,
                           double skin_facet_m) {
  if (c.empty() || c.size() != r.size()) throw std::invalid_argument("build_rock_cells: mismatched sphere lists");
  if (!(radius_m > 0.0) || !(skin_facet_m > 0.0)) throw std::invalid_argument("build_rock_cells: radius and facet size must be > 0");
  RockCells out;
  out.radius_m = radius_m;
  out.site_m = c;
  out.volume_m3.assign(c.size(), 0.0);
  double reach = radius_m;
  for (size_t i = 0; i < c.size(); ++i) reach = std::max(reach, c[i].norm() + r[i]);
  reach *= 1.05;
  const int blocks = std::max(1, static_cast<int>(std::cbrt(static_cast<double>(c.size()) / 5.0)));
  voro::container_poly con(-reach, reach, -reach, reach, -reach, reach, blocks, blocks, blocks, false, false, false, 8);
  for (size_t i = 0; i < c.size(); ++i) con.put(static_cast<int>(i), c[i].x(), c[i].y(), c[i].z(), r[i]);
  const int n_dirs = std::max(64, static_cast<int>(std::ceil(4.0 * std::numbers::pi * radius_m * radius_m / (skin_facet_m * skin_facet_m))));
  const std::vector<Eigen::Vector3d> dirs = fibonacci_directions(n_dirs);

  struct CellFaces {
    std::vector<double> vertices;  // absolute (body frame)
    std::vector<int> face_vertices, neighbours;
    std::vector<double> normals;
  };
  std::vector<CellFaces> cells(c.size());
  voro::voronoicell_neighbor cell;
  voro::c_loop_all loop(con);
  if (loop.start()) do {
      if (!con.compute_cell(cell, loop)) continue;
      const int id = loop.pid();
      double px, py, pz;
      loop.pos(px, py, pz);
      const Eigen::Vector3d p(px, py, pz);
      const double rmax = std::sqrt(cell.max_radius_squared());
      if (p.norm() + rmax > radius_m) {
        for (const auto& n : dirs) {
          const double d = radius_m - p.dot(n);  // plane x.n <= R, relative to the site
          if (d <= 1e-12 || d >= rmax) continue;  // site outside, or plane misses the cell
          // voro++ keeps r.v < rsq / 2: v = 2 d n, rsq = 4 d^2 puts the plane at r.n = d.
          if (!cell.nplane(2.0 * d * n.x(), 2.0 * d * n.y(), 2.0 * d * n.z(), 4.0 * d * d, kSkin)) break;
        }
      }
      CellFaces& f = cells[id];
      cell.vertices(px, py, pz, f.vertices);
      cell.face_vertices(f.face_vertices);
      cell.neighbors(f.neighbours);
      cell.normals(f.normals);
      out.volume_m3[id] = cell.volume();
    } while (loop.inc());

  for (size_t id = 0; id < cells.size(); ++id) {
    const CellFaces& f = cells[id];
    size_t at = 0;
    for (size_t face = 0; face < f.neighbours.size(); ++face) {
      const int nv = f.face_vertices[at];
      const int nb = f.neighbours[face];
      const Eigen::Vector3d outward(f.normals[3 * face], f.normals[3 * face + 1], f.normals[3 * face + 2]);
      RockCells::Face rf;
      rf.cell = static_cast<int>(id);
      rf.neighbour = nb >= 0 ? nb : -1;
      const bool skin = nb < 0;
      const auto first_vertex = static_cast<std::uint32_t>(out.position_m.size());
      for (int k = 0; k < nv; ++k) {
        const int vi = f.face_vertices[at + 1 + k];
        const Eigen::Vector3d v(f.vertices[3 * vi], f.vertices[3 * vi + 1], f.vertices[3 * vi + 2]);
        out.position_m.push_back(v.cast<float>());
        out.normal.push_back((skin ? v.normalized() : outward).cast<float>());
        out.vertex_cell.push_back(static_cast<std::uint32_t>(id));
      }
      rf.first_index = static_cast<std::uint32_t>(out.indices.size());
      for (int k = 1; k + 1 < nv; ++k) {  // fan, turned counter-clockwise seen from outside
        std::uint32_t a = first_vertex, b = first_vertex + k, d = first_vertex + k + 1;
        const Eigen::Vector3f n = (out.position_m[b] - out.position_m[a]).cross(out.position_m[d] - out.position_m[a]);
        if (n.cast<double>().dot(outward) < 0.0) std::swap(b, d);
        out.indices.insert(out.indices.end(), {a, b, d});
      }
      rf.index_count = static_cast<std::uint32_t>(out.indices.size()) - rf.first_index;
      if (rf.index_count > 0) out.faces.push_back(rf);
      at += static_cast<size_t>(nv) + 1;
    }
  }
  return out;
}

Eigen::Matrix3d fragment_rotation(const std::vector<Eigen::Vector3d>& body, const std::vector<Eigen::Vector3d>& now,
                                  const std::vector<int>& members) {
  if (members.size() < 3) return Eigen::Matrix3d::Identity();
  Eigen::Matrix3Xd a(3, members.size()), b(3, members.size());
  for (size_t k = 0; k < members.size(); ++k) {
    a.col(static_cast<long>(k)) = body[members[k]];
    b.col(static_cast<long>(k)) = now[members[k]];
  }
  return Eigen::umeyama(a, b, false).topLeftCorner<3, 3>();
}

RockPose fragment_pose(const std::vector<Eigen::Vector3d>& body, const std::vector<Eigen::Vector3d>& now,
                       const std::vector<std::vector<int>>& fragments, const std::vector<std::uint16_t>& mask_ids) {
  RockPose p;
  const size_t n = body.size();
  p.rotation.resize(n);
  p.translation_m.resize(n);
  p.group.assign(n, -1);
  p.mask_id.assign(n, 0);
  for (size_t g = 0; g < fragments.size(); ++g) {
    const Eigen::Matrix3d rot = fragment_rotation(body, now, fragments[g]);
    for (int i : fragments[g]) {
      p.rotation[i] = rot.cast<float>();
      p.translation_m[i] = (now[i] - rot * body[i]).cast<float>();
      p.group[i] = static_cast<int>(g);
      if (!mask_ids.empty()) p.mask_id[i] = mask_ids[g];
    }
  }
  return p;
}

std::vector<FragmentMesh> fragment_meshes(const RockCells& cells, const RockPose& pose) {
  std::map<int, FragmentMesh> by_group;
  for (const auto& f : cells.faces) {
    const int g = pose.group[f.cell];
    if (g < 0) continue;  // hidden
    if (f.neighbour >= 0 && pose.group[f.neighbour] == g) continue;  // inside the fragment
    FragmentMesh& m = by_group[g];
    m.group = g;
    for (std::uint32_t k = 0; k < f.index_count; ++k) {
      const std::uint32_t v = cells.indices[f.first_index + k];
      m.vertices_m.push_back(pose.rotation[f.cell] * cells.position_m[v] + pose.translation_m[f.cell]);
    }
  }
  std::vector<FragmentMesh> out;
  for (auto& [g, m] : by_group) out.push_back(std::move(m));
  return out;
}

double enclosed_volume(const std::vector<Eigen::Vector3f>& tv) {
  double v = 0.0;
  for (size_t k = 0; k + 2 < tv.size(); k += 3)
    v += tv[k].cast<double>().dot(tv[k + 1].cast<double>().cross(tv[k + 2].cast<double>())) / 6.0;
  return v;
}

std::string mesh_extension(const std::string& format) {
  if (format == "obj") return ".obj";
  if (format == "ply") return ".ply";
  if (format == "gltf") return ".glb";
  throw InputError("--export-meshes", 0, "", "expected obj, ply or gltf, got '" + format + "'");
}

void export_fragment_meshes(const std::vector<FragmentMesh>& meshes, const std::vector<int>& ids,
                            const std::filesystem::path& file, const std::string& format) {
  const std::string ext = mesh_extension(format);
  const std::string assimp_id = format == "obj" ? "objnomtl" : format == "ply" ? "ply" : "glb2";
  aiScene scene;  // owns what is attached to it (freed by its destructor)
  scene.mRootNode = new aiNode("fragments");
  scene.mNumMaterials = 1;
  scene.mMaterials = new aiMaterial*[1]{new aiMaterial()};
  scene.mNumMeshes = static_cast<unsigned>(meshes.size());
  scene.mMeshes = new aiMesh*[meshes.size()];
  scene.mRootNode->mNumMeshes = scene.mNumMeshes;
  scene.mRootNode->mMeshes = new unsigned[meshes.size()];
  for (size_t i = 0; i < meshes.size(); ++i) {
    auto* m = new aiMesh();
    scene.mMeshes[i] = m;
    scene.mRootNode->mMeshes[i] = static_cast<unsigned>(i);
    m->mName = aiString("fragment_" + std::to_string(i < ids.size() ? ids[i] : meshes[i].group));
    m->mMaterialIndex = 0;
    m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    const auto& tv = meshes[i].vertices_m;
    m->mNumVertices = static_cast<unsigned>(tv.size());
    m->mVertices = new aiVector3D[tv.size()];
    m->mNormals = new aiVector3D[tv.size()];
    m->mNumFaces = static_cast<unsigned>(tv.size() / 3);
    m->mFaces = new aiFace[m->mNumFaces];
    for (unsigned t = 0; t < m->mNumFaces; ++t) {
      const Eigen::Vector3f n = (tv[3 * t + 1] - tv[3 * t]).cross(tv[3 * t + 2] - tv[3 * t]).normalized();
      aiFace& face = m->mFaces[t];
      face.mNumIndices = 3;
      face.mIndices = new unsigned[3];
      for (unsigned k = 0; k < 3; ++k) {
        const Eigen::Vector3f& v = tv[3 * t + k];
        m->mVertices[3 * t + k] = aiVector3D(v.x(), v.y(), v.z());
        m->mNormals[3 * t + k] = aiVector3D(n.x(), n.y(), n.z());
        face.mIndices[k] = 3 * t + k;
      }
    }
  }
  const std::filesystem::path tmp = file.string() + ".tmp" + ext;
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, assimp_id, tmp.string()) != AI_SUCCESS)
    throw std::runtime_error("cannot export " + file.string() + ": " + exporter.GetErrorString());
  std::filesystem::rename(tmp, file);
}

}  // namespace crushlab::render
