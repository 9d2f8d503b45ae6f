#pragma once
// CSV time series: a header line of column names (with units in brackets), then one row per
// sample, numbers with 17 significant digits so a series read back is bit-identical.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace sphfdem {

class CsvSeriesWriter {
 public:
  CsvSeriesWriter(const std::filesystem::path& final_path, std::vector<std::string> columns);
  ~CsvSeriesWriter();
  CsvSeriesWriter(const CsvSeriesWriter&) = delete;
  CsvSeriesWriter& operator=(const CsvSeriesWriter&) = delete;
  void row(const std::vector<double>& values);
  // Flushes and renames the partial file to its final name.
  void commit();

 private:
  std::filesystem::path path_;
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
