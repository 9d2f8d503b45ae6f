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
#include "g62_fan/g62_terrain.hpp"
#include "io/dem_raster.hpp"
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

// Every option of every subcommand (CLI11 writes into these while parsing).
struct CliOptions {
  bool show_version = false;
  std::filesystem::path root = SPHFDEM_SOURCE_DIR;
  std::filesystem::path reports_dir;
  CLI::App* run = nullptr;
  std::filesystem::path scene_file, out_dir, restart_dir;
  int threads = -1;
  bool quiet = false;
  std::vector<std::string> overrides;
  CLI::App* verify = nullptr;
  std::vector<std::string> case_names;
  int verify_threads = 0;
  bool heavy = false, extended = false, list = false, verbose = false;
  std::filesystem::path references_dir;
  CLI::App* compare = nullptr;
  std::filesystem::path path_a, path_b;
  double rtol = 0.0, atol = 0.0;
  bool no_case_tol = false;
  CLI::App* bless = nullptr;
  std::string bless_case_name, reason;
  bool force = false;
  bool allow_dirty = false;
  CLI::App* bench = nullptr;
  std::vector<std::string> bench_names;
  int repeats = 3;
  bool quick = false;
  CLI::App* schema = nullptr;
  bool schema_json = false;
  CLI::App* report = nullptr;
  CLI::App* g62 = nullptr;
  std::filesystem::path g62_out;
  verification::G62TerrainParams g62_params;
};

