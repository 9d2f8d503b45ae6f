// sphfdem — command-line interface. The only place that turns errors into exit codes:
//   0 success, 1 a check failed, 2 bad input, 3 the run became unstable, 4 internal error.
//
//   sphfdem run SCENE [--out DIR] [--threads N]   run one scene
//   sphfdem verify [CASE...]                      run verification cases, write reports/
//   sphfdem compare A B                           diff two runs' series with the case tolerances
//   sphfdem bless CASE --reason TEXT              make the current outputs a regression reference
//   sphfdem schema                                every scene key: type, unit, range, default, doc
//   sphfdem report                                regenerate summary.json and report.md (exit 1
//                                                 unless complete, passing, one committed revision)
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "core/build_info.hpp"
#include "core/error.hpp"
#include "harness/compare.hpp"
#include "harness/case.hpp"
#include "harness/benchmark.hpp"
#include "harness/report.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"

namespace {

using namespace sphfdem;

std::string version_text() {
  std::string s = std::string("sphfdem ") + build_info::version() + "\n";
  s += std::string("git revision: ") + build_info::git_revision() + "\n";
  s += std::string("compiler:     ") + build_info::compiler() + "\n";
  s += std::string("build type:   ") + build_info::build_type() + "\n";
  s += std::string("flags:        ") + build_info::flags();
  return s;
}

void print_schema(bool as_json) {
  if (as_json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& section : scene_schema()) {
      nlohmann::json keys = nlohmann::json::array();
      for (const auto& p : section.params) {
        keys.push_back({{"key", p.key}, {"type", p.type_name()}, {"unit", p.unit}, {"allowed", p.allowed()},
                        {"default", p.default_value ? to_json(*p.default_value) : nlohmann::json(nullptr)},
                        {"required", !p.default_value.has_value()}, {"doc", p.doc}});
      }
      j.push_back({{"section", section.name}, {"doc", section.doc}, {"keys", keys}});
    }
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << "# sphfdem scene keys (TOML). SI units throughout; unit \"1\" means dimensionless.\n"
            << "# A section left out of a scene is not built. Keys marked (required) have no default.\n";
  for (const auto& section : scene_schema()) {
    std::cout << "\n[" << section.name << "]  " << section.doc << "\n";
    for (const auto& p : section.params) {
      std::printf("  %-22s %-8s %-8s %-40s default %s\n      %s\n", p.key.c_str(), p.type_name().c_str(),
                  p.unit.empty() ? "-" : p.unit.c_str(), p.allowed().c_str(), p.default_text().c_str(), p.doc.c_str());
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sphfdem: SPH-FDEM debris-flow and check-dam solver with a verification harness"};
  app.require_subcommand(0, 1);
  bool show_version = false;
  app.add_flag("--version", show_version, "print version, git revision, compiler, build type and flags");

  std::filesystem::path root = SPHFDEM_SOURCE_DIR;
  std::filesystem::path reports_dir;

  auto* run = app.add_subcommand("run", "run one scene");
  std::filesystem::path scene_file, out_dir;
  int threads = -1;
  bool quiet = false;
  run->add_option("scene", scene_file, "scene file (TOML)")->required();
  run->add_option("--out", out_dir, "output folder (default: output/<run name>)");
  run->add_option("--threads", threads, "OpenMP threads (default: the scene's [run] threads; 0 = all cores)")
      ->check(CLI::NonNegativeNumber);
  run->add_flag("--quiet", quiet, "no option listing and no progress");
  std::vector<std::string> overrides;
  run->add_option("--set", overrides,
                  "override a scene key before validation, section.key=TOML value (repeatable), e.g. "
                  "--set sph.dp=0.01 --set fluid_box.0.max=[1,1,0.5]");

  auto* verify = app.add_subcommand("verify", "run verification cases and write reports");
  std::vector<std::string> case_names;
  int verify_threads = 0;
  bool heavy = false, list = false, verbose = false;
  verify->add_option("cases", case_names, "cases to run (default: every case not labelled heavy)");
  verify->add_option("--reports", reports_dir, "report folder (default: <root>/reports)");
  verify->add_option("--root", root, "source tree holding verification/ and reference_data/");
  std::filesystem::path references_dir;
  verify->add_option("--references", references_dir,
                     "blessed references to compare against (default: <root>/reference_data)");
  verify->add_option("--threads", verify_threads, "OpenMP threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  verify->add_flag("--heavy", heavy, "include heavy cases when no case is named");
  verify->add_flag("--list", list, "list the cases and exit");
  verify->add_flag("--verbose", verbose, "show the runs' option listings and progress");

  auto* compare = app.add_subcommand("compare", "compare run A against reference B (CSV files or folders)");
  std::filesystem::path path_a, path_b;
  double rtol = 0.0, atol = 0.0;
  bool no_case_tol = false;
  compare->add_option("A", path_a, "candidate: a CSV file or a folder of them")->required();
  compare->add_option("B", path_b, "reference: a CSV file or a folder of them")->required();
  compare->add_option("--rtol", rtol, "relative tolerance when the reference declares none")->check(CLI::NonNegativeNumber);
  compare->add_option("--atol", atol, "absolute tolerance when the reference declares none")->check(CLI::NonNegativeNumber);
  compare->add_flag("--no-case-tolerances", no_case_tol, "ignore the compare.json of the reference folder");

  auto* bless = app.add_subcommand("bless", "make a case's current regression series its reference");
  std::string bless_case_name, reason;
  bool force = false;
  bless->add_option("case", bless_case_name, "the case")->required();
  bless->add_option("--reason", reason, "why the reference changes (recorded)")->required();
  bless->add_option("--reports", reports_dir, "report folder (default: <root>/reports)");
  bless->add_option("--root", root, "source tree holding verification/ and reference_data/");
  bless->add_flag("--force", force, "bless even though the case does not pass");
  bool allow_dirty = false;
  bless->add_flag("--allow-dirty", allow_dirty,
                  "bless results of a build from uncommitted code (its revision cannot be checked out)");

  auto* bench = app.add_subcommand("bench", "run benchmarks (throughput), write reports/benchmarks and the report");
  std::vector<std::string> bench_names;
  int repeats = 3;
  bool quick = false;
  bench->add_option("benchmarks", bench_names, "benchmarks to run (default: all; known: dambreak)");
  bench->add_option("--reports", reports_dir, "report folder (default: <root>/reports)");
  bench->add_option("--root", root, "source tree");
  bench->add_option("--repeats", repeats, "runs per figure; the median is reported")->check(CLI::PositiveNumber);
  bench->add_flag("--quick", quick, "the smallest size only (a smoke test)");

  auto* schema = app.add_subcommand("schema", "print every scene key with type, unit, range, default and doc");
  bool schema_json = false;
  schema->add_flag("--json", schema_json, "as JSON");

  auto* report = app.add_subcommand("report", "regenerate summary.json and report.md from result.json files");
  report->add_option("--reports", reports_dir, "report folder (default: <root>/reports)");
  report->add_option("--root", root, "source tree");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }

  try {
    if (show_version) {
      std::cout << version_text() << "\n";
      return 0;
    }
    if (reports_dir.empty()) reports_dir = root / "reports";
    if (*run) {
      const Scene scene = read_scene(scene_file, SceneUse::run, overrides);
      RunOptions options;
      options.out_dir = out_dir.empty() ? std::filesystem::path("output") / scene.run.name : out_dir;
      SPHFDEM_REQUIRE(input, !std::filesystem::exists(options.out_dir) || std::filesystem::is_directory(options.out_dir),
                      options.out_dir.string() << ": exists and is not a folder");
      options.threads = threads;
      options.quiet = quiet;
      const RunSummary s = run_scene(scene, options);
      std::printf("run %s: %ld steps to t = %.6g s in %.3f s on %d threads; state hash %s; outputs in %s\n",
                  scene.run.name.c_str(), s.steps, s.time, s.wall_s, s.threads, s.state_hash.c_str(),
                  s.out_dir.string().c_str());
      return 0;
    }
    if (*verify) {
      if (list) {
        for (const auto& c : verification::all_cases())
          std::printf("%-32s %s%s\n", c.name.c_str(), c.summary.c_str(), c.heavy ? " [heavy]" : "");
        return 0;
      }
      verification::VerifyOptions options{root, reports_dir, references_dir, verify_threads, !verbose, heavy};
      const int rc = verification::run_verification(case_names, options);
      std::printf("reports in %s (report.md, summary.json)\n", reports_dir.string().c_str());
      return rc;
    }
    if (*compare) {
      const auto outcome = verification::compare_paths(path_a, path_b, {rtol, atol}, !no_case_tol);
      for (const auto& p : outcome.problems) std::printf("problem  %s\n", p.c_str());
      for (const auto& c : outcome.columns) {
        std::printf("%-4s %-28s %-32s max |diff| %.3e  normalised %.3e\n", c.pass ? "ok" : "DIFF", c.file.c_str(),
                    c.column.c_str(), c.max_abs_diff, c.max_normalized);
      }
      std::printf("%s\n", outcome.pass() ? "same within tolerances" : "DIFFERENT");
      return outcome.pass() ? 0 : 1;
    }
    if (*bless) {
      verification::bless_case(bless_case_name, reports_dir / bless_case_name,
                               root / "reference_data" / bless_case_name, reason, force, allow_dirty);
      std::printf("blessed %s into %s\n", bless_case_name.c_str(),
                  (root / "reference_data" / bless_case_name / "regression").string().c_str());
      return 0;
    }
    if (*bench) {
      verification::BenchOptions options{root, reports_dir, repeats, quick};
      const int rc = verification::run_benchmarks(bench_names, options);
      verification::write_summary_and_report(reports_dir);
      std::printf("benchmarks in %s\n", (reports_dir / "benchmarks").string().c_str());
      return rc;
    }
    if (*schema) {
      print_schema(schema_json);
      return 0;
    }
    if (*report) {
      const auto summary = verification::write_summary_and_report(reports_dir);
      for (const auto& p : summary.problems) std::fprintf(stderr, "sphfdem report: %s\n", p.c_str());
      std::printf("wrote %s and %s: %s\n", (reports_dir / "summary.json").string().c_str(),
                  (reports_dir / "report.md").string().c_str(), summary.status.c_str());
      // 1 unless the folder is a complete, passing report of one committed revision.
      return summary.status == "pass" ? 0 : 1;
    }
    std::cout << app.help() << "\n";
    return 0;
  } catch (const Error& e) {
    const char* label = e.kind() == ErrorKind::input ? "error" : e.kind() == ErrorKind::instability ? "unstable" : "internal error";
    std::fprintf(stderr, "sphfdem: %s: %s\n", label, e.what());
    return e.exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphfdem: internal error: %s\n", e.what());
    return 4;
  }
}
