#include "harness/compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "core/error.hpp"
#include "io/csv_series.hpp"
#include "io/json_file.hpp"

namespace sphfdem::verification {

bool CompareOutcome::pass() const {
  if (!problems.empty()) return false;
  return std::all_of(columns.begin(), columns.end(), [](const ColumnDiff& c) { return c.pass; });
}

nlohmann::json CompareOutcome::to_json() const {
  nlohmann::json cols = nlohmann::json::array();
  for (const auto& c : columns) {
    cols.push_back({{"file", c.file}, {"column", c.column}, {"max_abs_diff", c.max_abs_diff},
                    {"max_normalized", c.max_normalized}, {"pass", c.pass}});
  }
  return {{"pass", pass()}, {"problems", problems}, {"columns", cols}};
}

namespace {

void compare_files(const std::filesystem::path& a, const std::filesystem::path& b, const Tolerance& tol,
                   CompareOutcome& out) {
  const CsvTable ta = read_csv(a);
  const CsvTable tb = read_csv(b);
  const std::string name = b.filename().string();
  if (ta.rows.size() != tb.rows.size()) {
    out.problems.push_back(name + ": " + std::to_string(ta.rows.size()) + " rows against " +
                           std::to_string(tb.rows.size()) + " in the reference");
    return;
  }
  for (std::size_t cb = 0; cb < tb.columns.size(); ++cb) {
    auto it = std::find(ta.columns.begin(), ta.columns.end(), tb.columns[cb]);
    if (it == ta.columns.end()) {
      out.problems.push_back(name + ": column \"" + tb.columns[cb] + "\" is missing");
      continue;
    }
    const std::size_t ca = static_cast<std::size_t>(it - ta.columns.begin());
    ColumnDiff d;
    d.file = name;
    d.column = tb.columns[cb];
    for (std::size_t r = 0; r < tb.rows.size(); ++r) {
      const double x = ta.rows[r][ca], y = tb.rows[r][cb];
      const double diff = std::fabs(x - y);
      const double allowed = tol.atol + tol.rtol * std::fabs(y);
      double normalized = 0.0;
      if (diff > 0.0) normalized = allowed > 0.0 ? diff / allowed : INFINITY;
      if (!std::isfinite(diff)) normalized = (x == y || (std::isnan(x) && std::isnan(y))) ? 0.0 : INFINITY;
      d.max_abs_diff = std::max(d.max_abs_diff, std::isfinite(diff) ? diff : INFINITY);
      d.max_normalized = std::max(d.max_normalized, normalized);
    }
    d.pass = d.max_normalized <= 1.0;
    out.columns.push_back(d);
  }
}

Tolerance tolerance_for(const nlohmann::json& table, const std::string& file, const Tolerance& fallback) {
  if (!table.contains(file)) return fallback;
  return {table[file].value("rtol", fallback.rtol), table[file].value("atol", fallback.atol)};
}

}  // namespace

CompareOutcome compare_paths(const std::filesystem::path& a, const std::filesystem::path& b,
                             const Tolerance& fallback, bool use_case_tolerances) {
  CompareOutcome out;
  SPHFDEM_REQUIRE(input, std::filesystem::exists(a), a.string() << ": no such file or folder");
  SPHFDEM_REQUIRE(input, std::filesystem::exists(b), b.string() << ": no such file or folder");
  if (std::filesystem::is_regular_file(b)) {
    SPHFDEM_REQUIRE(input, std::filesystem::is_regular_file(a),
                    a.string() << " is a folder but " << b.string() << " is a file");
    compare_files(a, b, fallback, out);
    return out;
  }
  SPHFDEM_REQUIRE(input, std::filesystem::is_directory(a),
                  a.string() << " is a file but " << b.string() << " is a folder");
  nlohmann::json tolerances = nlohmann::json::object();
  if (use_case_tolerances && std::filesystem::exists(b / "compare.json")) tolerances = read_json(b / "compare.json");
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(b)) {
    if (entry.is_regular_file() && entry.path().extension() == ".csv") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  SPHFDEM_REQUIRE(input, !files.empty(), b.string() << ": no CSV series to compare against");
  for (const auto& f : files) {
    const auto candidate = a / f.filename();
    if (!std::filesystem::exists(candidate)) {
      out.problems.push_back(f.filename().string() + ": missing from " + a.string());
      continue;
    }
    compare_files(candidate, f, tolerance_for(tolerances, f.filename().string(), fallback), out);
  }
  return out;
}

bool committed_revision(const std::string& revision) {
  const std::string dirty = "-dirty";
  return revision != "unknown" &&
         !(revision.size() > dirty.size() && revision.compare(revision.size() - dirty.size(), dirty.size(), dirty) == 0);
}

void bless_case(const std::string& case_name, const std::filesystem::path& report_case_dir,
                const std::filesystem::path& reference_case_dir, const std::string& reason, bool force,
                bool allow_dirty) {
  SPHFDEM_REQUIRE(input, !reason.empty(), "bless needs --reason: say why the reference changes");
  const auto source = report_case_dir / "regression";
  SPHFDEM_REQUIRE(input, std::filesystem::is_directory(source),
                  source.string() << ": no regression outputs; run `sphfdem verify " << case_name << "` first");
  const nlohmann::json result = read_json(report_case_dir / "result.json");
  const std::string status = result.value("status", "unknown");
  SPHFDEM_REQUIRE(input, status == "pass" || force,
                  case_name << " has status \"" << status
                            << "\": a failing case is not blessed unless --force is given");
  const std::string revision = result.contains("program") ? result["program"].value("git_revision", "unknown") : "unknown";
  SPHFDEM_REQUIRE(input, committed_revision(revision) || allow_dirty,
                  case_name << "'s results come from revision \"" << revision
                            << "\", a build of uncommitted code: commit, rebuild and verify again, or give --allow-dirty");
  const auto target = reference_case_dir / "regression";
  std::filesystem::create_directories(target);
  nlohmann::json files = nlohmann::json::array();
  for (const auto& entry : std::filesystem::directory_iterator(source)) {
    if (!entry.is_regular_file()) continue;
    const auto name = entry.path().filename();
    if (name.extension() == ".part") continue;
    if (name == "compare.json" && std::filesystem::exists(target / name)) {
      // A run without a case's extended part declares only the series it wrote: keep the
      // tolerances of the blessed extended series, which stay as they were.
      nlohmann::json merged = read_json(target / name);
      const nlohmann::json declared = read_json(entry.path());
      for (const auto& [series, tolerance] : declared.items()) merged[series] = tolerance;
      write_json(target / name, merged);
      files.push_back(name.string());
      continue;
    }
    std::filesystem::copy_file(entry.path(), target / name, std::filesystem::copy_options::overwrite_existing);
    files.push_back(name.string());
  }
  std::sort(files.begin(), files.end());
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  nlohmann::json record = {{"case", case_name},
                           {"date", date},
                           {"git_revision", result["program"].value("git_revision", "unknown")},
                           {"reason", reason},
                           {"case_status", status},
                           {"files", files}};
  // Keep the history of blesses: the newest first, the older ones below it.
  nlohmann::json history = nlohmann::json::array();
  if (std::filesystem::exists(target / "BLESSED.json")) {
    const auto old = read_json(target / "BLESSED.json");
    if (old.contains("history")) history = old["history"];
    nlohmann::json previous = old;
    previous.erase("history");
    history.insert(history.begin(), previous);
  }
  record["history"] = history;
  write_json(target / "BLESSED.json", record);
}

}  // namespace sphfdem::verification
