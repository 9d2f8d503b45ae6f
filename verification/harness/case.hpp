#pragma once
// What a verification case is: it runs scene(s) through the solver, turns the outputs into
// metrics gated against an independent reference, and names the plots of its key curves.
// The harness (report.cpp) turns CaseResults into result.json, summary.json and the report.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sphfdem::verification {

// A gated number. kind: "max" (value <= tolerance), "min" (value >= tolerance),
// "rel" (|value - reference| <= tolerance |reference|), "abs" (|value - reference| <= tolerance),
// "range" (reference_lo <= value <= reference_hi).
struct Metric {
  std::string name;
  double value = 0.0;
  double reference = 0.0;
  double reference_hi = 0.0;  // for "range": reference is the low end
  double tolerance = 0.0;
  std::string kind;
  std::string unit;
  std::string source;  // "analytic", "experiment", "field", "blessed", "exact"
  std::string note;
  bool pass = false;
};

Metric gate(Metric m);  // evaluates m.pass from its kind
nlohmann::json to_json(const Metric& m);

struct PlotSeries {
  std::string csv;    // relative to the case's report folder
  std::string x, y;   // column names
  std::string label;
  std::string style = "lines";  // gnuplot style: lines, points, linespoints
  std::string z = "";           // a third column (a map: x, y and a colour), empty for curves
};

struct Plot {
  std::string file;  // PNG name, relative to the case's report folder
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;
  std::vector<PlotSeries> series;
  std::vector<std::string> extra;  // further gnuplot commands (arrows, bands, labels)
};

// A series kept for regression against a blessed reference in reference_data/<case>/.
struct RegressionSeries {
  std::string name;  // file name without .csv
  double rtol = 0.0, atol = 0.0;
};

struct CaseContext {
  std::string name;
  std::filesystem::path case_dir;       // verification/<case>: scenes and README
  std::filesystem::path reference_dir;  // reference_data/<case>
  std::filesystem::path report_dir;     // reports/<case>
  int threads = 0;
  bool quiet = true;
  // Run the extended part too (sphfdem verify --extended): runs that are reported, never gated,
  // and too long for the main job. A case without one ignores the flag.
  bool extended = false;
};

struct CaseResult {
  std::string name;
  std::string description;
  std::vector<Metric> metrics;
  std::vector<Plot> plots;
  std::vector<RegressionSeries> regression;
  std::vector<std::string> notes;
  long steps = 0;
  long particles = 0;  // particles, nodes or evaluated states: the size of the problem
  std::string state_hash;
  int threads = 0;
  double wall_s = 0.0;
  std::string status;  // "pass" or "fail", from the metrics
};

using CaseFunction = CaseResult (*)(const CaseContext&);

struct CaseInfo {
  std::string name;
  std::string summary;
  CaseFunction run;
  bool heavy = false;  // takes minutes: outside the README's test command; ctest reads this flag
};

// Every case the harness knows, in report order (an explicit list: no static registration).
// This is the one registry: `sphfdem verify` runs it, the report checks its results against it,
// and ctest asks it (`sphfdem verify --list`) for its tests and their heavy labels.
const std::vector<CaseInfo>& all_cases();

}  // namespace sphfdem::verification
