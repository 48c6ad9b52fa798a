# Build time only: precompiled headers and unity builds.
#
# Precompiled headers (the code is the same with CRUSHLAB_PCH=OFF). Nearly every
# translation unit reaches Eigen, yaml-cpp and nlohmann/json through core's settings reader, the command
# line CLI11 and the tests GoogleTest: parsed once per target instead of once per file. A target's
# headers are those it links (an include path it lacks would fail its build).
option(CRUSHLAB_PCH "Precompile the heavy third-party headers of each target" ON)

# Unity builds: each target's sources compiled eight to a translation unit, so the heavy headers are
# parsed and their inline functions compiled an eighth as often (a clean Release build 6.6 -> ~4 min on
# 2 cores). File-scope names in anonymous namespaces must then differ between a target's files;
# CRUSHLAB_UNITY_BUILD=OFF compiles each file alone (quicker after a one-file edit).
option(CRUSHLAB_UNITY_BUILD "Compile each target's sources eight to a translation unit" ON)
if(CRUSHLAB_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

# crushlab_pch(TARGET [HEADER ...]): the common set plus the target's own extra headers.
function(crushlab_pch target)
  if(NOT CRUSHLAB_PCH)
    return()
  endif()
  target_precompile_headers(${target} PRIVATE
    <algorithm> <cmath> <filesystem> <map> <string> <vector> <functional> <optional>
    <Eigen/Dense> <nlohmann/json.hpp> <yaml-cpp/yaml.h> ${ARGN})
endfunction()
