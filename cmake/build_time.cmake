# Build time only: unity builds, and precompiled headers where they pay.
#
# Unity builds: each target's sources compiled eight to a translation unit, so the heavy headers are
# parsed and their inline functions compiled an eighth as often (a clean Release build 6.6 -> ~4 min on
# 2 cores). File-scope names in anonymous namespaces must then differ between a target's files;
# CRUSHLAB_UNITY_BUILD=OFF compiles each file alone (quicker after a one-file edit).
option(CRUSHLAB_UNITY_BUILD "Compile each target's sources eight to a translation unit" ON)
if(CRUSHLAB_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

# Precompiled headers (the code is the same either way): nearly every translation unit reaches Eigen,
# yaml-cpp and nlohmann/json through core's settings reader, the command line CLI11 and the tests
# GoogleTest. With unity builds a target has one to five translation units, and its header costs more
# than it saves: 7-9 s to precompile per target against 1-2 s saved per unit, and a clean Release build
# takes 245 s with them, 202 s without; the sanitizer build 270 s and 228 s (AMD EPYC VM, 2 cores, one
# after the other, 2026-12-25). So they are on by default only without unity builds (one file a unit).
# A target's headers are those it links (an include path it lacks would fail its build).
if(CRUSHLAB_UNITY_BUILD)
  set(crushlab_pch_default OFF)
else()
  set(crushlab_pch_default ON)
endif()
option(CRUSHLAB_PCH "Precompile the heavy third-party headers of each target (default: on without unity builds)" ${crushlab_pch_default})

# crushlab_pch(TARGET [HEADER ...]): the common set plus the target's own extra headers.
function(crushlab_pch target)
  if(NOT CRUSHLAB_PCH)
    return()
  endif()
  target_precompile_headers(${target} PRIVATE
    <algorithm> <cmath> <filesystem> <map> <string> <vector> <functional> <optional>
    <Eigen/Dense> <nlohmann/json.hpp> <yaml-cpp/yaml.h> ${ARGN})
endfunction()
