// The vector form of sph/pair_scalars.hpp. This file alone with the candidate filter's is
// compiled for AVX512F/AVX512VL, without contraction and without errno from the square root
// (solver/CMakeLists.txt). Its loop and the kernel formulas it calls (sph/kernel_formulas.hpp)
// have internal linkage, and it instantiates nothing with external linkage from a shared header,
// so that no AVX-512 copy of an inline function can be picked by the linker for code that runs
// on a CPU without it.
#include "sph/pair_scalars.hpp"

#include "sph/kernel_formulas.hpp"

namespace sphfdem {

namespace {
#include "sph/pair_scalars_loop.inc"
}  // namespace

void pair_scalars_vector(const PairScalarsInput& in, int count, const PairScalarsOutput& out) {
  pair_scalars_loop(in, count, out);
}

void gradient_factors_vector(const GradFactorConstants& kernel, const double* r2, int count, double* f) {
  gradient_factors_loop(kernel, r2, count, f);
}

void kernel_values_vector(const KernelValueConstants& kernel, const double* r2, int count, double* w) {
  kernel_values_loop(kernel, r2, count, w);
}

}  // namespace sphfdem
