#pragma once
// Output files are written to a temporary name beside the target, then renamed (atomic on POSIX),
// so a reader never sees a half-written file.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace crushlab {

void write_file_atomic(const std::filesystem::path& path, const std::string& content);
void write_json_atomic(const std::filesystem::path& path, const nlohmann::json& j);

}  // namespace crushlab
