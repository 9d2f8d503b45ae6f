#include "core/state_hash.hpp"

#include <cstdio>

namespace sphfdem {

void StateHash::add_bytes(const unsigned char* bytes, std::size_t count) {
  constexpr std::uint64_t prime = 0x100000001b3ULL;  // FNV-1a 64-bit prime
  for (std::size_t i = 0; i < count; ++i) {
    state_ ^= bytes[i];
    state_ *= prime;
  }
}

void StateHash::add(std::span<const double> values) {
  add_bytes(reinterpret_cast<const unsigned char*>(values.data()), values.size_bytes());
}

void StateHash::add(std::span<const std::int64_t> values) {
  add_bytes(reinterpret_cast<const unsigned char*>(values.data()), values.size_bytes());
}

void StateHash::add(const std::string& text) {
  add_bytes(reinterpret_cast<const unsigned char*>(text.data()), text.size());
}

std::string StateHash::hex() const {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(state_));
  return buffer;
}

}  // namespace sphfdem
