#pragma once
// core: the one reader of settings files (scenario, campaign, camera rig, sizing, loop settings,
// measured data). Every value is typed and checked; every mapping lists the keys it allows, and an
// unknown key is refused with that list; every message names the file, the line and the dotted key
// (crushlab::InputError). Overridden keys (--set) are reported as "--set".
#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "crushlab/core/error.hpp"

namespace crushlab::core {

using Pred = std::function<bool(double)>;

// Parses a YAML file; a missing file or invalid YAML is an InputError naming it (`what`: "scenario file", ...).
YAML::Node load_yaml_file(const std::filesystem::path& file, const std::string& what);
// The same from text (tests); `name` stands for the file in messages.
YAML::Node load_yaml_text(const std::string& text, const std::string& name);

// For settings files another parser reads (OpenCV FileStorage: camera files and rigs, sizing and
// sweep files): refuses any key of `present` outside `allowed`, naming the file, the key's line
// (found in the file's text) and the allowed list.
void refuse_unknown_keys(const std::filesystem::path& file, const std::vector<std::string>& present,
                         const std::vector<std::string>& allowed);
// The 1-based line where `key:` first starts a line of the file (leading blanks allowed), or 0.
int line_of_key(const std::filesystem::path& file, const std::string& key);

class SettingsReader {
 public:
  explicit SettingsReader(std::string file, std::set<std::string> overridden = {})
      : file_(std::move(file)), overridden_(std::move(overridden)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& path, const std::string& expected) const;
  static std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

  void require_map(const YAML::Node& n, const std::string& path) const;
  // Refuses keys outside `allowed`, naming them all.
  void keys(const YAML::Node& map, const std::string& path, std::initializer_list<const char*> allowed) const;
  void keys(const YAML::Node& map, const std::string& path, const std::vector<std::string>& allowed) const;

  YAML::Node child(const YAML::Node& map, const std::string& path, const char* key, bool required) const;
  // A number passing `ok` (nullptr: any finite number); `expectation` completes "expected a number ...".
  double number(const YAML::Node& n, const std::string& path, const Pred& ok, const char* expectation) const;
  double number(const YAML::Node& map, const std::string& path, const char* key, std::optional<double> def, const Pred& ok,
                const char* expectation) const;
  std::vector<double> numbers(const YAML::Node& n, const std::string& path, const Pred& ok, const char* expectation) const;
  long long integer(const YAML::Node& map, const std::string& path, const char* key, std::optional<long long> def, long long lo,
                    long long hi) const;
  std::string text(const YAML::Node& map, const std::string& path, const char* key, std::optional<std::string> def) const;
  bool flag(const YAML::Node& map, const std::string& path, const char* key, bool def) const;
  Eigen::Vector3d vec3(const YAML::Node& map, const std::string& path, const char* key, std::optional<Eigen::Vector3d> def) const;
  YAML::Node sequence(const YAML::Node& map, const std::string& path, const char* key) const;

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::set<std::string> overridden_;
};

inline const Pred kPositive = [](double v) { return v > 0.0; };
inline const Pred kNonNegative = [](double v) { return v >= 0.0; };

}  // namespace crushlab::core
