#pragma once
// The chamber's scenery for the flight camera (back wall, floor, plate mount, window frame): meshes
// with materials read through assimp (any format it reads; OBJ + MTL in assets/meshes/chamber.*),
// each mesh with its material's diffuse colour. Drawn with id 0 (background) in the mask.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace crushlab::render {

struct SceneryMesh {
  std::string name;
  std::vector<Eigen::Vector3f> triangles_m;  // three vertices per triangle, world frame (m)
  Eigen::Vector3f albedo = Eigen::Vector3f(0.5f, 0.5f, 0.5f);
};

// Throws InputError naming the file (and `key`, the camera file's key that named it) when the file is
// missing, unreadable or holds no triangles.
std::vector<SceneryMesh> load_scenery(const std::filesystem::path& file, double scale, const std::string& key);

}  // namespace crushlab::render
