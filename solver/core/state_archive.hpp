#pragma once
// A named bag of the exact bytes of a run's state, for checkpoints (io/checkpoint.hpp writes it
// to a file; model/checkpointing.hpp says what a run puts in it). Each class that owns state
// saves and restores its own records beside its code (save_state / restore_state), under a
// prefix its owner hands it, so no module needs to know the file format and the archive knows
// nothing of physics. Values are kept as their bytes: doubles round-trip bit for bit.
//
// It lives in core so that every module (sph, fdem, contact, time) may use it under the include
// rule (scripts/check_layering.cmake): none of them may include io/.
#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace sphfdem {

class StateArchive {
 public:
  // What a record holds; the reader checks it, so a record read as the wrong type is refused.
  enum class Type : std::uint8_t { doubles = 1, integers = 2, text = 3, bytes = 4 };
  struct Record {
    Type type = Type::bytes;
    std::uint32_t element_size = 1;  // bytes per element (8 for doubles and integers, 1 for text)
    std::string data;
  };

  // Where the archive came from ("run/checkpoints/checkpoint_000000000120.ckpt"), for messages.
  std::string source;

  void put(const std::string& key, std::span<const double> values);
  void put(const std::string& key, std::span<const std::int64_t> values);
  void put_real(const std::string& key, double value) { put(key, std::span<const double>(&value, 1)); }
  void put_integer(const std::string& key, std::int64_t value) { put(key, std::span<const std::int64_t>(&value, 1)); }
  void put_text(const std::string& key, const std::string& text);
  // The bytes of a vector of plain structs (records of contacts, cohesive points' histories).
  // Only for checkpoints read back by the same program version (the reader checks it): the
  // layout of T is the compiler's.
  template <class T> void put_raw(const std::string& key, const std::vector<T>& values) {
    static_assert(std::is_standard_layout_v<T>, "put_raw: plain structs only");
    Record r;
    r.type = Type::bytes;
    r.element_size = static_cast<std::uint32_t>(sizeof(T));
    r.data.resize(values.size() * sizeof(T));
    if (!values.empty()) std::memcpy(static_cast<void*>(r.data.data()), static_cast<const void*>(values.data()), r.data.size());
    insert(key, std::move(r));
  }

  bool has(const std::string& key) const { return records_.count(key) != 0; }
  // Each throws Error(input) naming the archive's source and the key when the record is absent
  // or of another type or size.
  std::vector<double> doubles(const std::string& key) const;
  // The record into `out`, which must already have its size (the build sized it): a
  // checkpoint of another particle count or mesh is refused, not silently resized.
  void doubles_into(const std::string& key, std::vector<double>& out, bool resize = false) const;
  std::vector<std::int64_t> integers(const std::string& key) const;
  double real(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  std::string text(const std::string& key) const;
  template <class T> void raw_into(const std::string& key, std::vector<T>& out) const {
    static_assert(std::is_standard_layout_v<T>, "raw_into: plain structs only");
    const Record& r = find(key, Type::bytes);
    SPHFDEM_REQUIRE(input, r.element_size == sizeof(T) && r.data.size() % sizeof(T) == 0,
                    source << ": record \"" << key << "\" holds elements of " << r.element_size
                           << " bytes; this program's are " << sizeof(T) << " bytes");
    out.resize(r.data.size() / sizeof(T));
    if (!out.empty()) std::memcpy(static_cast<void*>(out.data()), static_cast<const void*>(r.data.data()), r.data.size());
  }

  const std::map<std::string, Record>& records() const { return records_; }
  void insert(const std::string& key, Record record);

 private:
  const Record& find(const std::string& key, Type type) const;
  std::map<std::string, Record> records_;  // ordered by key: the file's order is fixed
};

}  // namespace sphfdem
