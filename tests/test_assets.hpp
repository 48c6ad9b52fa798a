#pragma once
// The path of a shipped asset for every test program (CRUSHLAB_ASSETS_DIR, set by tests/CMakeLists.txt).
#include <string>

namespace test_assets {

inline std::string asset(const std::string& rel) {
  std::string path(CRUSHLAB_ASSETS_DIR);  // appended, not `+ "/" +`: GCC 12 warns -Warray-bounds on it at -O1, a false positive
  path += '/';
  path += rel;
  return path;
}

}  // namespace test_assets
