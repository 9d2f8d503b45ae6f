#pragma once
// Builds, from a validated Scene, only the modules the scene needs, and runs the time loop:
// scene -> model -> loop -> observers -> outputs (DESIGN.md §2).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/scene.hpp"
#include "time/mechanical_system.hpp"

namespace sphfdem {

struct Model {
  std::string kind;  // "spring_mass", "bar" or "structure"
  std::unique_ptr<MechanicalSystem> system;
  std::vector<double> u0, v0;
  double stable_step = 0.0;  // estimate before the safety factor [s]
  double dt = 0.0;           // the step the run takes [s]
  long steps = 0;            // steps to reach end_time
};

class FdemSystem;
// The FDEM structure of a scene's [structure] and [cohesive] sections.
std::unique_ptr<FdemSystem> build_structure(const Scene& scene);
// Mesh sizes, quality, step limits and damage totals of a structure (run.json, the log).
nlohmann::json structure_record(const FdemSystem& system);

// Throws Error(input) for combinations that only the built model can see (a fixed dt above
// the stable estimate, an initial-field file of the wrong length, too many steps).
Model build_model(const Scene& scene);

struct RunOptions {
  std::filesystem::path out_dir;  // where outputs go; created only after the model is built
  int threads = -1;               // < 0: the scene's [run] threads
  bool quiet = false;             // no option listing and no progress
  std::FILE* log = stderr;
  double dt_override = 0.0;       // > 0: take this step regardless of the scene (checks only)
  // Non-empty: continue the run of this folder (its output folder, or its checkpoints/) from
  // its newest complete checkpoint, writing on into that run's output folder, which then
  // replaces out_dir (model/checkpointing.hpp).
  std::filesystem::path restart{};
};

struct RunSummary {
  std::string status;  // "completed" or "unstable"
  std::string message;
  long steps = 0;
  double time = 0.0;
  double dt = 0.0;
  double stable_step = 0.0;
  int threads = 0;
  double wall_s = 0.0;
  std::string state_hash;
  std::filesystem::path out_dir;
  nlohmann::json record;  // the content of run.json
};

// Runs a scene to its end time. An unstable run writes its last good state and run.json and
// then throws Error(instability) naming the step, time and degree of freedom that went bad.
RunSummary run_scene(const Scene& scene, const RunOptions& options);

// Prints every option of the scene (defaults filled in), so that a log reproduces the run.
void print_scene(const Scene& scene, std::FILE* out);

// Fills summary.record with what every run.json holds, plus the model's own fields, writes
// run.json through a partial file, and throws Error(instability) for an unstable run.
void finish_run(const Scene& scene, const std::string& model, bool snapshots, double stepping_s,
                const nlohmann::json& model_fields, const RunOptions& options, RunSummary& summary);

}  // namespace sphfdem
