#include "io/atomic_file.hpp"

#include <fstream>

#include "core/error.hpp"

namespace sphfdem {

std::filesystem::path partial_path(const std::filesystem::path& final_path) {
  return final_path.string() + ".part";
}

void commit_partial(const std::filesystem::path& final_path) {
  std::error_code ec;
  std::filesystem::rename(partial_path(final_path), final_path, ec);
  SPHFDEM_REQUIRE(internal, !ec, "cannot rename " << partial_path(final_path) << " to " << final_path << ": "
                                                  << ec.message());
}

void write_text_atomically(const std::filesystem::path& final_path, const std::string& text) {
  {
    std::ofstream out(partial_path(final_path), std::ios::binary | std::ios::trunc);
    SPHFDEM_REQUIRE(internal, out.good(), "cannot write " << partial_path(final_path));
    out << text;
    out.flush();
    SPHFDEM_REQUIRE(internal, out.good(), "write failed for " << partial_path(final_path));
  }
  commit_partial(final_path);
}

}  // namespace sphfdem
