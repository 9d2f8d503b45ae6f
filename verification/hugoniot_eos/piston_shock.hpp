#pragma once
// hugoniot_eos, dynamic part: a piston-driven shock through the SPH solver (piston_shock.cpp).
#include "harness/case.hpp"

namespace sphfdem::verification {

// Runs piston.toml and adds the shock's metrics, plots and regression series to r.
void add_piston_shock(const CaseContext& ctx, CaseResult& r);

// The post-shock density gated on the jump it measures, rho - rho0 against rho1 - rho0: the
// jump is 0.7 % of rho1 in water, so a gate on rho1 itself would let a jump 75 % wrong pass.
Metric post_shock_density_jump_metric(double rho_measured, double rho0, double rho1);

}  // namespace sphfdem::verification
