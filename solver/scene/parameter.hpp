#pragma once
// Declared scene parameters, in the manner of deal.II's ParameterHandler: every key is declared
// once, with type, unit, allowed range, default and a one-line doc, and bound to the member of
// a typed struct. The same declaration drives parsing, validation, defaults, `sphfdem schema`
// and the scene echo in run.json, so they cannot drift apart.
#include <array>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/types.hpp"

namespace sphfdem {

enum class ParamType { real, integer, boolean, string, choice, path, vec3, bool3 };

using ParamValue = std::variant<double, long, bool, std::string, Real3, Bool3>;

// An interval of allowed values; each end open, closed or absent.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_closed = false;
  bool hi_closed = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, true, true}; }
  static Range left_open(double lo, double hi) { return {lo, hi, false, true}; }

  bool contains(double v) const;
  std::string text() const;  // e.g. "> 0", "in [0, 1]", "any finite value"
};

struct ParamSpec {
  std::string key;
  ParamType type = ParamType::real;
  std::string unit;  // SI unit, "1" for dimensionless, "" for non-numeric
  Range range;
  std::vector<std::string> choices;  // for ParamType::choice
  std::optional<ParamValue> default_value;  // absent: the key is required
  std::string doc;

  std::string type_name() const;
  std::string allowed() const;  // what values are allowed, in words
  std::string default_text() const;
};

struct SectionSchema {
  std::string name;
  std::string doc;
  bool repeated = false;  // [[name]]: an array of tables, each one an instance
  std::vector<ParamSpec> params;
  const ParamSpec* find(const std::string& key) const;
};

// Values of one section as read from a file (after type checks), with their source lines.
struct SectionValues {
  int line = 0;  // line of the [section] header
  std::map<std::string, ParamValue> values;
  std::map<std::string, int> lines;
};

nlohmann::json to_json(const ParamValue& value);

// A section schema bound to the members of struct T.
template <class T>
class SectionBinding {
 public:
  SectionBinding(std::string name, std::string doc, bool repeated = false) {
    schema_.name = std::move(name), schema_.doc = std::move(doc), schema_.repeated = repeated;
  }

  SectionBinding& real(std::string key, double T::*member, std::string unit, Range range,
                       std::optional<double> def, std::string doc) {
    add({std::move(key), ParamType::real, std::move(unit), range, {}, wrap(def), std::move(doc)},
        member);
    return *this;
  }
  SectionBinding& integer(std::string key, long T::*member, std::string unit, Range range,
                          std::optional<long> def, std::string doc) {
    add({std::move(key), ParamType::integer, std::move(unit), range, {}, wrap(def), std::move(doc)},
        member);
    return *this;
  }
  SectionBinding& boolean(std::string key, bool T::*member, std::optional<bool> def, std::string doc) {
    add({std::move(key), ParamType::boolean, "", {}, {}, wrap(def), std::move(doc)}, member);
    return *this;
  }
  SectionBinding& text(std::string key, std::string T::*member, std::optional<std::string> def,
                       std::string doc) {
    add({std::move(key), ParamType::string, "", {}, {}, wrap(def), std::move(doc)}, member);
    return *this;
  }
  SectionBinding& choice(std::string key, std::string T::*member, std::vector<std::string> choices,
                         std::optional<std::string> def, std::string doc) {
    add({std::move(key), ParamType::choice, "", {}, std::move(choices), wrap(def), std::move(doc)},
        member);
    return *this;
  }
  // A choice stored as an enum: the scene names one of `choices`, the struct gets its value, so
  // no code past the reader compares strings (the echo writes the name back).
  template <class E>
    requires std::is_enum_v<E>
  SectionBinding& choice(std::string key, E T::*member, std::vector<std::pair<std::string, E>> choices, E def,
                         std::string doc) {
    std::vector<std::string> names;
    std::string def_name;
    for (const auto& [name, value] : choices) {
      names.push_back(name);
      if (value == def) def_name = name;
    }
    schema_.params.push_back({std::move(key), ParamType::choice, "", {}, std::move(names),
                              ParamValue(def_name), std::move(doc)});
    setters_.push_back([member, choices](T& t, const ParamValue& v) {
      const auto& name = std::get<std::string>(v);
      for (const auto& [n, value] : choices)
        if (n == name) t.*member = value;
    });
    getters_.push_back([member, choices](const T& t) {
      for (const auto& [n, value] : choices)
        if (value == t.*member) return ParamValue(n);
      return ParamValue(std::string());
    });
    return *this;
  }
  // Three reals, e.g. a point or a vector; each component must lie in range.
  SectionBinding& vec3(std::string key, Real3 T::*member, std::string unit, Range range, std::optional<Real3> def,
                       std::string doc) {
    add({std::move(key), ParamType::vec3, std::move(unit), range, {}, wrap(def), std::move(doc)}, member);
    return *this;
  }
  SectionBinding& bool3(std::string key, Bool3 T::*member, std::optional<Bool3> def, std::string doc) {
    add({std::move(key), ParamType::bool3, "", {}, {}, wrap(def), std::move(doc)}, member);
    return *this;
  }
  // A file path, relative to the scene file's folder; it must exist when given. An empty
  // default means "not given".
  SectionBinding& path(std::string key, std::string T::*member, std::string doc) {
    add({std::move(key), ParamType::path, "", {}, {}, ParamValue(std::string()), std::move(doc)},
        member);
    return *this;
  }

  const SectionSchema& schema() const { return schema_; }

  // Fills a T from validated values, defaults for the rest.
  T build(const SectionValues& given) const {
    T out{};
    for (std::size_t i = 0; i < schema_.params.size(); ++i) {
      const ParamSpec& spec = schema_.params[i];
      auto it = given.values.find(spec.key);
      setters_[i](out, it != given.values.end() ? it->second : *spec.default_value);
    }
    return out;
  }

  nlohmann::json echo(const T& value) const {
    nlohmann::json j = nlohmann::json::object();
    for (std::size_t i = 0; i < schema_.params.size(); ++i) {
      j[schema_.params[i].key] = to_json(getters_[i](value));
    }
    return j;
  }

 private:
  template <class V>
  static std::optional<ParamValue> wrap(const std::optional<V>& v) {
    if (!v) return std::nullopt;
    return ParamValue(*v);
  }
  template <class M>
  void add(ParamSpec spec, M T::*member) {
    schema_.params.push_back(std::move(spec));
    setters_.push_back([member](T& t, const ParamValue& v) { t.*member = std::get<M>(v); });
    getters_.push_back([member](const T& t) { return ParamValue(t.*member); });
  }

  SectionSchema schema_;
  std::vector<std::function<void(T&, const ParamValue&)>> setters_;
  std::vector<std::function<ParamValue(const T&)>> getters_;
};

}  // namespace sphfdem
