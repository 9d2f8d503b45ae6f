#pragma once
// Small tools the checks share: run options from the case's context, TOML literals for scene
// overrides, and a run's snapshots.
#include <filesystem>
#include <map>
#include <string>

#include "harness/case.hpp"
#include "model/model.hpp"

namespace sphfdem::verification {

// Options of a run a case makes: the case's quietness and thread count, outputs in out_dir.
RunOptions case_run_options(const CaseContext& ctx, const std::filesystem::path& out_dir);
// A number as a TOML literal with every digit, so an override reproduces the value exactly.
std::string toml_number(double v);
// Three numbers as a TOML array.
std::string toml_vec3(double a, double b, double c);
// The HDF5 snapshots of a run folder, by their time.
std::map<double, std::filesystem::path> snapshots_by_time(const std::filesystem::path& run_dir);
// The snapshot at time t (to 1e-9 relative); an internal error if the run did not write one.
std::filesystem::path snapshot_at(const std::map<double, std::filesystem::path>& snapshots, double t);

}  // namespace sphfdem::verification
