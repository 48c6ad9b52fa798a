find_package(GTest REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)  # test images (e2e, fuzz)
find_package(ZLIB REQUIRED)  # the image-file tests write PNG chunks with their CRCs
include(GoogleTest)

# The test programs' own code at -O1 in Release: the work they check runs in the libraries (-O3); their
# own code, compiled at -O3, cost a quarter more of the build (the same results: no -ffast-math either way).
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O1)
endif()
# COST: ctest -j starts the costliest tests first; a clean clone has no timings of its own
# (Testing/Temporary/CTestCostData.txt), so the programs of long tests (e2e, fuzz, identify, the bench
# smoke) state a typical cost and those no longer start last with one core idle behind them; the rest,
# under a second each, keep the default 0.

# Unit tests (one class against closed form; also run under ASan/UBSan in CI).
add_executable(crushlab_unit_tests
  sim/test_scenario.cpp
  sim/test_hertz_mindlin.cpp
  sim/test_pair_kernel_vector.cpp
  sim/test_bond_kernel_vector.cpp
  sim/test_kick_vector.cpp
  sim/test_mesh.cpp
  sim/test_neighbor_list.cpp
  render/test_rigid_settle.cpp
  render/test_pile_settle.cpp
  core/test_core.cpp
  core/test_coco_rle.cpp
)
target_link_libraries(crushlab_unit_tests PRIVATE crushlab_sim crushlab_render crushlab_warnings GTest::gtest_main assimp::assimp fmt::fmt
                      hwy::hwy)  # the vector kernels checked on every target
