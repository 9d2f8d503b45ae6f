#pragma once
// Inflow source: particles released through a rectangle at a given speed, following a
// discharge hydrograph Q(t) (Bao et al. 2023, Section 4.1: a triangular hydrograph feeds the
// G62 debris flow). The released volume is V(t) = integral of Q, kept to within one particle
// volume at every step: by time t exactly floor(V(t) / dp^3) particles exist. Particles not yet
// released are not stored and cost nothing.
#include <array>
#include <string>
#include <vector>

#include "sph/flow_params.hpp"

namespace sphfdem {

// A piecewise-linear Q(t) [m^3/s] from a table; zero before the first and after the last time.
class Hydrograph {
 public:
  Hydrograph(std::vector<double> times, std::vector<double> discharge, const std::string& origin);
  // The triangular shortcut: rising from 0 at t = 0 to the peak at peak_time, back to 0 at
  // duration, holding `volume` in all.
  static Hydrograph triangular(double volume, double duration, double peak_time);
  double discharge(double t) const;
  double volume(double t) const;  // exact integral from 0 to t
  double peak() const;
  double total() const { return volume(times_.back()); }

 private:
  std::vector<double> times_, q_;
};

class InflowSource {
 public:
  // The hydrograph of a table file is read by the set-up (model/sph_setup.cpp) and handed in;
  // without one, the triangular shortcut of p.
  InflowSource(const InflowParams& p, double dp);
  InflowSource(const InflowParams& p, double dp, Hydrograph hydrograph);
  const Hydrograph& hydrograph() const { return hydrograph_; }
  // How many particles must exist by time t.
  std::size_t due(double t) const;
  // Position and velocity of the k-th particle released (k from 0), at time t >= its release.
  std::array<double, 6> particle(std::size_t k, double t) const;
  // When the k-th particle is released (V reaches (k + 1) dp^3).
  double release_time(std::size_t k, double t_upper) const;
  std::size_t sites() const { return sites_.size(); }
  double area() const;
  const InflowParams& params() const { return p_; }

 private:
  InflowParams p_;
  double dp_, volume_per_particle_;
  Hydrograph hydrograph_;
  std::array<double, 3> n_{}, t1_{}, t2_{};
  std::vector<std::array<double, 2>> sites_;  // (u, v) offsets in the rectangle
};

}  // namespace sphfdem
