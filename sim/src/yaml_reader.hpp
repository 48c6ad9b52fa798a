#pragma once
// Typed reading of YAML with messages naming file, line and dotted key (scenario and campaign files).
// Private to sim/.
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <optional>
#include <set>
#include <string>

#include "crushlab/sim/error.hpp"

namespace crushlab::sim::detail {

using Pred = std::function<bool(double)>;

// Reads typed values from YAML with messages that name file, line and dotted key.
class Reader {
 public:
  Reader(std::string file, std::set<std::string> overridden)
      : file_(std::move(file)), overridden_(std::move(overridden)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& path, const std::string& expected) const {
    for (const auto& o : overridden_)
      if (path == o || path.rfind(o + ".", 0) == 0) throw InputError("--set", 0, path, expected);
    int line = 0;
    if (at.IsDefined() && !at.Mark().is_null()) line = at.Mark().line + 1;
    throw InputError(file_, line, path, expected);
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  void require_map(const YAML::Node& n, const std::string& path) const {
    if (!n.IsMap()) fail(n, path.empty() ? "(top level)" : path, "expected a mapping of keys");
  }

  // Refuses keys outside `allowed`.
  void keys(const YAML::Node& map, const std::string& path, std::initializer_list<const char*> allowed) const {
    require_map(map, path);
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      bool ok = false;
      for (const char* a : allowed) ok = ok || k == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(kv.first, join(path, k), fmt::format("unknown key; expected one of: {}", list));
      }
    }
  }

  YAML::Node child(const YAML::Node& map, const std::string& path, const char* key, bool required) const {
    YAML::Node n = map[key];
    if (required && (!n.IsDefined() || n.IsNull())) fail(map, join(path, key), "required key is missing");
    return n;
  }

  double number(const YAML::Node& n, const std::string& path, const Pred& ok, const char* expectation) const {
    if (!n.IsScalar()) fail(n, path, fmt::format("expected a number {}", expectation));
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, path, fmt::format("expected a number {}, got '{}'", expectation, n.Scalar()));
    }
    if (!std::isfinite(v) || (ok && !ok(v)))
      fail(n, path, fmt::format("expected a number {}, got {}", expectation, n.Scalar()));
    return v;
  }

  double number(const YAML::Node& map, const std::string& path, const char* key, std::optional<double> def,
                const Pred& ok, const char* expectation) const {
    YAML::Node n = child(map, path, key, !def.has_value());
    if (!n.IsDefined() || n.IsNull()) return *def;
    return number(n, join(path, key), ok, expectation);
  }

  long long integer(const YAML::Node& map, const std::string& path, const char* key, std::optional<long long> def,
                    long long lo, long long hi) const {
    YAML::Node n = child(map, path, key, !def.has_value());
    if (!n.IsDefined() || n.IsNull()) return *def;
    const std::string p = join(path, key);
    const std::string expectation = fmt::format("expected an integer in [{}, {}]", lo, hi);
    if (!n.IsScalar()) fail(n, p, expectation);
    long long v = 0;
    try {
      v = n.as<long long>();
    } catch (const YAML::Exception&) {
      fail(n, p, expectation + fmt::format(", got '{}'", n.Scalar()));
    }
    if (v < lo || v > hi) fail(n, p, expectation + fmt::format(", got {}", v));
    return v;
  }

  std::string text(const YAML::Node& map, const std::string& path, const char* key,
                   std::optional<std::string> def) const {
    YAML::Node n = child(map, path, key, !def.has_value());
    if (!n.IsDefined() || n.IsNull()) return *def;
    if (!n.IsScalar()) fail(n, join(path, key), "expected a string");
    return n.Scalar();
  }

  bool flag(const YAML::Node& map, const std::string& path, const char* key, bool def) const {
    YAML::Node n = map[key];
    if (!n.IsDefined() || n.IsNull()) return def;
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(n, join(path, key), "expected true or false");
    }
  }

  Eigen::Vector3d vec3(const YAML::Node& map, const std::string& path, const char* key,
                       std::optional<Eigen::Vector3d> def) const {
    YAML::Node n = child(map, path, key, !def.has_value());
    if (!n.IsDefined() || n.IsNull()) return *def;
    const std::string p = join(path, key);
    if (!n.IsSequence() || n.size() != 3) fail(n, p, "expected a list of 3 numbers [x, y, z]");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = number(n[i], p, nullptr, "");
    return v;
  }

  YAML::Node sequence(const YAML::Node& map, const std::string& path, const char* key) const {
    YAML::Node n = map[key];
    if (!n.IsDefined() || n.IsNull()) return YAML::Node(YAML::NodeType::Sequence);
    if (!n.IsSequence()) fail(n, join(path, key), "expected a list");
    return n;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::set<std::string> overridden_;
};

inline const Pred kPositive = [](double v) { return v > 0.0; };
inline const Pred kNonNegative = [](double v) { return v >= 0.0; };


}  // namespace crushlab::sim::detail
