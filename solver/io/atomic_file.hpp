#pragma once
// Every output is written under "<name>.part" and renamed to its final name only when
// complete, so an interrupted run never leaves a file that looks finished.
#include <filesystem>
#include <string>

namespace sphfdem {

std::filesystem::path partial_path(const std::filesystem::path& final_path);
// Renames "<name>.part" to "<name>" (atomic on one file system).
void commit_partial(const std::filesystem::path& final_path);
// Writes text to final_path through a partial file.
void write_text_atomically(const std::filesystem::path& final_path, const std::string& text);

}  // namespace sphfdem
