#include "io/csv_series.hpp"

#include <cerrno>
#include <cstdlib>
#include <sstream>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace sphfdem {

namespace {
void write_row(std::ostream& out, const std::vector<double>& values) {
  char buffer[32];
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, "%.17g", values[i]);
    out << (i ? "," : "") << buffer;
  }
  out << '\n';
}
// FNV-1a 64 continued over more bytes (the series' mark; core/state_hash.hpp's hash).
std::uint64_t fnv1a(std::uint64_t h, const std::string& bytes) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}
constexpr std::uint64_t fnv_basis = 0xcbf29ce484222325ULL;
void write_header(std::ostream& out, const std::vector<std::string>& columns) {
  // Columns are not quoted: a comma in a name would shift every column after it when read back.
  for (const auto& c : columns)
    SPHFDEM_VERIFY(c.find(',') == std::string::npos && c.find('\n') == std::string::npos,
                   "CSV column name \"" << c << "\" holds a comma or a line break");
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << '\n';
}
}  // namespace

CsvSeriesWriter::CsvSeriesWriter(const std::filesystem::path& final_path, std::vector<std::string> columns)
    : path_(final_path), columns_(columns.size()), out_(partial_path(final_path), std::ios::binary | std::ios::trunc) {
  SPHFDEM_REQUIRE(internal, out_.good(), "cannot write " << partial_path(final_path));
  written_.hash = fnv_basis;
  std::ostringstream header;
  write_header(header, columns);
  write(header.str());
}

CsvSeriesWriter::CsvSeriesWriter(const std::filesystem::path& final_path, std::vector<std::string> columns,
                                 const std::optional<CsvSeriesMark>& mark)
    : path_(final_path), columns_(columns.size()) {
  if (!mark) {
    out_.open(partial_path(final_path), std::ios::binary | std::ios::trunc);
    SPHFDEM_REQUIRE(internal, out_.good(), "cannot write " << partial_path(final_path));
    written_.hash = fnv_basis;
    std::ostringstream header;
    write_header(header, columns);
    write(header.str());
    return;
  }
  const CsvSeriesMark& resume = *mark;
  // 1. The series so far, checked against the mark, before anything is written.
  const std::filesystem::path part = partial_path(final_path);
  const std::filesystem::path source = std::filesystem::exists(part) ? part : final_path;
  std::ifstream in(source, std::ios::binary);
  SPHFDEM_REQUIRE(input, in.good(), source.string() << ": the series to continue is missing (the checkpoint has "
                                                    << resume.bytes << " bytes of it)");
  std::string kept(static_cast<std::size_t>(resume.bytes), '\0');
  in.read(kept.data(), static_cast<std::streamsize>(kept.size()));
  SPHFDEM_REQUIRE(input, static_cast<std::uint64_t>(in.gcount()) == resume.bytes,
                  source.string() << ": " << in.gcount() << " bytes; the checkpoint continues it after "
                                  << resume.bytes << " bytes");
  SPHFDEM_REQUIRE(input, fnv1a(fnv_basis, kept) == resume.hash,
                  source.string() << ": its first " << resume.bytes
                                  << " bytes are not the series the checkpoint was written with (another run's output?)");
  std::ostringstream header;
  write_header(header, columns);
  SPHFDEM_REQUIRE(input, kept.rfind(header.str(), 0) == 0,
                  source.string() << ": its columns are not this scene's");
  in.close();
  // 2. The partial file from those bytes on: the rows after the checkpoint come again.
  out_.open(part, std::ios::binary | std::ios::trunc);
  SPHFDEM_REQUIRE(internal, out_.good(), "cannot write " << part);
  written_.hash = fnv_basis;
  write(kept);
}

void CsvSeriesWriter::write(const std::string& text) {
  out_.write(text.data(), static_cast<std::streamsize>(text.size()));
  written_.bytes += text.size();
  written_.hash = fnv1a(written_.hash, text);
}

CsvSeriesMark CsvSeriesWriter::mark() {
  out_.flush();
  SPHFDEM_REQUIRE(internal, out_.good(), "write failed for " << partial_path(path_));
  return written_;
}

CsvSeriesWriter::~CsvSeriesWriter() {
  // An uncommitted series stays as ".part": evidence of an interrupted run, never mistaken
  // for a complete one.
}

void CsvSeriesWriter::row(const std::vector<double>& values) {
  SPHFDEM_VERIFY(values.size() == columns_, "CSV row has " << values.size() << " values for " << columns_
                                                            << " columns");
  std::ostringstream row;
  write_row(row, values);
  write(row.str());
}

void CsvSeriesWriter::commit() {
  if (committed_) return;
  out_.flush();
  SPHFDEM_REQUIRE(internal, out_.good(), "write failed for " << partial_path(path_));
  out_.close();
  commit_partial(path_);
  committed_ = true;
}

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return i;
  }
  std::string list;
  for (const auto& c : columns) list += (list.empty() ? "" : ", ") + c;
  SPHFDEM_FAIL(input, source.string() << ": no column \"" << name << "\"; columns: " << list);
}

std::vector<double> CsvTable::values(const std::string& name) const {
  const std::size_t c = column(name);
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(r[c]);
  return out;
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  SPHFDEM_REQUIRE(input, in.good(), path.string() << ": cannot open");
  CsvTable table;
  table.source = path;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (table.columns.empty()) {
      table.columns = cells;
      continue;
    }
    SPHFDEM_REQUIRE(input, cells.size() == table.columns.size(),
                    path.string() << ":" << line_no << ": " << cells.size() << " values for "
                                  << table.columns.size() << " columns");
    std::vector<double> row;
    for (const auto& c : cells) {
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(c.c_str(), &end);
      SPHFDEM_REQUIRE(input, end != c.c_str() && *end == '\0' && errno != ERANGE,
                      path.string() << ":" << line_no << ": \"" << c << "\" is not a number");
      row.push_back(v);
    }
    table.rows.push_back(std::move(row));
  }
  SPHFDEM_REQUIRE(input, !table.columns.empty(), path.string() << ": empty file, expected a header line");
  return table;
}

void write_csv(const std::filesystem::path& path, const std::vector<std::string>& columns,
               const std::vector<std::vector<double>>& rows) {
  std::ostringstream out;
  write_header(out, columns);
  for (const auto& r : rows) write_row(out, r);
  write_text_atomically(path, out.str());
}

}  // namespace sphfdem
