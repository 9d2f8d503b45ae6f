#include "sph/pair_scalars.hpp"

#include "sph/kernel_formulas.hpp"

#include "sph/candidate_filter.hpp"

namespace sphfdem {

namespace {
#include "sph/pair_scalars_loop.inc"

// the same CPU features as the candidate filter's, asked of the CPU once
bool vector_form() {
  static const bool vector = candidate_filter_vector_available();
  return vector;
}
}  // namespace

void pair_scalars_plain(const PairScalarsInput& in, int count, const PairScalarsOutput& out) {
  pair_scalars_loop(in, count, out);
}

void gradient_factors_plain(const GradFactorConstants& kernel, const double* r2, int count, double* f) {
  gradient_factors_loop(kernel, r2, count, f);
}

void pair_scalars(const PairScalarsInput& in, int count, const PairScalarsOutput& out) {
  if (vector_form())
    pair_scalars_vector(in, count, out);
  else
    pair_scalars_loop(in, count, out);
}

void gradient_factors(const GradFactorConstants& kernel, const double* r2, int count, double* f) {
  if (vector_form())
    gradient_factors_vector(kernel, r2, count, f);
  else
    gradient_factors_loop(kernel, r2, count, f);
}

void kernel_values_plain(const KernelValueConstants& kernel, const double* r2, int count, double* w) {
  kernel_values_loop(kernel, r2, count, w);
}

void kernel_values(const KernelValueConstants& kernel, const double* r2, int count, double* w) {
  if (vector_form())
    kernel_values_vector(kernel, r2, count, w);
  else
    kernel_values_loop(kernel, r2, count, w);
}

}  // namespace sphfdem
