add_library(crushlab_sim
  src/error.cpp
  src/scenario.cpp
  src/material.cpp
  src/hertz_mindlin.cpp
  src/cohesive_particle.cpp
  src/fragments.cpp
  src/campaign.cpp
  src/vtk.cpp
  src/mesh.cpp
  src/neighbor_list.cpp
  src/simulation.cpp
  src/timestep.cpp
  src/run.cpp
  src/io.cpp
  src/rigid_settle.cpp
  src/effects.cpp
  src/comminution.cpp
)
target_include_directories(crushlab_sim PUBLIC include)
target_link_libraries(crushlab_sim
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE crushlab_warnings yaml-cpp assimp::assimp fmt::fmt OpenMP::OpenMP_CXX)
target_compile_definitions(crushlab_sim PUBLIC CRUSHLAB_VERSION="${PROJECT_VERSION}")