crushlab_pch(crushlab_unit_tests <gtest/gtest.h>)
target_compile_definitions(crushlab_unit_tests PRIVATE CRUSHLAB_ASSETS_DIR="${CRUSHLAB_ASSETS_DIR}")
# The engine's private vector loops (sim/src/engine/kick_vector.hpp), tested in closed form.
target_include_directories(crushlab_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/sim)
gtest_discover_tests(crushlab_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Verification tests (scenarios in assets/verification against analytic results).
add_executable(crushlab_verification_tests
  sim/test_verification.cpp
  sim/test_chung_ooi.cpp
  sim/test_time_step.cpp
  sim/test_golden.cpp
  sim/test_parallel_bond.cpp
  sim/test_cohesive_particle.cpp
  sim/test_effects.cpp
  sim/test_law_registries.cpp
  sim/test_material_test.cpp
  sim/test_rock_bonds.cpp
  sim/test_rolling_friction_cdt.cpp
  sim/test_wall_contacts.cpp
  sim/test_end_state.cpp
)
target_link_libraries(crushlab_verification_tests PRIVATE crushlab_sim crushlab_warnings GTest::gtest_main fmt::fmt)
crushlab_pch(crushlab_verification_tests <gtest/gtest.h>)
target_compile_definitions(crushlab_verification_tests PRIVATE CRUSHLAB_ASSETS_DIR="${CRUSHLAB_ASSETS_DIR}"
  CRUSHLAB_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
gtest_discover_tests(crushlab_verification_tests PROPERTIES LABELS verification DISCOVERY_TIMEOUT 60)

# End-to-end: the CLI on small scenarios, files checked.
add_executable(crushlab_e2e_tests cli/test_cli.cpp cli/test_cli_render_imaging.cpp cli/test_cli_inputs.cpp)
target_link_libraries(crushlab_e2e_tests PRIVATE crushlab_warnings GTest::gtest_main nlohmann_json::nlohmann_json ${OpenCV_LIBS})
if(CRUSHLAB_PCH)  # no Eigen or yaml-cpp here: the executable is tested from outside
  target_precompile_headers(crushlab_e2e_tests PRIVATE <gtest/gtest.h> <nlohmann/json.hpp> <filesystem> <string> <vector>)
endif()
target_include_directories(crushlab_e2e_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(crushlab_e2e_tests PRIVATE CRUSHLAB_ASSETS_DIR="${CRUSHLAB_ASSETS_DIR}"
  CRUSHLAB_BIN="$<TARGET_FILE:crushlab>")
add_dependencies(crushlab_e2e_tests crushlab)
gtest_discover_tests(crushlab_e2e_tests PROPERTIES LABELS e2e COST 10 DISCOVERY_TIMEOUT 60)

# Fuzzing: seeded mutations of every input kind, each read or refused in one line (also in the sanitizer stage).
add_executable(crushlab_fuzz_tests fuzz/test_fuzz.cpp fuzz/fuzz_mutate.cpp)
target_link_libraries(crushlab_fuzz_tests PRIVATE crushlab_loop crushlab_lab crushlab_warnings GTest::gtest_main)
crushlab_pch(crushlab_fuzz_tests <gtest/gtest.h>)
target_compile_definitions(crushlab_fuzz_tests PRIVATE CRUSHLAB_ASSETS_DIR="${CRUSHLAB_ASSETS_DIR}" CRUSHLAB_BIN="$<TARGET_FILE:crushlab>")
add_dependencies(crushlab_fuzz_tests crushlab)
gtest_discover_tests(crushlab_fuzz_tests PROPERTIES LABELS fuzz COST 40 TIMEOUT 600 DISCOVERY_TIMEOUT 60)

# Renderer (OSMesa/llvmpipe; not in the sanitizer stage: Mesa's own allocations are not ours).
add_executable(crushlab_render_tests render/test_render.cpp render/test_sensor.cpp render/test_rock.cpp)
target_link_libraries(crushlab_render_tests PRIVATE crushlab_render crushlab_warnings GTest::gtest_main ${OpenCV_LIBS} assimp::assimp)
crushlab_pch(crushlab_render_tests <gtest/gtest.h> <opencv2/core.hpp>)
target_compile_definitions(crushlab_render_tests PRIVATE CRUSHLAB_ASSETS_DIR="${CRUSHLAB_ASSETS_DIR}")
gtest_discover_tests(crushlab_render_tests PROPERTIES LABELS render DISCOVERY_TIMEOUT 60)

# Imaging against closed form and real photos (OpenCV's chessboards, scikit-image's coins).
add_executable(crushlab_imaging_tests imaging/test_imaging.cpp imaging/test_image_file.cpp lab/test_score.cpp imaging/test_split_touching.cpp imaging/test_lab_psd.cpp)
target_link_libraries(crushlab_imaging_tests PRIVATE crushlab_imaging crushlab_lab crushlab_warnings GTest::gtest_main ${OpenCV_LIBS} ZLIB::ZLIB)
crushlab_pch(crushlab_imaging_tests <gtest/gtest.h> <opencv2/core.hpp>)
target_compile_definitions(crushlab_imaging_tests PRIVATE CRUSHLAB_ASSETS_DIR="${CRUSHLAB_ASSETS_DIR}" CRUSHLAB_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(crushlab_imaging_tests PROPERTIES LABELS imaging DISCOVERY_TIMEOUT 60)

# loop/: measured data and the measurement chain's effects.
add_executable(crushlab_loop_tests loop/test_loop.cpp loop/test_select.cpp loop/test_emulator.cpp loop/test_floors.cpp)
target_link_libraries(crushlab_loop_tests PRIVATE crushlab_loop crushlab_warnings GTest::gtest_main Eigen3::Eigen)
crushlab_pch(crushlab_loop_tests <gtest/gtest.h>)
target_include_directories(crushlab_loop_tests PRIVATE ${CMAKE_SOURCE_DIR}/loop/src)  # the selection's private header
target_compile_definitions(crushlab_loop_tests PRIVATE CRUSHLAB_ASSETS_DIR="${CRUSHLAB_ASSETS_DIR}")
gtest_discover_tests(crushlab_loop_tests PROPERTIES LABELS loop DISCOVERY_TIMEOUT 60)

# The loop on synth-lab data with hidden effects (quick sizes; a shared run cache in the build tree).
add_executable(crushlab_identify_tests loop/test_identify.cpp)
target_link_libraries(crushlab_identify_tests PRIVATE crushlab_loop crushlab_warnings GTest::gtest_main)
crushlab_pch(crushlab_identify_tests <gtest/gtest.h>)
target_compile_definitions(crushlab_identify_tests PRIVATE CRUSHLAB_ASSETS_DIR="${CRUSHLAB_ASSETS_DIR}"
                           CRUSHLAB_TEST_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/identify"
                           CRUSHLAB_IDENTIFY_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/loop/identify_fixtures")
# The identify cases read the lab's data sets and the model's runs from tests/loop/identify_fixtures
# (committed; made again by scripts/regenerate_fixtures.sh): the `none` case seeds the shared run cache
# (a ctest fixture; a sample of the runs simulated again and compared), the size case the runs the case
# with comminution added reuses.
function(crushlab_identify_test test timeout)
  add_test(NAME ${test} COMMAND crushlab_identify_tests --gtest_filter=${test})
  set_tests_properties(${test} PROPERTIES LABELS identify TIMEOUT ${timeout} COST 10 ${ARGN})
endfunction()
# COST: the fixture starts first (every identify case waits for it).
crushlab_identify_test(Loop_Identify.AnswersNoneWithoutAHiddenEffect 1800 FIXTURES_SETUP identify_caches COST 1000)
crushlab_identify_test(Loop_Identify.VelocityBiasWithItsClosedFormInterval 600 FIXTURES_REQUIRED identify_caches)
foreach(case fines_lost comminution velocity_bias_fines_lost)
  crushlab_identify_test(HiddenEffects/Loop_IdentifyOne.NamesTheHiddenEffectAndFitsIt/${case} 600 FIXTURES_REQUIRED identify_caches)
endforeach()
crushlab_identify_test(HiddenEffects/Loop_IdentifyOne.NamesTheHiddenEffectAndFitsIt/size_strength_1 1800 FIXTURES_REQUIRED identify_caches FIXTURES_SETUP identify_size)
crushlab_identify_test(HiddenEffects/Loop_IdentifyOne.NamesTheHiddenEffectAndFitsIt/size_strength_1_comminution 600)
set_property(TEST HiddenEffects/Loop_IdentifyOne.NamesTheHiddenEffectAndFitsIt/size_strength_1_comminution PROPERTY FIXTURES_REQUIRED identify_caches identify_size)
crushlab_identify_test(Loop_Identify.AnswersUnexplainedOrPartialForAnEffectOutsideTheLibrary 1800 FIXTURES_REQUIRED identify_caches)
# The cases that render and size new shots when regenerating use both cores each: one at a time.
crushlab_identify_test(HiddenEffects/Loop_IdentifyOne.NamesTheHiddenEffectAndFitsIt/interaction_range_0_2 1800 FIXTURES_REQUIRED identify_caches)
crushlab_identify_test(HiddenEffects/Loop_IdentifyOne.NamesTheHiddenEffectAndFitsIt/material_scale_1_5 1800 FIXTURES_REQUIRED identify_caches)
set_property(TEST HiddenEffects/Loop_IdentifyOne.NamesTheHiddenEffectAndFitsIt/size_strength_1 Loop_Identify.AnswersUnexplainedOrPartialForAnEffectOutsideTheLibrary
             HiddenEffects/Loop_IdentifyOne.NamesTheHiddenEffectAndFitsIt/interaction_range_0_2
             HiddenEffects/Loop_IdentifyOne.NamesTheHiddenEffectAndFitsIt/material_scale_1_5
             PROPERTY RESOURCE_LOCK identify_shots)

# The tiles of the manual gravel count (imaging/gravel_count/README.md): a tool, not a test.
add_executable(crushlab_count_tiles imaging/gravel_count/make_tiles.cpp)
target_link_libraries(crushlab_count_tiles PRIVATE crushlab_warnings ${OpenCV_LIBS})

