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
    : path_(final_path), columns_(columns.size()), out_(partial_path(final_path), std::ios::trunc) {
  SPHFDEM_REQUIRE(internal, out_.good(), "cannot write " << partial_path(final_path));
  write_header(out_, columns);
}

CsvSeriesWriter::~CsvSeriesWriter() {
  // An uncommitted series stays as ".part": evidence of an interrupted run, never mistaken
  // for a complete one.
}

void CsvSeriesWriter::row(const std::vector<double>& values) {
  SPHFDEM_VERIFY(values.size() == columns_, "CSV row has " << values.size() << " values for " << columns_
                                                            << " columns");
  write_row(out_, values);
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
