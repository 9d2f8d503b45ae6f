#pragma once
// Benchmarks (ctest label `benchmark`): measured and reported, never asserted as timings.
// `sphfdem bench` runs them and writes reports/benchmarks/<name>.json and plots, which the
// report shows. Every figure is the median of several runs, and ratios (threads, sizes) are
// taken from runs made side by side in one invocation.
#include <filesystem>
#include <string>
#include <vector>

namespace sphfdem::verification {

struct BenchOptions {
  std::filesystem::path root;         // the source tree
  std::filesystem::path reports_dir;  // reports/ (benchmarks go to reports/benchmarks)
  int repeats = 3;
  bool quick = false;                 // the smallest size only (for a smoke test)
};

int run_benchmarks(const std::vector<std::string>& names, const BenchOptions& options);

}  // namespace sphfdem::verification
