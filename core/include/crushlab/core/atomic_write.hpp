#pragma once
// core: output files are written to a temporary name beside the target, flushed to disk (fsync), then
// renamed (atomic on POSIX) and the folder flushed, so a reader never sees a half-written file. A failed write removes its
// temporary file and throws std::runtime_error naming the path.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace crushlab {

void write_file_atomic(const std::filesystem::path& path, const std::string& content);
void write_json_atomic(const std::filesystem::path& path, const nlohmann::json& j);

}  // namespace crushlab
