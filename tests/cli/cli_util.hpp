#pragma once
// The end-to-end tests' helpers: run the crushlab executable, fresh scratch folders, asset paths.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "../test_assets.hpp"

namespace e2e {

namespace fs = std::filesystem;


struct Result {
  int code;
  std::string output;
};

inline Result shell(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  const int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// The executable under test: the build's own, or CRUSHLAB_TEST_BIN (the sanitizer stage runs these
// tests against its ASan/UBSan executable without building them again).
inline std::string bin() {
  const char* other = std::getenv("CRUSHLAB_TEST_BIN");
  return other != nullptr && *other != '\0' ? std::string(other) : std::string(CRUSHLAB_BIN);
}

inline Result crushlab(const std::string& args) { return shell(bin() + " " + args); }

inline fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("crushlab_e2e_" + name);
  fs::remove_all(d);
  return d;
}

using test_assets::asset;  // ../test_assets.hpp


}  // namespace e2e
