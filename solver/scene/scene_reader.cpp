// Scene files are TOML (toml++ keeps the source line of every key, which our messages need).
// Reading goes in three passes, each failing with a message that names file, line, key, the
// value given and what is allowed: (1) TOML syntax, (2) every key against its declaration,
// (3) combinations of keys that cannot work together.
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "scene/scene.hpp"
#include "scene/scene_bindings.hpp"

namespace sphfdem {

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string suggestion(const std::string& given, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_d = 4;  // suggest only names within three edits
  for (const auto& n : names) {
    const std::size_t d = edit_distance(given, n);
    if (d < best_d) best_d = d, best = n;
  }
  return best.empty() ? std::string() : " (did you mean \"" + best + "\"?)";
}

std::string node_text(const toml::node& node) {
  std::ostringstream os;
  switch (node.type()) {
    case toml::node_type::string: os << '"' << node.as_string()->get() << '"'; break;
    case toml::node_type::integer: os << node.as_integer()->get(); break;
    case toml::node_type::floating_point: os << node.as_floating_point()->get(); break;
    case toml::node_type::boolean: os << (node.as_boolean()->get() ? "true" : "false"); break;
    case toml::node_type::array: os << "[array]"; break;
    case toml::node_type::table: os << "{table}"; break;
    default: os << "(date/time)"; break;
  }
  return os.str();
}

std::string toml_type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a real number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

struct Reader {
  std::filesystem::path file;
  std::string prefix(int line) const { return file.string() + ":" + std::to_string(line) + ": "; }

  [[noreturn]] void bad_value(int line, const std::string& section, const ParamSpec& spec,
                              const toml::node& node, const std::string& problem) const {
    std::string unit = spec.unit.empty() || spec.unit == "1" ? "" : " [" + spec.unit + "]";
    SPHFDEM_FAIL(input, prefix(line) << "[" << section << "] " << spec.key << " = " << node_text(node)
                                     << ": " << problem << "; allowed: " << spec.allowed() << unit
                                     << " (" << spec.doc << ")");
  }

  ParamValue convert(const std::string& section, const ParamSpec& spec, const toml::node& node) const {
    const int line = static_cast<int>(node.source().begin.line);
    switch (spec.type) {
      case ParamType::real: {
        double v = 0.0;
        if (node.is_floating_point()) v = node.as_floating_point()->get();
        else if (node.is_integer()) v = static_cast<double>(node.as_integer()->get());
        else bad_value(line, section, spec, node, "wrong type, " + toml_type_name(node) + " was given");
        if (!std::isfinite(v)) bad_value(line, section, spec, node, "not a finite number");
        if (!spec.range.contains(v)) bad_value(line, section, spec, node, "out of range");
        return v;
      }
      case ParamType::integer: {
        if (!node.is_integer())
          bad_value(line, section, spec, node, "wrong type, " + toml_type_name(node) + " was given");
        const auto v = node.as_integer()->get();
        if (!spec.range.contains(static_cast<double>(v))) bad_value(line, section, spec, node, "out of range");
        return static_cast<long>(v);
      }
      case ParamType::boolean:
        if (!node.is_boolean())
          bad_value(line, section, spec, node, "wrong type, " + toml_type_name(node) + " was given");
        return node.as_boolean()->get();
      case ParamType::string:
        if (!node.is_string())
          bad_value(line, section, spec, node, "wrong type, " + toml_type_name(node) + " was given");
        return node.as_string()->get();
      case ParamType::choice: {
        if (!node.is_string())
          bad_value(line, section, spec, node, "wrong type, " + toml_type_name(node) + " was given");
        const std::string v = node.as_string()->get();
        if (std::find(spec.choices.begin(), spec.choices.end(), v) == spec.choices.end())
          bad_value(line, section, spec, node, "not an allowed choice" + suggestion(v, spec.choices));
        return v;
      }
      case ParamType::path: {
        if (!node.is_string())
          bad_value(line, section, spec, node, "wrong type, " + toml_type_name(node) + " was given");
        const std::filesystem::path given = node.as_string()->get();
        if (given.empty()) bad_value(line, section, spec, node, "empty path");
        const std::filesystem::path resolved =
            given.is_absolute() ? given : file.parent_path() / given;
        std::error_code ec;
        if (!std::filesystem::is_regular_file(resolved, ec))
          bad_value(line, section, spec, node, "file not found (looked for " + resolved.string() + ")");
        return std::filesystem::absolute(resolved).lexically_normal().string();
      }
    }
    SPHFDEM_FAIL(internal, "unhandled parameter type");
  }

