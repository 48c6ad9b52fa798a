# sim/: the DEM core, in rooms that show the model (see sim/include/crushlab/sim.hpp).
# Knows nothing of render/, imaging/ or loop/.
add_library(crushlab_sim
  src/contact/material.cpp
  src/contact/hertz_mindlin.cpp
  src/contact/hertz_mindlin_vector.cpp
  src/engine/kick_vector.cpp
  src/engine/pairs_vector.cpp
  src/contact/contact_registry.cpp
  src/bond/effects.cpp
  src/bond/bond_registry.cpp
  src/bond/parallel_bond_vector.cpp
  src/wall/wall_contacts.cpp
  src/wall/mesh.cpp
  src/engine/neighbor_list.cpp
  src/engine/simulation.cpp src/engine/simulation_api.cpp
  src/engine/integrator.cpp
  src/engine/partition.cpp
  src/engine/rebuild.cpp
  src/engine/pair_forces.cpp
  src/engine/bonds.cpp
  src/engine/probes.cpp
  src/engine/timestep.cpp
  src/engine/bond_network.cpp
  src/engine/run.cpp
  src/engine/vtk.cpp
  src/particle/cohesive_particle.cpp
  src/particle/packing.cpp
  src/particle/pack_cache.cpp
  src/material/material_test_spec.cpp
  src/material/material_scenario.cpp
  src/material/material_test_run.cpp
  src/material/material_test_dynamic.cpp
  src/analysis/fragments.cpp src/analysis/end_state.cpp
  src/analysis/comminution.cpp
  src/campaign/campaign.cpp
  src/campaign/jobs.cpp
  src/campaign/plots.cpp
  src/campaign/compare.cpp
  src/scenario/scenario.cpp
  src/scenario/scenario_effects.cpp
  src/scenario/particle_bonds.cpp
)
target_include_directories(crushlab_sim PUBLIC include)
# The vector kernels (Google Highway's dynamic dispatch) include themselves once per target, by a
# path from sim/: compiled alone, without the precompiled headers.
target_include_directories(crushlab_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# One set of targets for both (vector_kernel_targets() lists it): AVX-512, AVX2 and the baseline; SSSE3 and
# SSE4 would add compile time for machines that have AVX2 anyway.
set_source_files_properties(src/contact/hertz_mindlin_vector.cpp src/bond/parallel_bond_vector.cpp src/engine/kick_vector.cpp src/engine/pairs_vector.cpp PROPERTIES
  SKIP_UNITY_BUILD_INCLUSION ON SKIP_PRECOMPILE_HEADERS ON COMPILE_DEFINITIONS "HWY_DISABLED_TARGETS=(HWY_SSSE3|HWY_SSE4)")
target_link_libraries(crushlab_sim
  PUBLIC crushlab_core Eigen3::Eigen nlohmann_json::nlohmann_json
         OpenMP::OpenMP_CXX  # public: the law kernels are templates compiled where a law is registered
  PRIVATE crushlab_warnings yaml-cpp assimp::assimp fmt::fmt hwy::hwy)
target_compile_definitions(crushlab_sim PUBLIC CRUSHLAB_VERSION="${PROJECT_VERSION}")
crushlab_pch(crushlab_sim <fmt/format.h>)
