#include "crushlab/core/storage_check.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "crushlab/core/error.hpp"
#include "crushlab/core/settings_reader.hpp"

namespace crushlab::core {

namespace {

struct At {
  const std::string& file;
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& expected) const {
    throw InputError(file, n.IsDefined() && !n.Mark().is_null() ? n.Mark().line + 1 : 0, key, expected);
  }
};

// A finite number: a plain (unquoted: FileStorage reads "6" as a string) scalar that parses whole as
// one (OpenCV's .nan / .inf and overflows refused).
bool finite_number(const YAML::Node& n, double& v) {
  if (!n.IsDefined() || !n.IsScalar() || n.Tag() != "?") return false;
  const std::string& s = n.Scalar();
  const char* b = s.data() + (!s.empty() && s[0] == '+' ? 1 : 0);
  const auto [end, ec] = std::from_chars(b, s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(v);
}

void check_numbers(const At& at, const YAML::Node& n, const std::string& key, size_t count) {
  if (!n.IsDefined() || !n.IsSequence()) at.fail(n, key, count ? fmt::format("expected a list of {} finite numbers", count) : "expected a list of finite numbers");
  if (count && n.size() != count) at.fail(n, key, fmt::format("expected a list of {} finite numbers, got {}", count, n.size()));
  double v = 0.0;
  for (size_t i = 0; i < n.size(); ++i)
    if (!finite_number(n[i], v)) at.fail(n[i], key, fmt::format("expected finite numbers, item {} is '{}'", i, n[i].IsScalar() ? n[i].Scalar().substr(0, 30) : "a list or map"));
}

void check_matrix(const At& at, const YAML::Node& n, const std::string& key) {
  if (!n.IsDefined() || !n.IsMap()) at.fail(n, key, "expected an OpenCV matrix {rows, cols, dt, data}");
  for (const auto& kv : n)
    if (const std::string k = kv.first.Scalar(); k != "rows" && k != "cols" && k != "dt" && k != "data")
      at.fail(kv.first, key + "." + k, "unknown key; expected one of: rows, cols, dt, data");
  double rows = 0.0, cols = 0.0;
  if (!finite_number(n["rows"], rows) || rows < 1 || rows > 1e4 || rows != std::floor(rows)) at.fail(n, key + ".rows", "expected a whole number of rows in [1, 10000]");
  if (!finite_number(n["cols"], cols) || cols < 1 || cols > 1e4 || cols != std::floor(cols)) at.fail(n, key + ".cols", "expected a whole number of columns in [1, 10000]");
  const YAML::Node dt = n["dt"];
  if (!dt.IsDefined() || !dt.IsScalar() || (dt.Scalar() != "d" && dt.Scalar() != "f")) at.fail(n, key + ".dt", "expected d or f");
  check_numbers(at, n["data"], key + ".data", static_cast<size_t>(rows * cols));
}

void check_value(const At& at, const YAML::Node& n, const std::string& key, StorageKind kind) {
  double v = 0.0;
  switch (kind) {
    case StorageKind::Number:
      if (!finite_number(n, v)) at.fail(n, key, "expected a finite number");
      return;
    case StorageKind::Integer:
      if (!finite_number(n, v) || v != std::floor(v) || std::abs(v) >= 2147483648.0) at.fail(n, key, "expected a whole number");
      return;
    case StorageKind::Flag:
      if (!finite_number(n, v) || (v != 0.0 && v != 1.0)) at.fail(n, key, "expected 0 or 1");
      return;
    case StorageKind::Text:
      if (!n.IsDefined() || !n.IsScalar() || n.Scalar().empty()) at.fail(n, key, "expected a text");
      return;
    case StorageKind::Numbers: check_numbers(at, n, key, 0); return;
    case StorageKind::Vec3: check_numbers(at, n, key, 3); return;
    case StorageKind::Matrix: check_matrix(at, n, key); return;
    case StorageKind::Matrix3x3:
    case StorageKind::Vector3:
      check_matrix(at, n, key);
      if (const double rows = n["rows"].as<double>(), cols = n["cols"].as<double>();
          kind == StorageKind::Matrix3x3 ? !(rows == 3 && cols == 3) : !(rows * cols == 3 && (rows == 1 || cols == 1)))
        at.fail(n, key, kind == StorageKind::Matrix3x3 ? "expected a 3 x 3 matrix" : "expected a 3-vector (3 x 1 or 1 x 3)");
      return;
    case StorageKind::NumbersOrMatrix:
      if (n.IsDefined() && n.IsMap()) check_matrix(at, n, key);
      else check_numbers(at, n, key, 0);
      return;
    case StorageKind::IntegerOrAuto:
      if (n.IsDefined() && n.IsScalar() && n.Scalar() == "auto") return;
      if (!finite_number(n, v) || v != std::floor(v) || std::abs(v) >= 2147483648.0) at.fail(n, key, "expected a whole number or auto");
      return;
    case StorageKind::NumberOrAuto:
      if (n.IsDefined() && n.IsScalar() && n.Scalar() == "auto") return;
      if (!finite_number(n, v)) at.fail(n, key, "expected a finite number or auto");
      return;
  }
}

}  // namespace

namespace {
YAML::Node storage_yaml(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.rfind("%YAML", 0) == 0) text.replace(0, text.find('\n') == std::string::npos ? text.size() : text.find('\n'), "");
  return load_yaml_text(text, file.string());
}
}  // namespace

