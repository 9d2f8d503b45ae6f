#include "sph/inflow.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.hpp"

namespace sphfdem {

Hydrograph::Hydrograph(std::vector<double> times, std::vector<double> discharge, const std::string& origin)
    : times_(std::move(times)), q_(std::move(discharge)) {
  SPHFDEM_REQUIRE(input, times_.size() >= 2 && times_.size() == q_.size(),
                  origin << ": a hydrograph needs at least two (time, discharge) rows");
  for (std::size_t i = 0; i < times_.size(); ++i) {
    SPHFDEM_REQUIRE(input, std::isfinite(times_[i]) && std::isfinite(q_[i]) && q_[i] >= 0.0,
                    origin << ": row " << i + 1 << ": time " << times_[i] << " s, discharge " << q_[i]
                           << " m^3/s; allowed: finite times and discharges >= 0");
    SPHFDEM_REQUIRE(input, i == 0 || times_[i] > times_[i - 1],
                    origin << ": row " << i + 1 << ": times must increase (" << times_[i - 1] << " then "
                           << times_[i] << " s)");
  }
  SPHFDEM_REQUIRE(input, times_.front() >= 0.0, origin << ": the first time must be >= 0 s");
}

Hydrograph Hydrograph::triangular(double volume, double duration, double peak_time) {
  const double peak = 2.0 * volume / duration;
  return Hydrograph({0.0, peak_time, duration}, {0.0, peak, 0.0}, "triangular hydrograph");
}

double Hydrograph::discharge(double t) const {
  if (t <= times_.front() || t >= times_.back()) return 0.0;
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - times_.begin()) - 1;
  const double f = (t - times_[i]) / (times_[i + 1] - times_[i]);
  return q_[i] + f * (q_[i + 1] - q_[i]);
}

double Hydrograph::volume(double t) const {
  double v = 0.0;
  for (std::size_t i = 0; i + 1 < times_.size(); ++i) {
    const double a = times_[i], b = std::min(times_[i + 1], t);
    if (b <= a) break;
    v += 0.5 * (q_[i] + discharge(b)) * (b - a);  // trapezoid: exact for a linear piece
  }
  return v;
}

double Hydrograph::peak() const { return *std::max_element(q_.begin(), q_.end()); }

namespace {

std::array<double, 3> unit(const Real3& v) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return {v[0] / n, v[1] / n, v[2] / n};
}

}  // namespace

InflowSource::InflowSource(const InflowParams& p, double dp)
    : InflowSource(p, dp, Hydrograph::triangular(p.triangular_volume, p.triangular_duration, p.triangular_peak_time)) {}

InflowSource::InflowSource(const InflowParams& p, double dp, Hydrograph hydrograph)
    : p_(p), dp_(dp), volume_per_particle_(dp * dp * dp), hydrograph_(std::move(hydrograph)) {
  n_ = unit(p.normal);
  t1_ = unit(p.tangent);
  // t2 = n x t1 completes the frame; the rectangle spans width along t1 and height along t2.
  t2_ = {n_[1] * t1_[2] - n_[2] * t1_[1], n_[2] * t1_[0] - n_[0] * t1_[2], n_[0] * t1_[1] - n_[1] * t1_[0]};
  const long nu = std::max(1L, static_cast<long>(std::floor(p.width / dp + 1e-6)));
  const long nv = std::max(1L, static_cast<long>(std::floor(p.height / dp + 1e-6)));
  // Sites fill rows across the width, bottom row first, so a small discharge flows along the
  // bottom of the rectangle as it would in a channel.
  for (long v = 0; v < nv; ++v)
    for (long u = 0; u < nu; ++u) sites_.push_back({(u + 0.5) * dp - 0.5 * nu * dp, (v + 0.5) * dp - 0.5 * nv * dp});
}

double InflowSource::area() const { return static_cast<double>(sites_.size()) * dp_ * dp_; }

std::size_t InflowSource::due(double t) const {
  // floor(V / dp^3), guarded against round-off just below a whole number.
  return static_cast<std::size_t>(std::floor(hydrograph_.volume(t) / volume_per_particle_ * (1.0 + 1e-12)));
}

double InflowSource::release_time(std::size_t k, double t_upper) const {
  const double target = static_cast<double>(k + 1) * volume_per_particle_;
  double lo = 0.0, hi = t_upper;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (hydrograph_.volume(mid) * (1.0 + 1e-12) >= target ? hi : lo) = mid;
  }
  return hi;
}

std::array<double, 6> InflowSource::particle(std::size_t k, double t) const {
  // Particle k belongs to layer k / sites. A layer leaves the rectangle when the volume
  // released reaches its end; each layer then moves along the normal at the inflow speed. The
  // release time of particle k is when V(t) reaches (k + 1) dp^3, found by bisection on V.
  const double travelled = p_.speed * (t - release_time(k, t));
  const auto& s = sites_[k % sites_.size()];
  std::array<double, 6> out{};
  for (int a = 0; a < 3; ++a) {
    out[a] = p_.center[a] + s[0] * t1_[a] + s[1] * t2_[a] + (travelled + 0.5 * dp_) * n_[a];
    out[3 + a] = p_.speed * n_[a];
  }
  return out;
}

}  // namespace sphfdem
