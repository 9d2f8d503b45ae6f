#pragma once
// Runs verification cases and writes what a person and a machine read: reports/<case>/
// result.json (DESIGN.md §5), plots, reports/summary.json and reports/report.md. The report
// is generated from the result files, never written by hand.
#include <filesystem>
#include <string>
#include <vector>

namespace sphfdem::verification {

struct VerifyOptions {
  std::filesystem::path root;         // the source tree: verification/ and reference_data/
  std::filesystem::path reports_dir;  // where reports go
  std::filesystem::path references_dir;  // blessed references; empty: <root>/reference_data
  int threads = 0;
  bool quiet = true;
  bool include_heavy = false;
  // Also each case's extended runs (finer resolutions, sensitivities) that do not fit the main
  // job's budget of about 45 minutes on 2 cores; ctest's heavy label runs them.
  bool extended = false;
};

// Runs the named cases (all non-heavy ones when empty); returns 0 when all pass (their gates and
// their regression series against the blessed references), 1 otherwise.
// Unknown case names are an input error.
int run_verification(const std::vector<std::string>& names, const VerifyOptions& options);

struct CaseContext;
struct CaseResult;
struct Plot;
// Writes <plot>.gp beside the plot's CSV files in dir and runs gnuplot; returns "" or a problem.
std::string render_plot(const std::filesystem::path& dir, const Plot& plot);
// Writes reports/<case>/result.json (DESIGN.md §5) with the regression comparison for one case;
// returns the case's status: "pass" when its gates pass (result.status) and no series drifted.
std::string write_case_result(const CaseContext& ctx, const CaseResult& result);

struct SummaryStatus {
  std::string status;                 // "pass", "fail", or "incomplete" (nothing failed, but see problems)
  std::vector<std::string> problems;  // missing cases, mixed revisions, uncommitted builds
};
// Regenerates summary.json and report.md from the result.json files under reports_dir.
SummaryStatus write_summary_and_report(const std::filesystem::path& reports_dir);

}  // namespace sphfdem::verification
