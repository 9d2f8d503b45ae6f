#pragma once
#include <filesystem>

#include <nlohmann/json.hpp>

namespace sphfdem {
// Pretty-printed JSON written through a partial file.
void write_json(const std::filesystem::path& path, const nlohmann::json& value);
// Reads a JSON file; a missing or malformed file is an input error naming it.
nlohmann::json read_json(const std::filesystem::path& path);
// The build this is (version, git revision, compiler, build type, flags), for run.json.
nlohmann::json program_info();
}  // namespace sphfdem
