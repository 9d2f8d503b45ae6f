#include "sph/kernel.hpp"

#include "core/error.hpp"

namespace sphfdem {

KernelType kernel_from_name(const std::string& name) {
  if (name == "cubic_spline") return KernelType::cubic_spline;
  if (name == "wendland_c2") return KernelType::wendland_c2;
  SPHFDEM_FAIL(input, "unknown kernel \"" << name << "\"; allowed: cubic_spline, wendland_c2");
}

}  // namespace sphfdem
