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
#include "fdem/cohesive_law.hpp"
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
    case toml::node_type::array: {
      os << "[";
      const toml::array& a = *node.as_array();
      for (std::size_t i = 0; i < a.size(); ++i) os << (i ? ", " : "") << node_text(*a.get(i));
      os << "]";
      break;
    }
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
  // Where a key or value came from: the scene file and line, or an override.
  std::string at(const toml::source_region& r) const {
    if (r.path && *r.path != file.string()) return file.string() + " (" + *r.path + "): ";
    return prefix(static_cast<int>(r.begin.line));
  }
  int line_of(const toml::source_region& r) const {
    return (r.path && *r.path != file.string()) ? 0 : static_cast<int>(r.begin.line);
  }

  [[noreturn]] void bad_value(const toml::source_region& where, const std::string& section, const ParamSpec& spec,
                              const toml::node& node, const std::string& problem) const {
    std::string unit = spec.unit.empty() || spec.unit == "1" ? "" : " [" + spec.unit + "]";
    SPHFDEM_FAIL(input, at(where) << "[" << section << "] " << spec.key << " = " << node_text(node)
                                     << ": " << problem << "; allowed: " << spec.allowed() << unit
                                     << " (" << spec.doc << ")");
  }

  ParamValue convert(const std::string& section, const ParamSpec& spec, const toml::node& node) const {
    const toml::source_region& line = node.source();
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
      case ParamType::vec3: {
        const toml::array* a = node.as_array();
        if (a == nullptr || a->size() != 3)
          bad_value(line, section, spec, node, a ? "needs exactly 3 components" : "wrong type, " + toml_type_name(node) + " was given");
        Real3 out{};
        for (std::size_t i = 0; i < 3; ++i) {
          const toml::node& c = *a->get(i);
          if (c.is_floating_point()) out[i] = c.as_floating_point()->get();
          else if (c.is_integer()) out[i] = static_cast<double>(c.as_integer()->get());
          else bad_value(line, section, spec, node, "component " + std::to_string(i + 1) + " is " + toml_type_name(c));
          if (!std::isfinite(out[i])) bad_value(line, section, spec, node, "component " + std::to_string(i + 1) + " is not finite");
          if (!spec.range.contains(out[i]))
            bad_value(line, section, spec, node, "component " + std::to_string(i + 1) + " out of range");
        }
        return out;
      }
      case ParamType::bool3: {
        const toml::array* a = node.as_array();
        if (a == nullptr || a->size() != 3)
          bad_value(line, section, spec, node, a ? "needs exactly 3 components" : "wrong type, " + toml_type_name(node) + " was given");
        Bool3 out{};
        for (std::size_t i = 0; i < 3; ++i) {
          const toml::node& c = *a->get(i);
          if (!c.is_boolean()) bad_value(line, section, spec, node, "component " + std::to_string(i + 1) + " is " + toml_type_name(c));
          out[i] = c.as_boolean()->get();
        }
        return out;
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
      const int line = line_of(key.source());
      const ParamSpec* spec = schema.find(k);
      if (spec == nullptr) {
        std::vector<std::string> names;
        std::string list;
        for (const auto& p : schema.params) {
          names.push_back(p.key);
          list += (list.empty() ? "" : ", ") + p.key;
        }
        SPHFDEM_FAIL(input, at(key.source()) << "[" << name << "] unknown key \"" << k << "\""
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

template <class T>
void take_all(const SectionBinding<T>& binding, const std::map<std::string, std::vector<SectionValues>>& sections,
              std::vector<T>& target, Scene& scene) {
  auto it = sections.find(binding.schema().name);
  if (it == sections.end()) return;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& values : it->second) {
    target.push_back(binding.build(values));
    list.push_back(binding.echo(target.back()));
  }
  scene.echo[binding.schema().name] = list;
}

// A box is a whole number of dp along each axis (within round-off), so that the lattice fills it.
bool whole_number_of(double length, double dp) {
  const double n = length / dp;
  return n >= 1.0 - 1e-9 && std::fabs(n - std::round(n)) <= 1e-6 * std::max(1.0, n);
}

// Names label force columns and messages: two sections of the lists that take a name (a fluid
// box and a wall box, say) may not share one.
void check_unique_names(const Scene& s) {
  std::vector<std::pair<std::string, std::string>> named;  // name, "list.index"
  auto add = [&](const char* list, std::size_t k, const std::string& name) {
    if (!name.empty()) named.push_back({name, std::string(list) + "." + std::to_string(k)});
  };
  for (std::size_t k = 0; k < s.fluid_boxes.size(); ++k) add("fluid_box", k, s.fluid_boxes[k].name);
  for (std::size_t k = 0; k < s.wall_boxes.size(); ++k) add("wall_box", k, s.wall_boxes[k].name);
  for (std::size_t k = 0; k < s.inflows.size(); ++k) add("inflow", k, s.inflows[k].name);
  for (std::size_t k = 0; k < s.surfaces.size(); ++k) add("surface", k, s.surfaces[k].name);
  auto at_line = [&](const std::string& key) {
    const std::string w = s.where(key);
    return w.substr(0, w.size() - 2);  // "file:line"
  };
  auto label = [&](const std::string& at) {
    const auto dot = at.find('.');
    return "[[" + at.substr(0, dot) + "]] #" + std::to_string(std::stoul(at.substr(dot + 1)) + 1);
  };
  for (std::size_t i = 0; i < named.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      SPHFDEM_REQUIRE(input, named[i].first != named[j].first,
                      s.where(named[i].second + ".name")
                          << label(named[i].second) << " name = \"" << named[i].first << "\" is also the name of "
                          << label(named[j].second) << " (" << at_line(named[j].second + ".name")
                          << "); names label force columns and messages: give each section its own name");
  if (s.structure)
    for (const auto& [name, at] : named)
      SPHFDEM_REQUIRE(input, name != "structure",
                      s.where(at + ".name") << label(at) << " name = \"structure\" is the name of the [structure]'s "
                                                           "contact surface and force columns; choose another");
}

// The flow's stable step must be a step a run can take: c0 so large that cfl h / c0 falls below
// the loop's stall limit (1e-14 of end_time), or that rho0 c0^2 overflows, is refused here
// rather than discovered as an instability at step 0.
void check_sound_speed(const Scene& s) {
  const SphParams& sph = *s.sph;
  const MaterialParams& m = *s.material;
  const double h = sph.h_over_dp * sph.dp, c0 = m.sound_speed;
  const double step = sph.cfl * h / c0, bulk = m.reference_density * c0 * c0;
  const double stall = 1e-14 * s.run.end_time;
  SPHFDEM_REQUIRE(input, std::isfinite(bulk) && step > stall,
                  s.where("material.sound_speed")
                      << "[material] sound_speed = " << c0 << " m/s makes the flow's stable step cfl h / c0 = " << step
                      << " s" << (std::isfinite(bulk) ? "" : " and the bulk modulus rho0 c0^2 overflow")
                      << ", which cannot advance a run of end_time = " << s.run.end_time
                      << " s (a step must exceed 1e-14 of it); allowed: at most " << sph.cfl * h / stall
                      << " m/s here (about 10 times the largest flow speed is the usual choice)");
}

// A soil's signal speed is its elastic law's, not a free parameter: a sound speed given beside
// E and nu would be a second, contradicting one. The walls' density from their extrapolated
// pressure (sph/wall_extrapolation.cpp) uses a linear EOS p = rho0 c^2 (rho / rho0 - 1) with it.
void derive_granular_wave_speed(Scene& s) {
  MaterialParams& m = *s.material;
  if (m.rheology != RheologyModel::drucker_prager) {
    SPHFDEM_REQUIRE(input, m.sound_speed > 0.0,
                    s.where("material") << "[material] needs sound_speed > 0 [m/s] (c0 of Eq. 19)");
    return;
  }
  SPHFDEM_REQUIRE(input, !s.lines.count("material.sound_speed"),
                  s.where("material.sound_speed")
                      << "[material] sound_speed = " << m.sound_speed
                      << " m/s: with rheology = \"drucker_prager\" the signal speed follows from youngs_modulus, "
                         "poisson_ratio and reference_density; remove it");
  SPHFDEM_REQUIRE(input, !s.lines.count("material.eos"),
                  s.where("material.eos") << "[material] eos: with rheology = \"drucker_prager\" the pressure is "
                                             "the stress tensor's, -tr(sigma) / 3; remove eos");
  SPHFDEM_REQUIRE(input, m.youngs_modulus > 0.0,
                  s.where("material") << "[material] rheology = \"drucker_prager\" needs youngs_modulus > 0 [Pa]");
  const double nu = m.poisson_ratio, E = m.youngs_modulus;
  const double K = E / (3.0 * (1.0 - 2.0 * nu)), G = E / (2.0 * (1.0 + nu));
  m.sound_speed = std::sqrt((K + 4.0 * G / 3.0) / m.reference_density);
  m.eos = EosModel::tait;
  m.tait_gamma = 1.0;
  s.echo["material"]["sound_speed"] = m.sound_speed;
  s.echo["material"]["eos"] = "tait";
  s.echo["material"]["tait_gamma"] = 1.0;
}

void check_sph(const Scene& s) {
  const SphParams& sph = *s.sph;
  SPHFDEM_REQUIRE(input, s.material.has_value(),
                  s.where("sph") << "[sph] needs a [material] section (density, EOS, rheology)");
  SPHFDEM_REQUIRE(input, s.domain.has_value(), s.where("sph") << "[sph] needs a [domain] section (min, max, periodic)");
  check_sound_speed(s);
  SPHFDEM_REQUIRE(input, !s.fluid_boxes.empty() || !s.inflows.empty(),
                  s.where("sph") << "[sph] needs at least one [[fluid_box]] or [[inflow]]");
  if (sph.viscosity_integration == ViscosityIntegration::implicit_euler) {
    // The implicit step's viscous forces on wall particles are not in the walls' reactions yet
    // (a structure's, or a report_force box's): refuse rather than report forces without them.
    // Surfaces are fine: their forces are the contact's, and the step's work is tallied.
    bool reported = false;
    for (const auto& b : s.wall_boxes) reported = reported || b.report_force;
    SPHFDEM_REQUIRE(input, !s.structure.has_value() && !reported,
                    s.where("sph.viscosity_integration")
                        << "[sph] viscosity_integration = \"implicit\" is not available with a [structure] or "
                           "[[wall_box]] report_force = true (their reactions do not include the implicit viscous "
                           "step yet); allowed there: \"explicit\"");
  }
  if (sph.sleep_speed > 0.0) {
    // Sleepers stand still and keep their state (SphSystem::update_sleep). What would move them
    // without a neighbour's speed or pressure to wake them, or what the frozen state would leave
    // out of a budget, is refused until it is handled.
    const std::string key = "sph.sleep_speed";
    auto refuse = [&](bool bad, const std::string& what) {
      SPHFDEM_REQUIRE(input, !bad,
                      s.where(key) << "[sph] sleep_speed = " << sph.sleep_speed << " m/s (sleeping deposits) is not "
                                   << "available with " << what << " yet; allowed there: sleep_speed = 0 (off)");
    };
    refuse(s.structure.has_value(), "a [structure] (its blocks would push sleepers that nothing wakes)");
    refuse(sph.viscosity_integration == ViscosityIntegration::implicit_euler,
           "[sph] viscosity_integration = \"implicit\"");
    refuse(sph.pair_viscosity == PairViscosity::pair_shear_rate && s.material &&
               s.material->rheology == RheologyModel::bingham,
           "[sph] pair_viscosity = \"pair_shear_rate\" (a sleeper's velocity gradient is not kept)");
    refuse(s.material && s.material->rheology == RheologyModel::drucker_prager,
           "[material] rheology = \"drucker_prager\" (a soil's stress would have to sleep too)");
    refuse(s.material && s.material->eos == EosModel::us_up && s.material->gruneisen_gamma0 != 0.0,
           "an EOS that depends on the internal energy (a sleeper's share of the heating would be lost)");
    for (std::size_t k = 0; k < s.wall_boxes.size(); ++k) {
      const BoxParams& b = s.wall_boxes[k];
      refuse(b.velocity[0] != 0.0 || b.velocity[1] != 0.0 || b.velocity[2] != 0.0,
             "a moving [[wall_box]] (#" + std::to_string(k + 1) + " \"" + b.name + "\")");
    }
    const Real3& g = sph.body_acceleration;
    refuse(g[0] == 0.0 && g[1] == 0.0 && g[2] == 0.0,
           "no body force (a deposit at rest is one that gravity holds; the wake test measures pressure in layers "
           "of its head)");
  }
  for (std::size_t i = 0; i < s.inflows.size(); ++i) {
    const InflowParams& f = s.inflows[i];
    const std::string key = "inflow." + std::to_string(i);
    const bool file = !f.hydrograph.empty();
    const bool tri = f.triangular_volume > 0.0 || f.triangular_duration > 0.0 || f.triangular_peak_time > 0.0;
    SPHFDEM_REQUIRE(input, file != tri,
                    s.where(key) << "[[inflow]] #" << i + 1
                                 << " needs exactly one hydrograph: a hydrograph file, or triangular_volume [m^3], "
                                    "triangular_duration [s] and triangular_peak_time [s]");
    if (tri) {
      SPHFDEM_REQUIRE(input, f.triangular_volume > 0.0 && f.triangular_duration > 0.0 &&
                                 f.triangular_peak_time > 0.0 && f.triangular_peak_time < f.triangular_duration,
                      s.where(key) << "[[inflow]] #" << i + 1
                                   << " triangular hydrograph: volume > 0, duration > 0 and 0 < peak_time < duration");
    }
    auto norm = [](const Real3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
    const double nn = norm(f.normal), nt = norm(f.tangent);
    SPHFDEM_REQUIRE(input, nn > 0.0 && nt > 0.0,
                    s.where(key + ".normal") << "[[inflow]] #" << i + 1 << ": normal and tangent must not be zero");
    const double dot = (f.normal[0] * f.tangent[0] + f.normal[1] * f.tangent[1] + f.normal[2] * f.tangent[2]) / (nn * nt);
    SPHFDEM_REQUIRE(input, std::fabs(dot) < 1e-6,
                    s.where(key + ".tangent") << "[[inflow]] #" << i + 1 << ": tangent is not perpendicular to normal "
                                              << "(cosine " << dot << ")");
  }
  const MaterialParams& m = *s.material;
  if (m.eos == EosModel::us_up) {
    SPHFDEM_REQUIRE(input, s.lines.count("material.us_up_slope"),
                    s.where("material") << "[material] eos = \"us_up\" needs us_up_slope (s of Us = c0 + s Up, 1)");
  }
  if (m.rheology == RheologyModel::bingham) {
    SPHFDEM_REQUIRE(input, m.eta0 > 0.0,
                    s.where("material") << "[material] rheology = \"bingham\" needs eta0 > 0 [Pa s] (Eq. 21)");
    SPHFDEM_REQUIRE(input, m.consistency > 0.0,
                    s.where("material") << "[material] rheology = \"bingham\" needs consistency > 0 [Pa s^n] (Eq. 21)");
  }
  SPHFDEM_REQUIRE(input, m.rheology == RheologyModel::drucker_prager || m.stress_diffusion == 0.0,
                  s.where("material.stress_diffusion")
                      << "[material] stress_diffusion = " << m.stress_diffusion
                      << " diffuses a soil's stress tensor; this material has none (it needs rheology = "
                         "\"drucker_prager\"); remove it");
  if (m.rheology == RheologyModel::drucker_prager) {
    SPHFDEM_REQUIRE(input, !s.structure,
                    s.where("material.rheology") << "[material] rheology = \"drucker_prager\" with a [structure]: "
                                                    "the soil is not coupled to FDEM blocks yet (issue 17); use "
                                                    "bingham, or walls and surfaces");
    SPHFDEM_REQUIRE(input, m.dilatancy_angle <= m.friction_angle,
                    s.where("material.dilatancy_angle")
                        << "[material] dilatancy_angle = " << m.dilatancy_angle
                        << " deg exceeds friction_angle = " << m.friction_angle
                        << " deg: the plastic work would be negative (need 0 <= psi <= phi)");
    // A soil of constant density never evolves its density: a diffusion of it would do nothing
    // but cost a term in every pair and book a work that was not done.
    SPHFDEM_REQUIRE(input, m.soil_density != SoilDensity::constant || s.sph->density_diffusion == 0.0,
                    s.where("sph.density_diffusion")
                        << "[sph] density_diffusion = " << s.sph->density_diffusion
                        << ": with [material] soil_density = \"constant\" (the default) the soil keeps its density, "
                           "so there is nothing to diffuse; remove it, or set soil_density = \"continuity\"");
  }
  // Coulomb walls (sph/wall_friction.hpp) take a soil's normal reaction for their friction;
  // the reported force of a box would not hold the friction, which acts in the kicks.
  for (std::size_t k = 0; k < s.wall_boxes.size(); ++k) {
    const BoxParams& b = s.wall_boxes[k];
    const std::string key = "wall_box." + std::to_string(k);
    if (b.slip == WallSlip::no_slip) {
      SPHFDEM_REQUIRE(input, b.friction == 0.0,
                      s.where(key + ".friction") << "[[wall_box]] friction = " << b.friction
                                                 << " on a no-slip wall does nothing; set slip = \"coulomb\" (a soil), "
                                                    "or remove friction");
      continue;
    }
    SPHFDEM_REQUIRE(input, m.rheology == RheologyModel::drucker_prager,
                    s.where(key + ".slip") << "[[wall_box]] slip = \"coulomb\" takes the normal reaction of a soil; "
                                              "it needs [material] rheology = \"drucker_prager\" (a fluid's walls are "
                                              "no-slip, or use a [[surface]] with friction)");
    SPHFDEM_REQUIRE(input, !(b.report_force && b.friction > 0.0),
                    s.where(key + ".report_force")
                        << "[[wall_box]] report_force with slip = \"coulomb\" and friction = " << b.friction
                        << ": the reported force would leave out the friction, which acts in the kicks; report a "
                           "smooth wall (friction = 0), or use a [[surface]] with friction, whose force holds it");
  }
  const DomainParams& d = *s.domain;
  const double support = 2.0 * sph.h_over_dp * sph.dp;
  const char* axis = "xyz";
  for (int a = 0; a < 3; ++a) {
    SPHFDEM_REQUIRE(input, d.max[a] > d.min[a],
                    s.where("domain.max") << "[domain] max[" << axis[a] << "] = " << d.max[a] << " m is not above min = "
                                          << d.min[a] << " m");
    if (d.periodic[a]) {
      const double len = d.max[a] - d.min[a];
      SPHFDEM_REQUIRE(input, whole_number_of(len, sph.dp),
                      s.where("domain.periodic") << "[domain] periodic along " << axis[a] << ": the length " << len
                                                 << " m is not a whole number of dp = " << sph.dp << " m");
      SPHFDEM_REQUIRE(input, len >= 3.0 * support * (1.0 - 1e-12),
                      s.where("domain.periodic") << "[domain] periodic along " << axis[a] << ": the length " << len
                                                 << " m is below 3 kernel supports (3 x 2h = " << 3.0 * support
                                                 << " m); allowed: >= " << 3.0 * support << " m");
    }
  }
  auto check_box = [&](const BoxParams& b, const std::string& key) {
    const std::string label = "[" + key.substr(0, key.find('.')) + "] " + (b.name.empty() ? "" : b.name + ": ");
    for (int a = 0; a < 3; ++a) {
      const double len = b.max[a] - b.min[a];
      // The lattice puts sites at min + (i + 1/2) dp below max: a box shorter than dp is empty.
      SPHFDEM_REQUIRE(input, len >= sph.dp * (1.0 - 1e-9),
                      s.where(key) << label << "extent along " << axis[a] << " is " << len
                                   << " m, less than one particle spacing dp = " << sph.dp << " m");
      if (d.periodic[a] && len < d.max[a] - d.min[a] - 1e-9 * sph.dp) {
        SPHFDEM_REQUIRE(input, whole_number_of(len, sph.dp),
                        s.where(key) << label << "extent along the periodic axis " << axis[a] << " is " << len
                                     << " m, not a whole number of dp = " << sph.dp << " m");
      }
      SPHFDEM_REQUIRE(input, b.min[a] >= d.min[a] - 1e-9 * sph.dp && b.max[a] <= d.max[a] + 1e-9 * sph.dp,
                      s.where(key) << label << "the box leaves the [domain] along " << axis[a]);
    }
  };
  for (std::size_t i = 0; i < s.fluid_boxes.size(); ++i) check_box(s.fluid_boxes[i], "fluid_box." + std::to_string(i));
  for (std::size_t i = 0; i < s.wall_boxes.size(); ++i) check_box(s.wall_boxes[i], "wall_box." + std::to_string(i));
  auto overlap = [](const BoxParams& a, const BoxParams& b) {
    for (int k = 0; k < 3; ++k) {
      if (std::min(a.max[k], b.max[k]) - std::max(a.min[k], b.min[k]) <= 1e-12) return false;
    }
    return true;
  };
  for (std::size_t i = 0; i < s.fluid_boxes.size(); ++i) {
    for (std::size_t j = 0; j < s.wall_boxes.size(); ++j) {
      SPHFDEM_REQUIRE(input, !overlap(s.fluid_boxes[i], s.wall_boxes[j]),
                      s.where("wall_box." + std::to_string(j)) << "[[wall_box]] #" << j + 1 << " overlaps [[fluid_box]] #"
                                                               << i + 1 << ": particles would sit on top of each other");
    }
  }
}

// Pass 3: combinations that can be seen to be impossible before any step.
void check_combinations(const Scene& s, SceneUse use) {
  if (use == SceneUse::run) {
    // [sph] with [structure] is the coupled model (the flow strikes the blocks): one system.
    const int systems = (s.spring_mass ? 1 : 0) + (s.bar ? 1 : 0) + (s.sph || s.structure ? 1 : 0);
    SPHFDEM_REQUIRE(input, systems > 0,
                    s.file.string() << ":1: nothing to simulate: a scene needs a [spring_mass], a [bar], an [sph] "
                                       "or a [structure] section");
    SPHFDEM_REQUIRE(input, systems == 1,
                    s.where(s.sph ? "sph" : s.structure ? "structure" : "bar")
                        << "[spring_mass], [bar] and [sph]/[structure] are exclusive in one scene; split it into "
                           "separate scenes");
  }
  if (s.structure) {
    SPHFDEM_REQUIRE(input, s.cohesive.has_value(),
                    s.where("structure") << "[structure] needs a [cohesive] section: the law of the interfaces "
                                            "between its blocks");
    const auto& st = *s.structure;
    if (st.blocks == BlockGenerator::gmsh) {
      SPHFDEM_REQUIRE(input, !st.mesh_file.empty(),
                      s.where("structure.blocks") << "[structure] blocks = \"gmsh\" needs mesh_file, a Gmsh mesh "
                                                     "(MSH 4.1 ASCII) whose physical volumes are the blocks");
    } else {
      SPHFDEM_REQUIRE(input, st.mesh_file.empty(),
                      s.where("structure.mesh_file") << "[structure] mesh_file is given but blocks = \""
                                                     << (st.blocks == BlockGenerator::voronoi ? "voronoi" : "box_grid")
                                                     << "\"; set blocks = \"gmsh\" or remove mesh_file");
      SPHFDEM_REQUIRE(input, st.block_size > 0.0,
                      s.where("structure") << "[structure] blocks = \""
                                           << (st.blocks == BlockGenerator::voronoi ? "voronoi" : "box_grid")
                                           << "\" needs block_size > 0 [m] and the box min, max [m]");
    }
    for (int d = 0; d < 3 && st.blocks != BlockGenerator::gmsh; ++d) {
      SPHFDEM_REQUIRE(input, st.max[d] - st.min[d] >= st.block_size * (1.0 - 1e-9),
                      s.where("structure.max") << "[structure] max - min along " << "xyz"[d] << " is "
                                               << st.max[d] - st.min[d] << " m, less than block_size = "
                                               << st.block_size << " m; allowed: at least one block per axis");
    }
  }
  if (s.cohesive) {
    CohesiveProperties p{s.cohesive->stiffness,     s.cohesive->normal_strength, s.cohesive->shear_strength,
                         s.cohesive->mode_I_energy, s.cohesive->mode_II_energy,
                         s.cohesive->criterion,
                         s.cohesive->exponent};
    validate(p, s.where("cohesive.stiffness") + "[cohesive] ");
  }
  if (s.sph) check_sph(s);
  check_unique_names(s);
  if (s.material && s.material->friction_angle > 0.0) {
    SPHFDEM_REQUIRE(input, s.material->rheology != RheologyModel::newtonian,
                    s.where("material.friction_angle") << "[material] friction_angle = " << s.material->friction_angle
                                                       << " deg needs rheology = \"bingham\" (it makes the yield "
                                                          "stress grow with pressure) or \"drucker_prager\"");
  }
  for (const char* section : {"domain", "fluid_box", "wall_box", "inflow", "surface"}) {
    const std::string name = section;
    const bool present = name == "domain"      ? s.domain.has_value()
                         : name == "fluid_box" ? !s.fluid_boxes.empty()
                         : name == "wall_box"  ? !s.wall_boxes.empty()
                         : name == "inflow"    ? !s.inflows.empty()
                                               : !s.surfaces.empty();
    SPHFDEM_REQUIRE(input, !present || s.sph.has_value(),
                    s.where(std::string(section) == "domain" ? "domain" : std::string(section) + ".0")
                        << "[" << section << "] is given but there is no [sph] section to use it");
  }
  if (s.terrain) {
    const TerrainParams& t = *s.terrain;
    SPHFDEM_REQUIRE(input, s.sph.has_value(), s.where("terrain") << "[terrain] is given but there is no [sph] section to use it");
    SPHFDEM_REQUIRE(input, !t.file.empty(), s.where("terrain") << "[terrain] needs file, a DEM raster (.asc or .tif)");
    SPHFDEM_REQUIRE(input, !t.crop || (t.x_max > t.x_min && t.y_max > t.y_min),
                    s.where("terrain.crop") << "[terrain] crop = true needs x_max > x_min and y_max > y_min [m]; "
                                               "given x in [" << t.x_min << ", " << t.x_max << "], y in ["
                                            << t.y_min << ", " << t.y_max << "]");
    for (const SurfaceParams& f : s.surfaces)
      SPHFDEM_REQUIRE(input, f.name != "terrain",
                      s.where("terrain") << "[[surface]] name \"terrain\" is the [terrain]'s force columns; choose another");
  }
  for (std::size_t i = 0; i < s.surfaces.size(); ++i) {
    const SurfaceParams& f = s.surfaces[i];
    const std::string at = "surface." + std::to_string(i);
    if (f.kind == SurfaceKind::file) {
      SPHFDEM_REQUIRE(input, !f.file.empty(),
                      s.where(at) << "[[surface]] #" << i + 1 << " kind = \"file\" needs file, an STL or OBJ mesh");
    } else if (f.kind == SurfaceKind::rectangle) {
      const Vec3 e1(f.edge1[0], f.edge1[1], f.edge1[2]), e2(f.edge2[0], f.edge2[1], f.edge2[2]);
      SPHFDEM_REQUIRE(input, e1.cross(e2).norm() > 0.0,
                      s.where(at) << "[[surface]] #" << i + 1 << " rectangle needs two non-parallel, non-zero edges "
                                  << "edge1 and edge2 [m]");
    } else {
      for (int d = 0; d < 3; ++d)
        SPHFDEM_REQUIRE(input, f.max[d] > f.min[d],
                        s.where(at) << "[[surface]] #" << i + 1 << " box needs max > min along " << "xyz"[d]);
    }
    for (std::size_t j = 0; j < i; ++j)
      SPHFDEM_REQUIRE(input, f.name.empty() || f.name != s.surfaces[j].name,
                      s.where(at + ".name") << "[[surface]] name \"" << f.name << "\" is used twice");
  }
  if (s.run.allow_unstable_dt) {
    SPHFDEM_REQUIRE(input, s.run.dt > 0.0,
                    s.where("run.allow_unstable_dt")
                        << "[run] allow_unstable_dt = true needs a fixed step: set [run] dt > 0 [s]");
  }
  if (s.bar) {
    const bool wants_file = s.bar->initial_displacement == BarInitialDisplacement::file;
    const bool has_file = !s.bar->initial_file.empty();
    SPHFDEM_REQUIRE(input, !wants_file || has_file,
                    s.where("bar.initial_displacement")
                        << "[bar] initial_displacement = \"file\" needs [bar] initial_file, a CSV with one "
                           "displacement [m] per node");
    SPHFDEM_REQUIRE(input, wants_file || !has_file,
                    s.where("bar.initial_file") << "[bar] initial_file is given but initial_displacement = \""
                                                << (s.bar->initial_displacement == BarInitialDisplacement::random ? "random" : "first_mode")
                                                << "\"; set initial_displacement = \"file\" or remove initial_file");
    SPHFDEM_REQUIRE(input, !(s.bar->fixed_end == BarFixedEnd::both && s.bar->elements < 2),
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
  std::map<std::string, std::vector<SectionValues>> repeated;
  for (auto&& [key, node] : root) {
    const std::string k(key.str());
    const int line = reader.line_of(key.source());
    auto it = std::find_if(schema.begin(), schema.end(), [&](const SectionSchema& s) { return s.name == k; });
    if (it == schema.end()) {
      SPHFDEM_FAIL(input, reader.at(key.source()) << "unknown section or top-level key \"" << k << "\""
                                                  << suggestion(k, names) << "; allowed sections: " << list);
    }
    if (it->repeated) {
      SPHFDEM_REQUIRE(input, node.is_array_of_tables(),
                      reader.at(key.source()) << "\"" << k << "\" is a list of sections: write each one as [[" << k
                                              << "]] followed by its keys");
      std::size_t index = 0;
      for (auto& element : *node.as_array()) {
        const int el_line = reader.line_of(element.source());
        const std::string label = k + " #" + std::to_string(index + 1);
        repeated[k].push_back(reader.read_section(label, *element.as_table(), el_line, *it));
        const std::string base = k + "." + std::to_string(index);
        scene.lines[base] = el_line;
        for (const auto& [pk, pl] : repeated[k].back().lines) scene.lines[base + "." + pk] = pl;
        ++index;
      }
      continue;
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
  if (scene.material) derive_granular_wave_speed(scene);
  take(sph_binding(), sections, scene.sph, scene);
  take(domain_binding(), sections, scene.domain, scene);
  take_all(fluid_box_binding(), repeated, scene.fluid_boxes, scene);
  take_all(wall_box_binding(), repeated, scene.wall_boxes, scene);
  take_all(inflow_binding(), repeated, scene.inflows, scene);
  take_all(surface_binding(), repeated, scene.surfaces, scene);
  take(terrain_binding(), sections, scene.terrain, scene);
  take(structure_binding(), sections, scene.structure, scene);
  take(cohesive_binding(), sections, scene.cohesive, scene);
  if (scene.run.name.empty()) scene.run.name = file.stem().string();
  if (run) scene.echo["run"]["name"] = scene.run.name;

  check_combinations(scene, use);
  return scene;
}

}  // namespace

void apply_override(toml::table& root, const std::string& text, const std::filesystem::path& file) {
  const auto eq = text.find('=');
  SPHFDEM_REQUIRE(input, eq != std::string::npos && eq > 0,
                  "override \"" << text << "\" must read section.key=value, e.g. sph.dp=0.01");
  std::string path = text.substr(0, eq);
  path.erase(path.find_last_not_of(' ') + 1);
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  SPHFDEM_REQUIRE(input, parts.size() == 2 || parts.size() == 3,
                  "override \"" << text << "\": the key must be section.key or section.index.key");
  toml::table snippet;
  const std::string origin = "override " + path;
  try {
    snippet = toml::parse("value = " + text.substr(eq + 1), origin);
  } catch (const toml::parse_error& e) {
    SPHFDEM_FAIL(input, file.string() << " (" << origin << "): the value is not valid TOML: " << e.description());
  }
  toml::node* value = snippet.get("value");
  toml::table* section = nullptr;
  if (parts.size() == 2) {
    if (!root.contains(parts[0])) root.insert(parts[0], toml::table{});
    section = root.get(parts[0])->as_table();
    SPHFDEM_REQUIRE(input, section != nullptr, "override \"" << text << "\": " << parts[0] << " is not a section");
  } else {
    // The index is digits only: std::stoul would throw std::invalid_argument (not an Error) on
    // "fluid_box.x.name", and wrap "-1" to a huge index (found by fuzzing, issue 14).
    const std::string& digits = parts[1];
    SPHFDEM_REQUIRE(input, !digits.empty() && digits.size() <= 9 &&
                               digits.find_first_not_of("0123456789") == std::string::npos,
                    "override \"" << text << "\": the index \"" << digits << "\" of [[" << parts[0]
                                   << "]] must be a whole number counting from 0, e.g. " << parts[0] << ".0."
                                   << parts[2]);
    const std::size_t index = static_cast<std::size_t>(std::stoul(digits));
    toml::array* list = root.contains(parts[0]) ? root.get(parts[0])->as_array() : nullptr;
    SPHFDEM_REQUIRE(input, list != nullptr && index < list->size(),
                    "override \"" << text << "\": the scene has no [[" << parts[0] << "]] number " << index
                                   << " (counting from 0)");
    // An array of values, not of tables ("a = [1, 2]"), has no sections to set a key in: the
    // element is no table, and writing through it was a null dereference (found by fuzzing).
    section = list->get(index)->as_table();
    SPHFDEM_REQUIRE(input, section != nullptr,
                    "override \"" << text << "\": " << parts[0] << " is not a list of sections ([[" << parts[0]
                                   << "]]), so " << parts[0] << "." << index << " has no keys to set");
  }
  SPHFDEM_VERIFY(value != nullptr, "override \"" << text << "\": the parsed snippet has no value");
  section->insert_or_assign(parts.back(), std::move(*value));
}

Scene read_scene_string(const std::string& text, const std::filesystem::path& pretend_file, SceneUse use,
                        const SceneOverrides& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, pretend_file.string());
  } catch (const toml::parse_error& e) {
    SPHFDEM_FAIL(input, pretend_file.string() << ":" << e.source().begin.line << ":" << e.source().begin.column
                                              << ": TOML syntax error: " << e.description());
  }
  for (const auto& o : overrides) apply_override(root, o, pretend_file);
  Scene scene = read_table(root, pretend_file, use);
  if (!overrides.empty()) scene.echo["overrides"] = overrides;
  return scene;
}

Scene read_scene(const std::filesystem::path& file, SceneUse use, const SceneOverrides& overrides) {
  std::ifstream in(file, std::ios::binary);
  SPHFDEM_REQUIRE(input, in.good(), file.string() << ": cannot open the scene file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return read_scene_string(buffer.str(), file, use, overrides);
}

}  // namespace sphfdem
