// The harness: metric gates, result.json in the schema of DESIGN.md §5, summary and report,
// compare with tolerances, and bless recording why.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/error.hpp"
#include "harness/case.hpp"
#include "harness/compare.hpp"
#include "harness/report.hpp"
#include "hugoniot_eos/piston_shock.hpp"
#include "io/csv_series.hpp"
#include "io/json_file.hpp"
#include "test_support.hpp"

namespace sphfdem::verification {
namespace {

Metric metric(const std::string& kind, double value, double reference, double tolerance, double hi = 0.0) {
  Metric m;
  m.name = "m";
  m.kind = kind;
  m.value = value;
  m.reference = reference;
  m.reference_hi = hi;
  m.tolerance = tolerance;
  return gate(m);
}

TEST(Gate, EveryKind) {
  EXPECT_TRUE(metric("max", 0.5, 0, 1).pass);
  EXPECT_FALSE(metric("max", 1.5, 0, 1).pass);
  EXPECT_TRUE(metric("min", 12, 0, 10).pass);
  EXPECT_FALSE(metric("min", 9, 0, 10).pass);
  EXPECT_TRUE(metric("rel", 101, 100, 0.02).pass);
  EXPECT_FALSE(metric("rel", 103, 100, 0.02).pass);
  EXPECT_TRUE(metric("abs", 1.05, 1, 0.1).pass);
  EXPECT_FALSE(metric("abs", 1.2, 1, 0.1).pass);
  EXPECT_TRUE(metric("range", 190, 168.9, 0, 212.7).pass);
  EXPECT_FALSE(metric("range", 234, 168.9, 0, 212.7).pass);
  EXPECT_FALSE(metric("max", NAN, 0, 1).pass);  // a NaN never passes
  EXPECT_FALSE(metric("unknown", 0, 0, 1).pass);
}

TEST(ResultJson, FollowsTheDesignSchemaAndFeedsTheReport) {
  test::TempDir dir("result");
  CaseContext ctx;
  ctx.name = "demo_case";
  ctx.report_dir = dir / "demo_case";
  ctx.reference_dir = dir / "ref";
  std::filesystem::create_directories(ctx.report_dir / "regression");
  CaseResult r;
  r.name = "demo_case";
  r.description = "a demonstration";
  r.status = "fail";
  r.threads = 2;
  r.wall_s = 1.5;
  r.steps = 100;
  r.particles = 42;
  r.state_hash = "00ff";
  Metric a = metric("max", 0.004, 0.0, 0.01);
  a.name = "velocity_L2_rel_error";
  a.unit = "1";
  a.source = "analytic";
  Metric b = metric("range", 250.0, 168.9, 0.0, 212.7);
  b.name = "peak_force";
  b.unit = "N";
  b.source = "experiment";
  r.metrics = {a, b};
  r.notes = {"peak above the experimental band"};
  write_case_result(ctx, r);

  const auto j = read_json(ctx.report_dir / "result.json");
  for (const char* key : {"case", "status", "threads", "wall_s", "steps", "particles", "state_hash", "metrics"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["case"], "demo_case");
  EXPECT_EQ(j["status"], "fail");
  ASSERT_EQ(j["metrics"].size(), 2u);
  const auto& m0 = j["metrics"][0];
  for (const char* key : {"name", "value", "reference", "tolerance", "kind", "unit", "source", "pass"})
    EXPECT_TRUE(m0.contains(key)) << key;
  EXPECT_EQ(m0["pass"], true);
  EXPECT_EQ(j["metrics"][1]["reference"], nlohmann::json({168.9, 212.7}));
  EXPECT_EQ(j["metrics"][1]["pass"], false);

  write_summary_and_report(dir.path());
  const auto summary = read_json(dir / "summary.json");
  ASSERT_EQ(summary["cases"].size(), 1u);
  EXPECT_EQ(summary["status"], "fail");
  EXPECT_EQ(summary["cases"][0]["metrics_passed"], 1);
  const std::string md = test::read_file(dir / "report.md");
  EXPECT_NE(md.find("| demo_case | velocity_L2_rel_error | 0.004 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| demo_case | peak_force | 250 | [168.9, 212.7] |"), std::string::npos) << md;
  EXPECT_NE(md.find("peak above the experimental band"), std::string::npos);
}

TEST(Compare, TolerancesDecideAndStructureMatters) {
  test::TempDir dir("compare");
  std::filesystem::create_directories(dir / "a");
  std::filesystem::create_directories(dir / "b");
  write_csv(dir / "a" / "s.csv", {"t", "x"}, {{0.0, 1.0}, {1.0, 2.0 + 1e-10}});
  write_csv(dir / "b" / "s.csv", {"t", "x"}, {{0.0, 1.0}, {1.0, 2.0}});
  EXPECT_FALSE(compare_paths(dir / "a", dir / "b", {0.0, 0.0}, true).pass());
  EXPECT_TRUE(compare_paths(dir / "a", dir / "b", {1e-9, 0.0}, true).pass());
  // Case tolerances in the reference folder take precedence over the fallback.
  write_json(dir / "b" / "compare.json", {{"s.csv", {{"rtol", 1e-12}, {"atol", 0.0}}}});
  EXPECT_FALSE(compare_paths(dir / "a", dir / "b", {1e-9, 0.0}, true).pass());
  EXPECT_TRUE(compare_paths(dir / "a", dir / "b", {1e-9, 0.0}, false).pass());
  // A missing column or file is a difference, not a pass.
  write_csv(dir / "b" / "s.csv", {"t", "x", "y"}, {{0.0, 1.0, 0.0}, {1.0, 2.0, 0.0}});
  EXPECT_FALSE(compare_paths(dir / "a", dir / "b", {1.0, 1.0}, false).pass());
  write_csv(dir / "b" / "other.csv", {"t"}, {{0.0}});
  const auto out = compare_paths(dir / "a", dir / "b", {1.0, 1.0}, false);
  EXPECT_FALSE(out.pass());
  EXPECT_FALSE(out.problems.empty());
  EXPECT_THROW((void)compare_paths(dir / "nope", dir / "b", {}, false), Error);
}

TEST(Bless, RecordsReasonAndRefusesFailingCases) {
  test::TempDir dir("bless");
  const auto report = dir / "reports" / "c";
  const auto ref = dir / "reference_data" / "c";
  std::filesystem::create_directories(report / "regression");
  write_csv(report / "regression" / "s.csv", {"t"}, {{1.0}});
  write_json(report / "result.json", {{"status", "fail"}, {"program", {{"git_revision", "abc"}}}});
  EXPECT_THROW(bless_case("c", report, ref, "try", false), Error);
  EXPECT_THROW(bless_case("c", report, ref, "", true), Error);
  write_json(report / "result.json", {{"status", "pass"}, {"program", {{"git_revision", "abc"}}}});
  bless_case("c", report, ref, "first reference", false);
  bless_case("c", report, ref, "second reference", false);
  const auto b = read_json(ref / "regression" / "BLESSED.json");
  EXPECT_EQ(b["reason"], "second reference");
  EXPECT_EQ(b["git_revision"], "abc");
  ASSERT_EQ(b["history"].size(), 1u);
  EXPECT_EQ(b["history"][0]["reason"], "first reference");
  EXPECT_TRUE(std::filesystem::exists(ref / "regression" / "s.csv"));
}

TEST(Bless, RefusesResultsOfUncommittedCode) {
  test::TempDir dir("bless_dirty");
  const auto report = dir / "reports" / "c";
  const auto ref = dir / "reference_data" / "c";
  std::filesystem::create_directories(report / "regression");
  write_csv(report / "regression" / "s.csv", {"t"}, {{1.0}});
  write_json(report / "result.json", {{"status", "pass"}, {"program", {{"git_revision", "abc-dirty"}}}});
  EXPECT_THROW(bless_case("c", report, ref, "from a dirty tree", false), Error);
  EXPECT_FALSE(std::filesystem::exists(ref / "regression" / "BLESSED.json"));
  bless_case("c", report, ref, "from a dirty tree, on purpose", false, true);
  EXPECT_EQ(read_json(ref / "regression" / "BLESSED.json")["git_revision"], "abc-dirty");
}

// A case's extended series is blessed from an extended run; blessing a later run without it
// (the main job's) keeps that series and its tolerance, and updates the others.
TEST(Bless, KeepsTheExtendedSeriesOfAnEarlierBlessing) {
  test::TempDir dir("bless_extended");
  const auto report = dir / "reports" / "c";
  const auto ref = dir / "reference_data" / "c";
  std::filesystem::create_directories(report / "regression");
  write_json(report / "result.json", {{"status", "pass"}, {"program", {{"git_revision", "abc"}}}});
  write_csv(report / "regression" / "s.csv", {"t"}, {{1.0}});
  write_csv(report / "regression" / "s_extended.csv", {"t"}, {{2.0}});
  write_json(report / "regression" / "compare.json",
             {{"s.csv", {{"rtol", 1e-9}, {"atol", 0.0}}}, {"s_extended.csv", {{"rtol", 1e-6}, {"atol", 0.0}}}});
  bless_case("c", report, ref, "extended run", false);
  std::filesystem::remove(report / "regression" / "s_extended.csv");
  write_csv(report / "regression" / "s.csv", {"t"}, {{3.0}});
  write_json(report / "regression" / "compare.json", {{"s.csv", {{"rtol", 1e-8}, {"atol", 0.0}}}});
  bless_case("c", report, ref, "main job's run", false);
  const auto tol = read_json(ref / "regression" / "compare.json");
  EXPECT_EQ(tol["s.csv"]["rtol"], 1e-8);
  EXPECT_EQ(tol["s_extended.csv"]["rtol"], 1e-6);
  EXPECT_TRUE(std::filesystem::exists(ref / "regression" / "s_extended.csv"));
}

// The drift a regression harness exists to catch: the cohesive law's key numbers moved by
// 0.4 %, far inside its 0.5 % closed-form gates. The case, summary.json and the exit code must
// all fail; the blessed tolerances, not the ones the case declares today, decide.
TEST(RegressionDrift, FailsTheCaseTheSummaryAndTheExitCode) {
  test::TempDir dir("drift");
  const std::string name = "cohesive_single_element";
  VerifyOptions o;
  o.root = SPHFDEM_SOURCE_DIR;
  o.threads = 1;
  o.reports_dir = dir / "first";
  o.references_dir = dir / "no_references";
  ASSERT_EQ(run_verification({name}, o), 0) << "the case must pass its gates, unblessed";
  EXPECT_EQ(read_json(dir / "first" / name / "result.json")["regression_status"], "unblessed");

  // A reference made from that run, as bless makes it (series and their tolerances).
  const auto refs = dir / "references";
  const auto blessed = refs / name / "regression";
  std::filesystem::create_directories(blessed);
  for (const auto& e : std::filesystem::directory_iterator(dir / "first" / name / "regression"))
    std::filesystem::copy_file(e.path(), blessed / e.path().filename());
  ASSERT_TRUE(std::filesystem::exists(blessed / "key_numbers.csv"));
  ASSERT_TRUE(std::filesystem::exists(blessed / "compare.json"));
  o.references_dir = refs;
  o.reports_dir = dir / "same";
  EXPECT_EQ(run_verification({name}, o), 0);
  EXPECT_EQ(read_json(dir / "same" / name / "result.json")["regression_status"], "pass");

  // The reference's peak traction of one path 0.4 % away from what the solver gives.
  CsvTable t = read_csv(blessed / "key_numbers.csv");
  t.rows[2][t.column("peak_traction [Pa]")] *= 1.004;
  write_csv(blessed / "key_numbers.csv", t.columns, t.rows);
  o.reports_dir = dir / "drift";
  EXPECT_EQ(run_verification({name}, o), 1);
  const auto result = read_json(dir / "drift" / name / "result.json");
  EXPECT_EQ(result["gates_status"], "pass");
  EXPECT_EQ(result["regression_status"], "fail");
  EXPECT_EQ(result["status"], "fail");
  EXPECT_EQ(read_json(dir / "drift" / "summary.json")["status"], "fail");
  EXPECT_EQ(read_json(dir / "drift" / "summary.json")["cases"][0]["status"], "fail");

  // The blessed compare.json decides: loosened there to 1 %, the same drift passes, although
  // the case itself declares 1e-9.
  write_json(blessed / "compare.json", {{"key_numbers.csv", {{"rtol", 0.01}, {"atol", 0.0}}}});
  o.reports_dir = dir / "loose";
  EXPECT_EQ(run_verification({name}, o), 0);
  const auto loose = read_json(dir / "loose" / name / "result.json");
  EXPECT_EQ(loose["regression_status"], "pass");
  EXPECT_EQ(loose["regression"][0]["rtol"], 0.01);
  EXPECT_TRUE(loose["regression"][0].contains("tolerance_note"));

  // A reference that cannot be read fails the comparison, with the reason, and the run goes on.
  test::write_file(blessed / "key_numbers.csv", "a,b\n1,2,3\n");
  o.reports_dir = dir / "unreadable";
  EXPECT_EQ(run_verification({name}, o), 1);
  const auto bad = read_json(dir / "unreadable" / name / "result.json");
  EXPECT_EQ(bad["regression_status"], "fail");
  EXPECT_NE(bad["regression"][0]["problems"][0].get<std::string>().find("could not be made"), std::string::npos);
}

TEST(Summary, MarksMissingCasesMixedAndUncommittedRevisions) {
  test::TempDir dir("summary");
  auto result = [&](const std::string& name, const std::string& revision) {
    std::filesystem::create_directories(dir / name);
    write_json(dir / name / "result.json",
               {{"case", name}, {"description", "d"}, {"status", "pass"}, {"threads", 1}, {"wall_s", 1.0},
                {"steps", 1}, {"particles", 1}, {"state_hash", "00"}, {"program", {{"git_revision", revision}}},
                {"metrics", nlohmann::json::array()}, {"plots", nlohmann::json::array()},
                {"regression", nlohmann::json::array()}, {"notes", nlohmann::json::array()}});
  };
  for (const auto& c : all_cases()) result(c.name, "0123456789ab");
  EXPECT_EQ(write_summary_and_report(dir.path()).status, "pass");
  result("fdem_patch", "ba9876543210");
  SummaryStatus s = write_summary_and_report(dir.path());
  EXPECT_EQ(s.status, "incomplete");
  ASSERT_EQ(s.problems.size(), 1u);
  EXPECT_NE(s.problems[0].find("2 revisions"), std::string::npos) << s.problems[0];
  EXPECT_NE(test::read_file(dir / "report.md").find("INCOMPLETE"), std::string::npos);
  result("fdem_patch", "0123456789ab-dirty");
  std::filesystem::remove_all(dir / "hugoniot_eos");
  s = write_summary_and_report(dir.path());
  EXPECT_EQ(s.status, "incomplete");
  EXPECT_EQ(s.problems.size(), 3u);  // missing, two revisions, and one of them uncommitted
  EXPECT_EQ(read_json(dir / "summary.json")["missing_cases"], nlohmann::json({"hugoniot_eos"}));
}

// The shock's density is gated on its jump: water's jump is 0.7 % of rho1, so a gate of 0.5 %
// of rho1 let a jump 75 % wrong pass.
TEST(PistonShock, ADensityJumpTenPercentWrongFails) {
  const double rho0 = 1000.0, rho1 = 1006.7208817796894;
  EXPECT_TRUE(post_shock_density_jump_metric(rho1, rho0, rho1).pass);
  EXPECT_TRUE(post_shock_density_jump_metric(rho0 + 1.01 * (rho1 - rho0), rho0, rho1).pass);
  EXPECT_FALSE(post_shock_density_jump_metric(rho0 + 1.10 * (rho1 - rho0), rho0, rho1).pass);
  EXPECT_FALSE(post_shock_density_jump_metric(rho0 + 0.90 * (rho1 - rho0), rho0, rho1).pass);
  EXPECT_FALSE(post_shock_density_jump_metric(rho0 + 0.25 * (rho1 - rho0), rho0, rho1).pass);
  EXPECT_FALSE(post_shock_density_jump_metric(NAN, rho0, rho1).pass);
}

TEST(Registry, CasesAreUniqueAndHaveReadmes) {
  std::set<std::string> names;
  for (const auto& c : all_cases()) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(SPHFDEM_SOURCE_DIR) / "verification" / c.name / "README.md"))
        << c.name << " has no README.md";
  }
}

}  // namespace
}  // namespace sphfdem::verification
