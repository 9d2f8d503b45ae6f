#include "model/checkpointing.hpp"

#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "core/build_info.hpp"
#include "core/error.hpp"
#include "core/state_hash.hpp"

namespace sphfdem {

namespace {

// "section.key" (or "section.k.key" for the k-th of a repeated section) -> the value's text.
void flatten(const nlohmann::json& echo, std::map<std::string, std::string>& out) {
  for (const auto& [section, keys] : echo.items()) {
    const bool list = keys.is_array();
    for (std::size_t i = 0; i < (list ? keys.size() : 1); ++i) {
      const auto& table = list ? keys[i] : keys;
      const std::string head = list ? section + "." + std::to_string(i) : section;
      if (!table.is_object()) {
        out[head] = table.dump();
        continue;
      }
      for (const auto& [key, value] : table.items()) out[head + "." + key] = value.dump();
    }
  }
}

// The keys whose values differ between two identities, as "[section] key: a here, b there".
std::string differences(const nlohmann::json& checkpoint, const nlohmann::json& scene) {
  std::map<std::string, std::string> a, b;
  flatten(checkpoint, a);
  flatten(scene, b);
  std::ostringstream os;
  int listed = 0, more = 0;
  auto note = [&](const std::string& key, const std::string& was, const std::string& is) {
    if (listed >= 8) {
      ++more;
      return;
    }
    os << (listed ? "; " : "") << key << " = " << is << " in the scene, " << was << " in the checkpoint";
    ++listed;
  };
  for (const auto& [key, value] : a) {
    const auto it = b.find(key);
    if (it == b.end()) note(key, value, "(absent)");
    else if (it->second != value) note(key, value, it->second);
  }
  for (const auto& [key, value] : b)
    if (!a.count(key)) note(key, "(absent)", value);
  if (more > 0) os << "; and " << more << " more";
  return listed ? os.str() : std::string("(the keys are the same; the scene text hashes differently)");
}

std::string file_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in.good()) return {};
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

nlohmann::json scene_identity(const Scene& scene) {
  nlohmann::json id = scene.echo;
  id.erase("overrides");
  if (id.contains("run")) {
    id["run"].erase("threads");
    id["run"].erase("name");  // only names the outputs (the file's stem by default)
  }
  if (id.contains("output")) {
    id["output"].erase("checkpoint_interval");
    id["output"].erase("checkpoint_wall_interval");
  }
  return id;
}

std::string scene_hash(const Scene& scene) {
  StateHash h;
  h.add(scene_identity(scene).dump());
  return h.hex();
}

RestartPoint find_restart(const Scene& scene, const std::filesystem::path& dir) {
  // 1. Where: the run's output folder (with checkpoints/) or its checkpoint folder.
  SPHFDEM_REQUIRE(input, std::filesystem::is_directory(dir),
                  "--restart " << dir.string() << ": no such folder; allowed: a run's output folder (holding "
                               << "checkpoints/) or its checkpoints folder");
  RestartPoint r;
  std::filesystem::path folder = dir / "checkpoints";
  r.out_dir = dir;
  if (!std::filesystem::is_directory(folder) && !list_checkpoints(dir).empty()) {
    folder = dir;
    r.out_dir = dir.parent_path().empty() ? std::filesystem::path(".") : dir.parent_path();
  }
  // 2. The newest complete checkpoint there.
  std::vector<std::string> skipped;
  auto found = read_newest_checkpoint(folder, &skipped);
  if (!found) {
    std::string why;
    for (const auto& s : skipped) why += "; " + s;
    SPHFDEM_FAIL(input, "--restart " << dir.string() << ": no complete checkpoint in " << folder.string() << why
                                     << " (a run writes them with [output] checkpoint_interval or "
                                     << "checkpoint_wall_interval)");
  }
  r.checkpoint = std::move(*found);
  const CheckpointFile& c = r.checkpoint;
  // 3. Its program: a restart continues bit for bit only with the same program.
  SPHFDEM_REQUIRE(input,
                  c.header.program_version == build_info::version() && c.header.git_revision == build_info::git_revision(),
                  c.path.string() << ": written by sphfdem " << c.header.program_version << " (revision "
                                  << c.header.git_revision << "); this is sphfdem " << build_info::version()
                                  << " (revision " << build_info::git_revision()
                                  << "); a restart needs the program that wrote the checkpoint");
  // 4. Its scene.
  const std::string hash = scene_hash(scene);
  if (c.header.scene_hash != hash) {
    nlohmann::json saved;
    try {
      saved = nlohmann::json::parse(c.state.text("scene.identity"));
    } catch (const std::exception&) {
      saved = nlohmann::json::object();
    }
    SPHFDEM_FAIL(input, c.path.string() << ": written by another scene (scene hash " << c.header.scene_hash << ", "
                                        << scene.file.string() << " has " << hash << "): "
                                        << differences(saved, scene_identity(scene))
                                        << "; allowed to differ: [run] threads and name, [output] checkpoint_interval "
                                        << "and checkpoint_wall_interval");
  }
  return r;
}

void print_restart(const RestartPoint& r, std::FILE* log) {
  if (log == nullptr) return;
  const CheckpointHeader& h = r.checkpoint.header;
  std::fprintf(log, "# restart from %s: step %lld, t = %.17g s (scene hash %s, sphfdem %s, revision %s)\n",
               r.checkpoint.path.string().c_str(), static_cast<long long>(h.step), h.time, h.scene_hash.c_str(),
               h.program_version.c_str(), h.git_revision.c_str());
}

std::optional<CsvSeriesMark> series_mark(const StateArchive* resume) {
  if (!resume) return std::nullopt;
  CsvSeriesMark m;
  m.bytes = static_cast<std::uint64_t>(resume->integer("series.bytes"));
  m.hash = static_cast<std::uint64_t>(resume->integer("series.hash"));
  return m;
}

void save_series_mark(StateArchive& a, const CsvSeriesMark& m) {
  a.put_integer("series.bytes", static_cast<std::int64_t>(m.bytes));
  a.put_integer("series.hash", static_cast<std::int64_t>(m.hash));
}

void save_snapshot_indices(StateArchive& a, const std::map<std::string, const SnapshotWriter*>& writers) {
  std::string names;
  for (const auto& [name, w] : writers) {
    names += name + "\n";
    a.put_text("snapshot_index." + name, w->entries_text());
  }
  a.put_text("snapshot_index", names);
}

std::map<std::string, std::string> snapshot_indices(const StateArchive& a) {
  std::map<std::string, std::string> out;
  std::istringstream names(a.text("snapshot_index"));
  for (std::string name; std::getline(names, name);)
    if (!name.empty()) out[name] = a.text("snapshot_index." + name);
  return out;
}

LoopParams loop_params_of(const Scene& scene, const std::filesystem::path& out_dir, const StateArchive* resume) {
  LoopParams p;
  p.end_time = scene.run.end_time;
  p.max_steps = scene.run.max_steps;
  p.series_interval = scene.output.series_interval;
  p.snapshot_interval = scene.output.snapshot_interval;
  p.checkpoints = checkpoint_policy(scene, out_dir);
  p.resume = resume;
  return p;
}

void resume_snapshot_writers(const StateArchive& a, SnapshotWriter* snapshots,
                             std::map<std::string, std::unique_ptr<SnapshotWriter>>& others,
                             const std::filesystem::path& out_dir) {
  for (const auto& [name, text] : snapshot_indices(a)) {
    if (name == "snapshots") {
      SPHFDEM_REQUIRE(input, snapshots != nullptr, a.source << ": the checkpoint has snapshots; this scene writes none");
      snapshots->resume(text);
      continue;
    }
    auto& writer = others[name];
    if (!writer) writer = std::make_unique<SnapshotWriter>(out_dir / name);
    writer->resume(text);
  }
}

void add_checkpoint_record(const RestartPoint* restart, const LoopResult& loop, nlohmann::json& fields) {
  fields["checkpoints_written"] = loop.checkpoints;
  if (restart)
    fields["restart"] = {{"checkpoint", restart->checkpoint.path.string()},
                         {"step", restart->checkpoint.header.step},
                         {"time", restart->checkpoint.header.time}};
}

CheckpointPolicy checkpoint_policy(const Scene& scene, const std::filesystem::path& out_dir) {
  CheckpointPolicy policy;
  policy.interval = scene.output.checkpoint_interval;
  policy.wall_interval = scene.output.checkpoint_wall_interval;
  if (policy.interval <= 0.0 && policy.wall_interval <= 0.0) return policy;
  const std::filesystem::path folder = out_dir / "checkpoints";
  const std::string hash = scene_hash(scene);
  const std::string identity = scene_identity(scene).dump();
  const std::string echo = scene.echo.dump();
  const std::string text = file_text(scene.file);
  const std::string scene_file = scene.file.string();
  policy.write = [=](StateArchive& a, long step, double t) {
    a.put_text("scene.identity", identity);
    a.put_text("scene.echo", echo);
    a.put_text("scene.text", text);
    a.put_text("scene.file", scene_file);
    a.put_text("scene.hash", hash);
    CheckpointHeader h;
    h.program_version = build_info::version();
    h.git_revision = build_info::git_revision();
    h.scene_hash = hash;
    h.step = step;
    h.time = t;
    write_checkpoint(folder, h, a, 2);
  };
  return policy;
}

}  // namespace sphfdem
