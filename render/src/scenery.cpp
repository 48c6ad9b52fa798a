#include "crushlab/render/scenery.hpp"

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "crushlab/core/error.hpp"

namespace crushlab::render {

std::vector<SceneryMesh> load_scenery(const std::filesystem::path& file, double scale, const std::string& key) {
  if (!std::filesystem::is_regular_file(file)) throw InputError(file.string(), 0, key, "expected an existing mesh file");
  Assimp::Importer imp;
  const aiScene* sc = imp.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_PreTransformVertices);
  if (sc == nullptr || sc->mNumMeshes == 0)
    throw InputError(file.string(), 0, key, std::string("expected a mesh file assimp can read (") + (sc ? "no meshes" : imp.GetErrorString()) + ")");
  std::vector<SceneryMesh> out;
  for (unsigned i = 0; i < sc->mNumMeshes; ++i) {
    const aiMesh* m = sc->mMeshes[i];
    SceneryMesh s;
    s.name = m->mName.C_Str();
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      if (m->mFaces[f].mNumIndices != 3) continue;
      for (unsigned k = 0; k < 3; ++k) {
        const aiVector3D& v = m->mVertices[m->mFaces[f].mIndices[k]];
        s.triangles_m.emplace_back(static_cast<float>(scale * v.x), static_cast<float>(scale * v.y), static_cast<float>(scale * v.z));
      }
    }
    aiColor3D kd(0.5f, 0.5f, 0.5f);
    if (m->mMaterialIndex < sc->mNumMaterials) sc->mMaterials[m->mMaterialIndex]->Get(AI_MATKEY_COLOR_DIFFUSE, kd);
    s.albedo = Eigen::Vector3f(kd.r, kd.g, kd.b);
    if (!s.triangles_m.empty()) out.push_back(std::move(s));
  }
  if (out.empty()) throw InputError(file.string(), 0, key, "expected triangles in the mesh file");
  return out;
}

}  // namespace crushlab::render
