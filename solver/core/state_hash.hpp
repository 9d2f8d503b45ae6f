#pragma once
// A 64-bit FNV-1a hash over the exact bytes of the final state arrays. Not cryptographic: it
// exists so that result.json can prove two runs are bit-identical (DESIGN.md §4).
#include <cstdint>
#include <span>
#include <string>

namespace sphfdem {

class StateHash {
 public:
  void add(std::span<const double> values);
  void add(std::span<const std::int64_t> values);
  void add(const std::string& text);
  std::uint64_t value() const { return state_; }
  std::string hex() const;

 private:
  void add_bytes(const unsigned char* bytes, std::size_t count);
  std::uint64_t state_ = 0xcbf29ce484222325ULL;  // FNV-1a 64-bit offset basis
};

}  // namespace sphfdem
