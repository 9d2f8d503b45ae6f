#pragma once
// Seeded random numbers from GSL's Mersenne Twister. GSL defines the sequence exactly, unlike
// std::uniform_real_distribution, whose output differs between standard libraries (DESIGN §4).
#include <gsl/gsl_rng.h>

#include <cstdint>

namespace sphfdem {

class Random {
 public:
  explicit Random(std::uint64_t seed);
  ~Random();
  Random(const Random&) = delete;
  Random& operator=(const Random&) = delete;
  Random(Random&&) noexcept;
  Random& operator=(Random&&) noexcept;

  double uniform();                       // in [0, 1)
  double uniform(double lo, double hi);   // in [lo, hi)

 private:
  gsl_rng* rng_;
};

}  // namespace sphfdem
