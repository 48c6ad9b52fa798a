add_executable(crushlab_bench bench_main.cpp bench_sim.cpp bench_render.cpp bench_imaging.cpp bench_loop.cpp)
target_link_libraries(crushlab_bench PRIVATE crushlab_sim crushlab_render crushlab_imaging crushlab_loop crushlab_warnings benchmark::benchmark fmt::fmt)
target_compile_definitions(crushlab_bench PRIVATE CRUSHLAB_ASSETS_DIR="${CRUSHLAB_ASSETS_DIR}")
set_target_properties(crushlab_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
