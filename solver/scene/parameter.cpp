#include "scene/parameter.hpp"

#include <cmath>
#include <sstream>

namespace sphfdem {

namespace {
std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
}  // namespace

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  const bool lo_ok = lo_closed ? v >= lo : v > lo;
  const bool hi_ok = hi_closed ? v <= hi : v < hi;
  return lo_ok && hi_ok;
}

std::string Range::text() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (!has_lo && !has_hi) return "any finite value";
  if (has_lo && !has_hi) return std::string(lo_closed ? ">= " : "> ") + number(lo);
  if (!has_lo && has_hi) return std::string(hi_closed ? "<= " : "< ") + number(hi);
  return "in " + std::string(lo_closed ? "[" : "(") + number(lo) + ", " + number(hi) +
         (hi_closed ? "]" : ")");
}

std::string ParamSpec::type_name() const {
  switch (type) {
    case ParamType::real: return "real";
    case ParamType::integer: return "integer";
    case ParamType::boolean: return "boolean";
    case ParamType::string: return "string";
    case ParamType::choice: return "choice";
    case ParamType::path: return "path";
    case ParamType::vec3: return "3 reals";
    case ParamType::bool3: return "3 bools";
  }
  return "?";
}

std::string ParamSpec::allowed() const {
  switch (type) {
    case ParamType::real: return "a real number " + range.text();
    case ParamType::integer: return "a whole number " + range.text();
    case ParamType::boolean: return "true or false";
    case ParamType::string: return "a string";
    case ParamType::path: return "a path to an existing file, relative to the scene file";
    case ParamType::vec3: return "an array of 3 real numbers, each " + range.text();
    case ParamType::bool3: return "an array of 3 booleans";
    case ParamType::choice: {
      std::string s = "one of";
      for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", \"" : " \"") + choices[i] + "\"";
      return s;
    }
  }
  return "?";
}

std::string ParamSpec::default_text() const {
  if (!default_value) return "(required)";
  return to_json(*default_value).dump();
}

const ParamSpec* SectionSchema::find(const std::string& key) const {
  for (const auto& p : params) {
    if (p.key == key) return &p;
  }
  return nullptr;
}

nlohmann::json to_json(const ParamValue& value) {
  return std::visit([](const auto& v) { return nlohmann::json(v); }, value);
}

}  // namespace sphfdem