std::string storage_text(const std::filesystem::path& file, const std::string& key, const std::string& def) {
  return storage_texts(file).get(key, def);
}

StorageTexts storage_texts(const std::filesystem::path& file) {
  const YAML::Node root = storage_yaml(file);
  StorageTexts t;
  if (root.IsMap())
    for (const auto& kv : root)
      if (kv.first.IsScalar() && kv.second.IsScalar()) t.values.emplace(kv.first.Scalar(), kv.second.Scalar());
  return t;
}

const StorageKeys& camera_file_keys() {
  static const StorageKeys kKeys{{"image_width", StorageKind::Integer},
                                 {"image_height", StorageKind::Integer},
                                 {"camera_matrix", StorageKind::Matrix3x3},
                                 {"distortion_coefficients", StorageKind::NumbersOrMatrix},
                                 {"rotation_world_to_camera", StorageKind::Matrix3x3},
                                 {"translation_world_to_camera_m", StorageKind::Vector3},
                                 {"near_m", StorageKind::Number},
                                 {"far_m", StorageKind::Number}};
  return kKeys;
}

void check_storage_file(const std::filesystem::path& file, const std::string& what, const StorageKeys& keys) {
  const std::string name = file.string();
  if (!std::filesystem::is_regular_file(file)) throw InputError(name, 0, "", "expected an existing " + what);
  {
    std::ifstream in(file, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find('\0') != std::string::npos) throw InputError(name, 0, "", "expected a " + what + " (OpenCV FileStorage YAML), found binary data");
  }
  const YAML::Node root = storage_yaml(file);  // valid YAML (OpenCV's directive set aside, lines kept), each key once
  const At at{name};
  if (!root.IsMap()) at.fail(root, "", "expected a " + what + ": a mapping of keys (OpenCV FileStorage YAML)");
  std::string allowed;
  for (const auto& [k, kind] : keys) allowed += (allowed.empty() ? "" : ", ") + k;
  for (const auto& kv : root) {
    const std::string k = kv.first.Scalar();
    const auto it = std::find_if(keys.begin(), keys.end(), [&](const auto& e) { return e.first == k; });
    if (it == keys.end()) at.fail(kv.first, k, "unknown key; expected one of: " + allowed);
    check_value(at, kv.second, k, it->second);
  }
}

}  // namespace crushlab::core
