#pragma once
// CSV time series: a header line of column names (with units in brackets), then one row per
// sample, numbers with 17 significant digits so a series read back is bit-identical.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace sphfdem {

// Where a series stood at a checkpoint: its length and the FNV-1a 64 of its bytes.
struct CsvSeriesMark {
  std::uint64_t bytes = 0;
  std::uint64_t hash = 0;
};

class CsvSeriesWriter {
 public:
  CsvSeriesWriter(const std::filesystem::path& final_path, std::vector<std::string> columns);
  // Continues a series after a restart: the run's series ("<name>.part", or "<name>" of a run
  // that had finished) is cut back to the mark's length, so the rows written after the
  // checkpoint, a half-written row included, are gone and come again exactly as before. Throws
  // Error(input) naming the file, before writing anything, when the file is shorter than the
  // mark or its first bytes are not the ones the checkpoint saw (another run's series).
  // Without a mark, as the constructor above.
  CsvSeriesWriter(const std::filesystem::path& final_path, std::vector<std::string> columns,
                  const std::optional<CsvSeriesMark>& resume);
  ~CsvSeriesWriter();
  CsvSeriesWriter(const CsvSeriesWriter&) = delete;
  CsvSeriesWriter& operator=(const CsvSeriesWriter&) = delete;
  void row(const std::vector<double>& values);
  // Flushes and renames the partial file to its final name.
  void commit();
  // Flushes what has been written (nothing changes in the file's content) and says where the
  // series stands, for a checkpoint.
  CsvSeriesMark mark();

 private:
  void write(const std::string& text);
  std::filesystem::path path_;
  CsvSeriesMark written_;
  std::size_t columns_;
  std::ofstream out_;
  bool committed_ = false;
};

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  // Index of a column by name; throws Error(input) naming the file when absent.
  std::size_t column(const std::string& name) const;
  std::vector<double> values(const std::string& name) const;
  std::filesystem::path source;
};

// Reads a numeric CSV with a header line; malformed files are an input error naming the line.
CsvTable read_csv(const std::filesystem::path& path);
// Writes a whole table through a partial file.
void write_csv(const std::filesystem::path& path, const std::vector<std::string>& columns,
               const std::vector<std::vector<double>>& rows);

}  // namespace sphfdem
