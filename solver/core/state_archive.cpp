#include "core/state_archive.hpp"

namespace sphfdem {

namespace {
const char* type_name(StateArchive::Type t) {
  switch (t) {
    case StateArchive::Type::doubles: return "doubles";
    case StateArchive::Type::integers: return "integers";
    case StateArchive::Type::text: return "text";
    case StateArchive::Type::bytes: return "bytes";
  }
  return "?";
}
}  // namespace

void StateArchive::insert(const std::string& key, Record record) {
  SPHFDEM_VERIFY(!records_.count(key), "state archive: record \"" << key << "\" saved twice");
  records_.emplace(key, std::move(record));
}

void StateArchive::put(const std::string& key, std::span<const double> values) {
  Record r;
  r.type = Type::doubles;
  r.element_size = 8;
  r.data.resize(values.size() * sizeof(double));
  if (!values.empty()) std::memcpy(r.data.data(), values.data(), r.data.size());
  insert(key, std::move(r));
}

void StateArchive::put(const std::string& key, std::span<const std::int64_t> values) {
  Record r;
  r.type = Type::integers;
  r.element_size = 8;
  r.data.resize(values.size() * sizeof(std::int64_t));
  if (!values.empty()) std::memcpy(r.data.data(), values.data(), r.data.size());
  insert(key, std::move(r));
}

void StateArchive::put_text(const std::string& key, const std::string& text) {
  Record r;
  r.type = Type::text;
  r.element_size = 1;
  r.data = text;
  insert(key, std::move(r));
}

const StateArchive::Record& StateArchive::find(const std::string& key, Type type) const {
  const auto it = records_.find(key);
  SPHFDEM_REQUIRE(input, it != records_.end(),
                  source << ": the checkpoint has no record \"" << key
                         << "\"; it was written for another kind of scene or by another program version");
  SPHFDEM_REQUIRE(input, it->second.type == type,
                  source << ": record \"" << key << "\" holds " << type_name(it->second.type) << ", expected "
                         << type_name(type));
  return it->second;
}

std::vector<double> StateArchive::doubles(const std::string& key) const {
  std::vector<double> out;
  doubles_into(key, out, true);
  return out;
}

void StateArchive::doubles_into(const std::string& key, std::vector<double>& out, bool resize) const {
  const Record& r = find(key, Type::doubles);
  const std::size_t n = r.data.size() / sizeof(double);
  SPHFDEM_REQUIRE(input, resize || n == out.size(),
                  source << ": record \"" << key << "\" holds " << n << " values; this scene has " << out.size());
  out.resize(n);
  if (n > 0) std::memcpy(out.data(), r.data.data(), r.data.size());
}

std::vector<std::int64_t> StateArchive::integers(const std::string& key) const {
  const Record& r = find(key, Type::integers);
  std::vector<std::int64_t> out(r.data.size() / sizeof(std::int64_t));
  if (!out.empty()) std::memcpy(out.data(), r.data.data(), r.data.size());
  return out;
}

double StateArchive::real(const std::string& key) const {
  const Record& r = find(key, Type::doubles);
  SPHFDEM_REQUIRE(input, r.data.size() == sizeof(double), source << ": record \"" << key << "\" is not one number");
  double v = 0.0;
  std::memcpy(&v, r.data.data(), sizeof v);
  return v;
}

std::int64_t StateArchive::integer(const std::string& key) const {
  const Record& r = find(key, Type::integers);
  SPHFDEM_REQUIRE(input, r.data.size() == sizeof(std::int64_t),
                  source << ": record \"" << key << "\" is not one integer");
  std::int64_t v = 0;
  std::memcpy(&v, r.data.data(), sizeof v);
  return v;
}

std::string StateArchive::text(const std::string& key) const { return find(key, Type::text).data; }

}  // namespace sphfdem
