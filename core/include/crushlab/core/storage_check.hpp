#pragma once
// core: the check of settings files another parser reads (OpenCV FileStorage YAML: camera files and
// rigs, sizing and sweep files). FileStorage takes a NaN, an infinity, a duplicated key or a word
// where a number belongs without a word (a word reads as 0), and reports no line. So the file is read
// with yaml-cpp first (its %YAML:1.0 directive set aside) and every key checked against its declared
// kind; an InputError names the file, the line and the key. After the check, FileStorage reads what
// the file means.
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace crushlab::core {

enum class StorageKind {
  Number,    // a finite number (plain: a quoted "6" is text to FileStorage)
  Integer,   // a whole number (|n| < 2^31)
  Flag,      // 0 or 1
  Text,      // a string
  Numbers,   // a list of finite numbers (possibly empty)
  Vec3,      // a list of three finite numbers
  Matrix,    // an OpenCV matrix: {rows, cols, dt, data} with rows x cols finite numbers
  Matrix3x3, // the same, 3 x 3
  Vector3,   // the same, 3 x 1 or 1 x 3
  NumbersOrMatrix,  // either (distortion coefficients)
  IntegerOrAuto,    // a whole number or the word auto
  NumberOrAuto,     // a finite number or the word auto
};

using StorageKeys = std::vector<std::pair<std::string, StorageKind>>;

// Refuses a file that is missing, binary, not YAML, not a mapping, has a key twice, a key not in
// `keys` (naming the allowed ones) or a value not of its key's kind. `what`: "camera file", ...
void check_storage_file(const std::filesystem::path& file, const std::string& what, const StorageKeys& keys);

// A text value of a checked file as YAML reads it, or `def` when the key is absent. (FileStorage
// reads some plain words otherwise: `polarity: auto` comes back as an empty mapping.)
std::string storage_text(const std::filesystem::path& file, const std::string& key, const std::string& def);

// Every top-level scalar of a checked file as YAML reads it, by key: the file read once for several
// storage_text lookups (StorageTexts::get gives the default for an absent key).
struct StorageTexts {
  std::map<std::string, std::string> values;
  std::string get(const std::string& key, const std::string& def) const {
    const auto it = values.find(key);
    return it == values.end() ? def : it->second;
  }
};
StorageTexts storage_texts(const std::filesystem::path& file);

// The keys of a camera file (render's Camera::save and imaging's CameraModel::save write them,
// crushlab calibrate too; both modules read them).
const StorageKeys& camera_file_keys();

}  // namespace crushlab::core
