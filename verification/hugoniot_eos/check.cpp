// hugoniot_eos (static part): the Us-Up Mie-Grueneisen EOS of Bao et al. 2023, Eq. 13-20,
// evaluated on its own Hugoniot. For a piston speed Up the Rankine-Hugoniot jump conditions
// with Us = c0 + s Up give rho = rho0 Us / (Us - Up), E = Up^2 / 2 and p = rho0 Us Up; the EOS
// must return that pressure for any Gamma0, because Eq. 17 is built so that p = p_H at
// E = E_H. The reference is closed-form; the tolerances are round-off (see README.md).
#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/state_hash.hpp"
#include "harness/case.hpp"
#include "hugoniot_eos/piston_shock.hpp"
#include "io/csv_series.hpp"
#include "scene/scene.hpp"
#include "sph/eos_us_up.hpp"

namespace sphfdem::verification {


CaseResult run_hugoniot_eos(const CaseContext& ctx) {
  CaseResult r;
  r.description = "Us-Up Mie-Grueneisen EOS (Eq. 13-20) on its Hugoniot, and a piston-driven shock through SPH";

  // 1. The material, read through the scene reader like any user's material.
  const Scene scene = read_scene(ctx.case_dir / "water.toml", SceneUse::material_only);
  SPHFDEM_REQUIRE(input, scene.material.has_value(), scene.file.string() << ": needs a [material] section");
  const MaterialParams& mat = *scene.material;
  const double rho0 = mat.reference_density, c0 = mat.sound_speed, s = mat.us_up_slope;
  SPHFDEM_REQUIRE(input, s > 0.0, scene.file.string() << ": this check needs us_up_slope > 0");

  const std::vector<double> gammas = {0.0, 0.5, 2.0};
  constexpr int piston_speeds = 24;
  const double up_max = 0.9 * c0 / s;  // Up in [0, 0.9 c0/s)

  // 2. Sweep piston speeds and Gamma0; the EOS must give rho0 Us Up.
  std::vector<std::vector<double>> rows, error_rows;
  double worst_rel = 0.0;
  bool exact_zero_at_rest = true;
  StateHash hash;
  for (int k = 0; k < piston_speeds; ++k) {
    const double up = up_max * static_cast<double>(k) / piston_speeds;
    const double us = c0 + s * up;
    const double rho = rho0 * us / (us - up);
    const double e = 0.5 * up * up;
    const double p_ref = rho0 * us * up;
    std::vector<double> row = {up, rho, p_ref};
    std::vector<double> err_row = {up};
    for (double g : gammas) {
      const UsUpEos eos({rho0, c0, s, g});
      const double p = eos.pressure(rho, e);
      row.push_back(p);
      if (up == 0.0) {
        exact_zero_at_rest = exact_zero_at_rest && p == 0.0;
      } else {
        const double rel = std::fabs(p - p_ref) / p_ref;
        worst_rel = std::max(worst_rel, std::isfinite(rel) ? rel : INFINITY);
        // Exact agreement is plotted at 1e-17 so that it shows on a log axis.
        err_row.push_back(std::max(rel, 1e-17));
      }
    }
    hash.add(std::span<const double>(row));
    rows.push_back(row);
    if (up > 0.0) error_rows.push_back(err_row);
  }
  const std::vector<std::string> columns = {"Up [m/s]", "rho [kg/m^3]", "p_exact [Pa]", "p_gamma0_0 [Pa]",
                                            "p_gamma0_0.5 [Pa]", "p_gamma0_2 [Pa]"};
  write_csv(ctx.report_dir / "hugoniot.csv", columns, rows);
  write_csv(ctx.report_dir / "regression" / "hugoniot.csv", columns, rows);
  write_csv(ctx.report_dir / "relative_error.csv",
            {"Up [m/s]", "rel_err_gamma0_0", "rel_err_gamma0_0.5", "rel_err_gamma0_2"}, error_rows);

  // The analytic Hugoniot, densely, for the plot.
  std::vector<std::vector<double>> curve;
  for (int k = 0; k <= 400; ++k) {
    const double up = up_max * k / 400.0;
    const double us = c0 + s * up;
    curve.push_back({up, rho0 * us / (us - up), rho0 * us * up});
  }
  write_csv(ctx.report_dir / "hugoniot_exact.csv", {"Up [m/s]", "rho [kg/m^3]", "p_exact [Pa]"}, curve);

  r.metrics.push_back({"hugoniot_pressure_max_rel_error", exact_zero_at_rest ? worst_rel : INFINITY, 0.0, 0.0,
                       1e-10, "max", "1", "analytic",
                       "max over " + std::to_string(piston_speeds - 1) + " piston speeds x 3 Gamma0 of |p - rho0 Us Up| / "
                       "(rho0 Us Up); at Up = 0 the pressure must be exactly 0"});

  // 3. Sound speed at rest: the EOS's own derivative, and a central difference of p(rho).
  double worst_c = 0.0, worst_c_fd = 0.0;
  for (double g : gammas) {
    const UsUpEos eos({rho0, c0, s, g});
    worst_c = std::max(worst_c, std::fabs(eos.sound_speed(rho0, 0.0) - c0) / c0);
    const double h = 1e-4 * rho0;
    const double dpdrho = (eos.pressure(rho0 + h, 0.0) - eos.pressure(rho0 - h, 0.0)) / (2.0 * h);
    worst_c_fd = std::max(worst_c_fd, std::fabs(std::sqrt(dpdrho) - c0) / c0);
  }
  r.metrics.push_back({"sound_speed_at_rest_rel_error", worst_c, 0.0, 0.0, 1e-6, "max", "1", "analytic",
                       "|c(rho0, 0) - c0| / c0 from the EOS's analytic derivative, worst of 3 Gamma0"});
  r.metrics.push_back({"sound_speed_at_rest_fd_rel_error", worst_c_fd, 0.0, 0.0, 1e-6, "max", "1", "analytic",
                       "sqrt(dp/drho) by central difference (h = 1e-4 rho0) against c0"});

  // 4. The singular compression eta = 1/s: at and beyond it a clear error, just below it a
  // finite pressure.
  int rejected = 0, tested = 0;
  std::string message;
  for (double factor : {1.0, 1.02, 1.5}) {
    const double eta = std::min(factor / s, 0.999);
    const double rho = rho0 / (1.0 - eta);
    ++tested;
    try {
      const UsUpEos eos({rho0, c0, s, 0.5});
      (void)eos.pressure(rho, 0.0);
    } catch (const Error& e) {
      const std::string what = e.what();
      if (e.kind() == ErrorKind::instability && what.find("singular") != std::string::npos) ++rejected;
      if (message.empty()) message = what;
    }
  }
  r.metrics.push_back({"singular_states_rejected", static_cast<double>(rejected) / tested, 1.0, 0.0, 0.0, "abs",
                       "1", "analytic",
                       "share of states at eta = 1/s, 1.02/s and 1.5/s rejected with a clear error"});
  const UsUpEos eos_below({rho0, c0, s, 0.5});
  const double rho_below = rho0 / (1.0 - 0.999 / s);
  const double p_below = eos_below.pressure(rho_below, 0.0);
  r.metrics.push_back({"near_singular_pressure_finite", std::isfinite(p_below) && p_below > 0.0 ? 1.0 : 0.0, 1.0,
                       0.0, 0.0, "abs", "1", "analytic", "eta = 0.999/s still gives a finite positive pressure"});
  r.notes.push_back("the error for a state at eta = 1/s reads: " + message);

  // 5. Plots and regression.
  Plot p;
  p.file = "hugoniot_p_rho.png";
  p.title = "Us-Up EOS on the Hugoniot: water, c0 = " + std::to_string(static_cast<int>(c0)) + " m/s, s = " +
            std::to_string(s).substr(0, 4);
  p.xlabel = "density rho [kg/m^3]";
  p.ylabel = "pressure p [Pa]";
  p.series = {{"hugoniot_exact.csv", "rho [kg/m^3]", "p_exact [Pa]", "analytic rho0 Us Up", "lines"},
              {"hugoniot.csv", "rho [kg/m^3]", "p_gamma0_0 [Pa]", "EOS, Gamma0 = 0", "points pt 6 ps 1.6"},
              {"hugoniot.csv", "rho [kg/m^3]", "p_gamma0_0.5 [Pa]", "EOS, Gamma0 = 0.5", "points pt 2 ps 1.2"},
              {"hugoniot.csv", "rho [kg/m^3]", "p_gamma0_2 [Pa]", "EOS, Gamma0 = 2", "points pt 1 ps 1.2"}};
  r.plots.push_back(p);
  Plot e;
  e.file = "hugoniot_rel_error.png";
  e.title = "relative pressure error on the Hugoniot (gate 1e-10)";
  e.xlabel = "piston speed Up [m/s]";
  e.ylabel = "|p - rho0 Us Up| / (rho0 Us Up)";
  e.logy = true;
  e.extra = {"set yrange [1e-18:1e-8]", "set arrow from graph 0, first 1e-10 to graph 1, first 1e-10 nohead dt 2 lw 2",
             "set label 'gate' at graph 0.02, first 2e-10"};
  e.series = {{"relative_error.csv", "Up [m/s]", "rel_err_gamma0_0", "Gamma0 = 0", "linespoints pt 6"},
              {"relative_error.csv", "Up [m/s]", "rel_err_gamma0_0.5", "Gamma0 = 0.5", "linespoints pt 2"},
              {"relative_error.csv", "Up [m/s]", "rel_err_gamma0_2", "Gamma0 = 2", "linespoints pt 1"}};
  r.plots.push_back(e);
  r.regression.push_back({"hugoniot", 1e-12, 0.0});

  // 6. The dynamic part: a piston-driven shock through the SPH solver.
  add_piston_shock(ctx, r);
  r.particles = static_cast<long>(rows.size() * gammas.size());
  r.state_hash = hash.hex();
  return r;
}

}  // namespace sphfdem::verification
