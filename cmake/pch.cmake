# Precompiled headers (build time only; the code is the same with CRUSHLAB_PCH=OFF). Nearly every
# translation unit reaches Eigen, yaml-cpp and nlohmann/json through core's settings reader, the command
# line CLI11 and the tests GoogleTest: parsed once per target instead of once per file. A target's
# headers are those it links (an include path it lacks would fail its build).
option(CRUSHLAB_PCH "Precompile the heavy third-party headers of each target" ON)

# crushlab_pch(TARGET [HEADER ...]): the common set plus the target's own extra headers.
function(crushlab_pch target)
  if(NOT CRUSHLAB_PCH)
    return()
  endif()
  target_precompile_headers(${target} PRIVATE
    <algorithm> <cmath> <filesystem> <map> <string> <vector> <functional> <optional>
    <Eigen/Dense> <nlohmann/json.hpp> <yaml-cpp/yaml.h> ${ARGN})
endfunction()
