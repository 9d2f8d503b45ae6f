#pragma once
// Tait's equation of state for weakly compressible water (Monaghan 1994; Batchelor 1967):
//   p = B ((rho/rho0)^gamma - 1) + p_b,  B = rho0 c0^2 / gamma,
// with a numerical sound speed c0, usually >= 10 times the largest flow speed so that density
// varies by about 1% (a deviation from real water that the case READMEs state).
namespace sphfdem {

struct TaitParams {
  double reference_density = 0.0;  // rho0 [kg/m^3]
  double sound_speed = 0.0;        // c0 [m/s]
  double gamma = 7.0;              // [1]
  double background_pressure = 0.0;  // p_b [Pa]
};

class TaitEos {
 public:
  explicit TaitEos(const TaitParams& p);
  double pressure(double rho) const;
  double sound_speed(double rho) const;  // sqrt(dp/drho) = c0 (rho/rho0)^((gamma-1)/2)
  double density_from_pressure(double p) const;
  const TaitParams& params() const { return p_; }

 private:
  TaitParams p_;
  double b_;
};

}  // namespace sphfdem