  // Pass 2: every key of a section against its declaration.
  SectionValues read_section(const std::string& name, const toml::table& table, int header_line,
                             const SectionSchema& schema) const {
    SectionValues out;
    out.line = header_line;
    for (auto&& [key, node] : table) {
      const std::string k(key.str());
      const int line = static_cast<int>(key.source().begin.line);
      const ParamSpec* spec = schema.find(k);
      if (spec == nullptr) {
        std::vector<std::string> names;
        std::string list;
        for (const auto& p : schema.params) {
          names.push_back(p.key);
          list += (list.empty() ? "" : ", ") + p.key;
        }
        SPHFDEM_FAIL(input, prefix(line) << "[" << name << "] unknown key \"" << k << "\""
                                         << suggestion(k, names) << "; allowed keys: " << list);
      }
      out.values[k] = convert(name, *spec, node);
      out.lines[k] = line;
    }
    for (const auto& spec : schema.params) {
      if (!spec.default_value && !out.values.count(spec.key)) {
        const std::string unit = spec.unit.empty() || spec.unit == "1" ? "" : " [" + spec.unit + "]";
        SPHFDEM_FAIL(input, prefix(header_line) << "[" << name << "] missing required key \"" << spec.key
                                                << "\": " << spec.allowed() << unit << " (" << spec.doc << ")");
      }
    }
    return out;
  }
};

template <class T>
void take(const SectionBinding<T>& binding, const std::map<std::string, SectionValues>& sections,
          std::optional<T>& target, Scene& scene) {
  auto it = sections.find(binding.schema().name);
  if (it == sections.end()) return;
  target = binding.build(it->second);
  scene.echo[binding.schema().name] = binding.echo(*target);
}

// Pass 3: combinations that can be seen to be impossible before any step.
void check_combinations(const Scene& s, SceneUse use) {
  if (use == SceneUse::run) {
    const int systems = (s.spring_mass ? 1 : 0) + (s.bar ? 1 : 0);
    SPHFDEM_REQUIRE(input, systems > 0,
                    s.file.string() << ":1: nothing to simulate: a scene needs a [spring_mass] or a [bar] section");
    SPHFDEM_REQUIRE(input, systems == 1,
                    s.where("bar") << "[spring_mass] and [bar] in one scene: a scene holds one structure; "
                                      "split it into two scenes");
  }
  if (s.run.allow_unstable_dt) {
    SPHFDEM_REQUIRE(input, s.run.dt > 0.0,
                    s.where("run.allow_unstable_dt")
                        << "[run] allow_unstable_dt = true needs a fixed step: set [run] dt > 0 [s]");
  }
  if (s.bar) {
    const bool wants_file = s.bar->initial_displacement == "file";
    const bool has_file = !s.bar->initial_file.empty();
    SPHFDEM_REQUIRE(input, !wants_file || has_file,
                    s.where("bar.initial_displacement")
                        << "[bar] initial_displacement = \"file\" needs [bar] initial_file, a CSV with one "
                           "displacement [m] per node");
    SPHFDEM_REQUIRE(input, wants_file || !has_file,
                    s.where("bar.initial_file") << "[bar] initial_file is given but initial_displacement = \""
                                                << s.bar->initial_displacement
                                                << "\"; set initial_displacement = \"file\" or remove initial_file");
    SPHFDEM_REQUIRE(input, !(s.bar->fixed_end == "both" && s.bar->elements < 2),
                    s.where("bar.elements") << "[bar] elements = " << s.bar->elements
                                            << " with fixed_end = \"both\" leaves no free node; allowed: >= 2");
  }
  if (s.output.snapshot_interval > s.run.end_time) {
    SPHFDEM_FAIL(input, s.where("output.snapshot_interval")
                            << "[output] snapshot_interval = " << s.output.snapshot_interval
                            << " s exceeds [run] end_time = " << s.run.end_time
                            << " s; allowed: <= end_time (or 0 for the initial and final states)");
  }
}

Scene read_table(const toml::table& root, const std::filesystem::path& file, SceneUse use) {
  Reader reader{file};
  Scene scene;
  scene.file = file;
  scene.echo = nlohmann::json::object();

  std::vector<SectionSchema> schema = scene_schema();
  std::vector<std::string> names;
  std::string list;
  for (const auto& s : schema) {
    names.push_back(s.name);
    list += (list.empty() ? "[" : ", [") + s.name + "]";
  }

  std::map<std::string, SectionValues> sections;
  for (auto&& [key, node] : root) {
    const std::string k(key.str());
    const int line = static_cast<int>(key.source().begin.line);
    auto it = std::find_if(schema.begin(), schema.end(), [&](const SectionSchema& s) { return s.name == k; });
    if (it == schema.end()) {
      SPHFDEM_FAIL(input, reader.prefix(line) << "unknown section or top-level key \"" << k << "\""
                                              << suggestion(k, names) << "; allowed sections: " << list);
    }
    if (!node.is_table()) {
      SPHFDEM_FAIL(input, reader.prefix(line) << "\"" << k << "\" must be a section ([" << k
                                              << "] followed by its keys), not " << toml_type_name(node));
    }
    sections[k] = reader.read_section(k, *node.as_table(), line, *it);
    scene.lines[k] = line;
    for (const auto& [pk, pl] : sections[k].lines) scene.lines[k + "." + pk] = pl;
  }

  // [run] and [output] always exist (their keys have defaults but end_time is required, so a
  // run scene must name [run]); material-only files may leave [run] out.
  if (use == SceneUse::run) {
    SPHFDEM_REQUIRE(input, sections.count("run"),
                    file.string() << ":1: missing section [run] (it needs at least end_time [s])");
  }
  std::optional<RunParams> run;
  std::optional<OutputParams> output;
  take(run_binding(), sections, run, scene);
  take(output_binding(), sections, output, scene);
  if (!output) {
    output = output_binding().build(SectionValues{});
    scene.echo["output"] = output_binding().echo(*output);
  }
  if (run) scene.run = *run;
  scene.output = *output;
  take(spring_mass_binding(), sections, scene.spring_mass, scene);
  take(bar_binding(), sections, scene.bar, scene);
  take(material_binding(), sections, scene.material, scene);
  if (scene.run.name.empty()) scene.run.name = file.stem().string();
  if (run) scene.echo["run"]["name"] = scene.run.name;

  check_combinations(scene, use);
  return scene;
}

}  // namespace

Scene read_scene_string(const std::string& text, const std::filesystem::path& pretend_file, SceneUse use) {
  toml::table root;
  try {
    root = toml::parse(text, pretend_file.string());
  } catch (const toml::parse_error& e) {
    SPHFDEM_FAIL(input, pretend_file.string() << ":" << e.source().begin.line << ":" << e.source().begin.column
                                              << ": TOML syntax error: " << e.description());
  }
  return read_table(root, pretend_file, use);
}

Scene read_scene(const std::filesystem::path& file, SceneUse use) {
  std::ifstream in(file, std::ios::binary);
  SPHFDEM_REQUIRE(input, in.good(), file.string() << ": cannot open the scene file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return read_scene_string(buffer.str(), file, use);
}

}  // namespace sphfdem
