#pragma once
// Checkpoints and restarts of a run (issue 14): which checkpoint a restart continues from,
// what makes a checkpoint belong to a scene, and the policy that writes them during the loop
// (model/run_loop.hpp). The files are io/checkpoint.hpp's; what each part of a run keeps is
// in the save_state / restore_state methods beside its class.
//
// A run with [output] checkpoint_interval or checkpoint_wall_interval writes them into
// <out>/checkpoints/ (the newest two kept). `sphfdem run SCENE --restart DIR` continues the
// run whose output folder is DIR (or whose checkpoint folder is DIR) from its newest complete
// checkpoint, in that folder; the end state is bit for bit the uninterrupted run's.
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include <map>
#include <memory>
#include <optional>

#include "io/checkpoint.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
#include "model/run_loop.hpp"
#include "scene/scene.hpp"

namespace sphfdem {

// The scene as a checkpoint knows it: every key with defaults filled in (the echo), without
// the keys that do not change the results: [run] threads, [run] name (it names the outputs
// only; the scene file's stem by default) and the checkpoint keys themselves
// (a restart may take other thread counts and checkpoint intervals), and the list of --set
// overrides (their values are in the keys).
nlohmann::json scene_identity(const Scene& scene);
// FNV-1a 64 of scene_identity's text, as 16 hex digits.
std::string scene_hash(const Scene& scene);

struct RestartPoint {
  CheckpointFile checkpoint;
  std::filesystem::path out_dir;  // the run's output folder, where the run continues
};

// The newest complete checkpoint under dir (a run's output folder holding checkpoints/, or
// that checkpoints folder itself), checked against this scene and this program. Throws
// Error(input), before anything is built or written, when there is none, or when it was
// written by another scene (naming the keys that differ), another program version or
// revision, or in another format.
RestartPoint find_restart(const Scene& scene, const std::filesystem::path& dir);

// The start-up line of a restart: which checkpoint, its step and time.
void print_restart(const RestartPoint& restart, std::FILE* log);

// Where a run's outputs stand, in a checkpoint: the series' mark (io/csv_series.hpp), and the
// snapshot indices of its snapshot folders by name ("snapshots", "structure", ...).
std::optional<CsvSeriesMark> series_mark(const StateArchive* resume);
void save_series_mark(StateArchive& archive, const CsvSeriesMark& mark);
void save_snapshot_indices(StateArchive& archive, const std::map<std::string, const SnapshotWriter*>& writers);
std::map<std::string, std::string> snapshot_indices(const StateArchive& archive);
// Continues a run's snapshot series from a checkpoint's indices: the main folder's in
// `snapshots` (which must exist when the checkpoint has one), the others' in `others` by name
// (created in out_dir/<name> when missing).
// The time loop's parameters from the scene's [run] and [output], with the checkpoint policy
// and the state to resume from (nullptr for a fresh run).
LoopParams loop_params_of(const Scene& scene, const std::filesystem::path& out_dir, const StateArchive* resume);
void resume_snapshot_writers(const StateArchive& archive, SnapshotWriter* snapshots,
                             std::map<std::string, std::unique_ptr<SnapshotWriter>>& others,
                             const std::filesystem::path& out_dir);

// run.json's "restart" (the checkpoint continued from, its step and time) and
// "checkpoints_written" (by this run).
void add_checkpoint_record(const RestartPoint* restart, const LoopResult& loop, nlohmann::json& fields);

// The loop's checkpoint policy of a scene: its intervals, and a writer that adds the scene
// (its text, its echo and their hash, the program) and writes into out_dir/checkpoints.
CheckpointPolicy checkpoint_policy(const Scene& scene, const std::filesystem::path& out_dir);

}  // namespace sphfdem
