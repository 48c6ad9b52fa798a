add_executable(crushlab main.cpp common.cpp commands.cpp
  cmd_run.cpp cmd_campaign.cpp cmd_render.cpp cmd_calibrate.cpp cmd_size.cpp cmd_validate.cpp cmd_compare.cpp cmd_score.cpp cmd_loop.cpp cmd_synth_lab.cpp cmd_effects.cpp cmd_material_test.cpp)
target_link_libraries(crushlab PRIVATE crushlab_sim crushlab_render crushlab_imaging crushlab_lab crushlab_loop crushlab_warnings CLI11::CLI11 fmt::fmt OpenMP::OpenMP_CXX)
target_compile_definitions(crushlab PRIVATE CRUSHLAB_ASSETS_DIR="${CRUSHLAB_ASSETS_DIR}")
set_target_properties(crushlab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
crushlab_pch(crushlab <fmt/format.h> <CLI/CLI.hpp>)

# Campaigns across machines: OpenMPI when present (Debian libopenmpi-dev); the executable still runs
# without mpirun.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  target_link_libraries(crushlab PRIVATE MPI::MPI_CXX)
  target_compile_definitions(crushlab PRIVATE CRUSHLAB_WITH_MPI)
endif()
