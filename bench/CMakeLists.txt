add_executable(crushlab_bench bench_main.cpp bench_sim.cpp bench_render.cpp bench_imaging.cpp bench_loop.cpp)
target_link_libraries(crushlab_bench PRIVATE crushlab_sim crushlab_render crushlab_imaging crushlab_loop crushlab_warnings benchmark::benchmark fmt::fmt)
target_compile_definitions(crushlab_bench PRIVATE CRUSHLAB_ASSETS_DIR="${CRUSHLAB_ASSETS_DIR}"
  CRUSHLAB_IDENTIFY_FIXTURES="${CMAKE_SOURCE_DIR}/tests/loop/identify_fixtures")
set_target_properties(crushlab_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
crushlab_pch(crushlab_bench <fmt/format.h> <benchmark/benchmark.h>)

# Every benchmark once at its smallest size (bench_common.hpp): the test command fails when a benchmark
# breaks. Speed is not checked. Here, not in tests/, because the target must exist when the test is added.
if(CRUSHLAB_BUILD_TESTS)
  add_test(NAME Bench_Smoke COMMAND crushlab_bench --smoke)
  set_tests_properties(Bench_Smoke PROPERTIES LABELS bench COST 25 TIMEOUT 1200 RESOURCE_LOCK identify_shots)
endif()