// The subcommands and their options, each with its doc.
void declare_options(CLI::App& app, CliOptions& o) {
  app.add_flag("--version", o.show_version, "print version, git revision, compiler, build type and flags");


  o.run = app.add_subcommand("run", "run one scene");
  o.run->add_option("scene", o.scene_file, "scene file (TOML)")->required();
  o.run->add_option("--out", o.out_dir, "output folder (default: output/<run name>)");
  o.run->add_option("--threads", o.threads, "OpenMP threads (default: the scene's [run] threads; 0 = all cores)")
      ->check(CLI::NonNegativeNumber);
  o.run->add_flag("--quiet", o.quiet, "no option listing and no progress");
  o.run->add_option("--restart", o.restart_dir,
                    "continue the run of this output folder (or of its checkpoints/ folder) from its newest complete "
                    "checkpoint, writing on into that folder; the scene must be the one that wrote it ([run] threads "
                    "and the checkpoint keys may differ)");
  o.run->add_option("--set", o.overrides,
                  "override a scene key before validation, section.key=TOML value (repeatable), e.g. "
                  "--set sph.dp=0.01 --set fluid_box.0.max=[1,1,0.5]");

  o.verify = app.add_subcommand("verify", "run verification cases and write reports");
  o.verify->add_option("cases", o.case_names, "cases to run (default: every case not labelled heavy)");
  o.verify->add_option("--reports", o.reports_dir, "report folder (default: <root>/reports)");
  o.verify->add_option("--root", o.root, "source tree holding verification/ and reference_data/");
  o.verify->add_option("--references", o.references_dir,
                     "blessed references to compare against (default: <root>/reference_data)");
  o.verify->add_option("--threads", o.verify_threads, "OpenMP threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  o.verify->add_flag("--heavy", o.heavy, "include heavy cases when no case is named");
  o.verify->add_flag("--extended", o.extended,
                     "also run the cases' extended runs (finer resolutions, sensitivities): reported, not gated, "
                     "longer than the main job allows");
  o.verify->add_flag("--list", o.list, "list the cases and exit");
  o.verify->add_flag("--verbose", o.verbose, "show the runs' option listings and progress");

  o.compare = app.add_subcommand("compare", "compare run A against reference B (CSV files or folders)");
  o.compare->add_option("A", o.path_a, "candidate: a CSV file or a folder of them")->required();
  o.compare->add_option("B", o.path_b, "reference: a CSV file or a folder of them")->required();
  o.compare->add_option("--rtol", o.rtol, "relative tolerance when the reference declares none")->check(CLI::NonNegativeNumber);
  o.compare->add_option("--atol", o.atol, "absolute tolerance when the reference declares none")->check(CLI::NonNegativeNumber);
  o.compare->add_flag("--no-case-tolerances", o.no_case_tol, "ignore the compare.json of the reference folder");

  o.bless = app.add_subcommand("bless", "make a case's current regression series its reference");
  o.bless->add_option("case", o.bless_case_name, "the case")->required();
  o.bless->add_option("--reason", o.reason, "why the reference changes (recorded)")->required();
  o.bless->add_option("--reports", o.reports_dir, "report folder (default: <root>/reports)");
  o.bless->add_option("--root", o.root, "source tree holding verification/ and reference_data/");
  o.bless->add_flag("--force", o.force, "bless even though the case does not pass");
  o.bless->add_flag("--allow-dirty", o.allow_dirty,
                  "bless results of a build from uncommitted code (its revision cannot be checked out)");

  o.bench = app.add_subcommand("bench", "run benchmarks (throughput), write reports/benchmarks and the report");
  o.bench->add_option("benchmarks", o.bench_names, "benchmarks to run (default: all; known: dambreak, cfl_sweep, fdem_dam, g62_window)");
  o.bench->add_option("--reports", o.reports_dir, "report folder (default: <root>/reports)");
  o.bench->add_option("--root", o.root, "source tree");
  o.bench->add_option("--repeats", o.repeats, "runs per figure; the median is reported")->check(CLI::PositiveNumber);
  o.bench->add_flag("--quick", o.quick, "the smallest size only (a smoke test)");

  o.schema = app.add_subcommand("schema", "print every scene key with type, unit, range, default and doc");
  o.schema->add_flag("--json", o.schema_json, "as JSON");

  o.g62 = app.add_subcommand("g62-terrain",
                             "write the G62 stand-in terrain (an ESRI ASCII grid) from the paper's figures; "
                             "see verification/g62_fan/README.md");
  o.g62->add_option("--out", o.g62_out, "the .asc file to write")->required();
  o.g62->add_option("--bend-radius", o.g62_params.bend_radius, "radius of both bends [m] (chosen: 100; sensitivity 200)")
      ->check(CLI::Range(20.0, 1000.0));
  o.g62->add_option("--valley-slope", o.g62_params.valley_slope,
                    "valley floor's fall from the mountain front to the river [1] (chosen: 0.05; sensitivity 0.10)")
      ->check(CLI::Range(0.0, 0.3));

  o.report = app.add_subcommand("report", "regenerate summary.json and report.md from result.json files");
  o.report->add_option("--reports", o.reports_dir, "report folder (default: <root>/reports)");
  o.report->add_option("--root", o.root, "source tree");
}

// Runs the subcommand that was parsed; returns the exit code.
int execute(const CLI::App& app, CliOptions& o) {
  if (o.show_version) {
    std::cout << version_text() << "\n";
    return 0;
  }
  if (o.reports_dir.empty()) o.reports_dir = o.root / "reports";
  if (*o.run) {
    const Scene scene = read_scene(o.scene_file, SceneUse::run, o.overrides);
    RunOptions options;
    options.out_dir = o.out_dir.empty() ? std::filesystem::path("output") / scene.run.name : o.out_dir;
    SPHFDEM_REQUIRE(input, !std::filesystem::exists(options.out_dir) || std::filesystem::is_directory(options.out_dir),
                    options.out_dir.string() << ": exists and is not a folder");
    if (!o.restart_dir.empty()) {
      // A restart writes on into the run's own folder (model/checkpointing.hpp); another --out
      // would split one run's outputs over two folders.
      const std::filesystem::path run_dir =
          o.restart_dir.filename() == "checkpoints" ? o.restart_dir.parent_path() : o.restart_dir;
      SPHFDEM_REQUIRE(input, o.out_dir.empty() || std::filesystem::weakly_canonical(o.out_dir) ==
                                                      std::filesystem::weakly_canonical(run_dir),
                      "--out " << o.out_dir.string() << " with --restart " << o.restart_dir.string()
                               << ": a restart continues in the run's own folder; leave --out out or give "
                               << run_dir.string());
      options.restart = o.restart_dir;
    }
    options.threads = o.threads;
    options.quiet = o.quiet;
    const RunSummary s = run_scene(scene, options);
    std::printf("run %s: %ld steps to t = %.6g s in %.3f s on %d threads; state hash %s; outputs in %s\n",
                scene.run.name.c_str(), s.steps, s.time, s.wall_s, s.threads, s.state_hash.c_str(),
                s.out_dir.string().c_str());
    return 0;
  }
  if (*o.verify) {
    if (o.list) {
      for (const auto& c : verification::all_cases())
        std::printf("%-32s %s%s\n", c.name.c_str(), c.summary.c_str(), c.heavy ? " [heavy]" : "");
      return 0;
    }
    verification::VerifyOptions options{o.root, o.reports_dir, o.references_dir, o.verify_threads, !o.verbose, o.heavy, o.extended};
    const int rc = verification::run_verification(o.case_names, options);
    std::printf("reports in %s (report.md, summary.json)\n", o.reports_dir.string().c_str());
    return rc;
  }
  if (*o.compare) {
    const auto outcome = verification::compare_paths(o.path_a, o.path_b, {o.rtol, o.atol}, !o.no_case_tol);
    for (const auto& p : outcome.problems) std::printf("problem  %s\n", p.c_str());
    for (const auto& c : outcome.columns) {
      std::printf("%-4s %-28s %-32s max |diff| %.3e  normalised %.3e\n", c.pass ? "ok" : "DIFF", c.file.c_str(),
                  c.column.c_str(), c.max_abs_diff, c.max_normalized);
    }
    std::printf("%s\n", outcome.pass() ? "same within tolerances" : "DIFFERENT");
    return outcome.pass() ? 0 : 1;
  }
  if (*o.bless) {
    verification::bless_case(o.bless_case_name, o.reports_dir / o.bless_case_name,
                             o.root / "reference_data" / o.bless_case_name, o.reason, o.force, o.allow_dirty);
    std::printf("blessed %s into %s\n", o.bless_case_name.c_str(),
                (o.root / "reference_data" / o.bless_case_name / "regression").string().c_str());
    return 0;
  }
  if (*o.bench) {
    verification::BenchOptions options{o.root, o.reports_dir, o.repeats, o.quick};
    const int rc = verification::run_benchmarks(o.bench_names, options);
    verification::write_summary_and_report(o.reports_dir);
    std::printf("benchmarks in %s\n", (o.reports_dir / "benchmarks").string().c_str());
    return rc;
  }
  if (*o.g62) {
    const DemRaster r = verification::g62_terrain(o.g62_params);
    write_raster(o.g62_out, r, "AAIGrid");
    std::printf("wrote %s: %ld x %ld cells of %g m, origin (%g, %g) m; parameters:\n%s", o.g62_out.string().c_str(),
                r.nx, r.ny, r.dx, r.x0, r.y0, verification::describe(o.g62_params).c_str());
    return 0;
  }
  if (*o.schema) {
    print_schema(o.schema_json);
    return 0;
  }
  if (*o.report) {
    const auto summary = verification::write_summary_and_report(o.reports_dir);
    for (const auto& p : summary.problems) std::fprintf(stderr, "sphfdem report: %s\n", p.c_str());
    std::printf("wrote %s and %s: %s\n", (o.reports_dir / "summary.json").string().c_str(),
                (o.reports_dir / "report.md").string().c_str(), summary.status.c_str());
    // 1 unless the folder is a complete, passing o.report of one committed revision.
    return summary.status == "pass" ? 0 : 1;
  }
  std::cout << app.help() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sphfdem: SPH-FDEM debris-flow and check-dam solver with a verification harness"};
  app.require_subcommand(0, 1);
  CliOptions o;
  declare_options(app, o);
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
    return execute(app, o);
  } catch (const Error& e) {
    const char* label = e.kind() == ErrorKind::input ? "error" : e.kind() == ErrorKind::instability ? "unstable" : "internal error";
    std::fprintf(stderr, "sphfdem: %s: %s\n", label, e.what());
    return e.exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphfdem: internal error: %s\n", e.what());
    return 4;
  }
}
