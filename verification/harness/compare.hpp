#pragma once
// Comparing two runs' series (sphfdem compare) and blessing regression references
// (sphfdem bless). References change only through bless, which records date, revision and why.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sphfdem::verification {

struct Tolerance {
  double rtol = 0.0;
  double atol = 0.0;
};

struct ColumnDiff {
  std::string file, column;
  double max_abs_diff = 0.0;
  double max_normalized = 0.0;  // max |a - b| / (atol + rtol |b|); <= 1 passes
  bool pass = true;
};

struct CompareOutcome {
  std::vector<ColumnDiff> columns;
  std::vector<std::string> problems;  // structural differences: missing files, columns, rows
  bool pass() const;
  nlohmann::json to_json() const;
};

// Compares candidate A against reference B: two CSV files, or two folders whose CSV files
// (the reference's) are compared pairwise. Tolerances: `fallback` unless the reference folder
// holds compare.json ({"file.csv": {"rtol": r, "atol": a}}), the case's declared tolerances.
CompareOutcome compare_paths(const std::filesystem::path& a, const std::filesystem::path& b,
                             const Tolerance& fallback, bool use_case_tolerances);

// A revision that can be checked out: not "unknown", and not a build of uncommitted code ("-dirty").
bool committed_revision(const std::string& revision);

// Copies reports/<case>/regression/ into reference_data/<case>/regression/ and records the
// bless (date, git revision, reason, the case's status) in BLESSED.json there. Refuses a failing
// case unless `force`, and results of a build from uncommitted code ("-dirty") unless
// `allow_dirty`: a reference must name a revision that can be checked out.
void bless_case(const std::string& case_name, const std::filesystem::path& report_case_dir,
                const std::filesystem::path& reference_case_dir, const std::string& reason, bool force,
                bool allow_dirty = false);

}  // namespace sphfdem::verification
