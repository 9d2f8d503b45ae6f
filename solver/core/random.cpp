#include "core/random.hpp"

#include <gsl/gsl_rng.h>

#include <utility>

#include "core/error.hpp"

namespace sphfdem {

Random::Random(std::uint64_t seed) : rng_(gsl_rng_alloc(gsl_rng_mt19937)) {
  SPHFDEM_VERIFY(rng_ != nullptr, "could not allocate the GSL random number generator");
  gsl_rng_set(rng_, static_cast<unsigned long>(seed));
}

Random::~Random() {
  if (rng_ != nullptr) gsl_rng_free(rng_);
}

Random::Random(Random&& other) noexcept : rng_(std::exchange(other.rng_, nullptr)) {}

Random& Random::operator=(Random&& other) noexcept {
  std::swap(rng_, other.rng_);
  return *this;
}

double Random::uniform() { return gsl_rng_uniform(rng_); }

double Random::uniform(double lo, double hi) { return lo + (hi - lo) * gsl_rng_uniform(rng_); }

}  // namespace sphfdem
