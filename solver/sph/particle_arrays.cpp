#include "sph/particle_arrays.hpp"

#include "core/threads.hpp"

#include "core/erase_flagged.hpp"
#include "core/error.hpp"

namespace sphfdem {

const std::vector<ParticleField>& particle_fields() {
  using P = ParticleArrays;
  constexpr unsigned s = field_snapshot, c = field_checkpoint, h = field_hash;
  // name, unit, member, use, component, value of an added wall, energy EOS only
  static const std::vector<ParticleField> fields = {
      {"position", "m", &P::x, s | c | h, 0, 0.0, false},
      {"position", "m", &P::y, s | c | h, 1, 0.0, false},
      {"position", "m", &P::z, s | c | h, 2, 0.0, false},
      {"velocity", "m/s", &P::vx, s | c | h, 0, 0.0, false},
      {"velocity", "m/s", &P::vy, s | c | h, 1, 0.0, false},
      {"velocity", "m/s", &P::vz, s | c | h, 2, 0.0, false},
      {"wall_velocity", "m/s", &P::wx, c, 0, 0.0, false},
      {"wall_velocity", "m/s", &P::wy, c, 1, 0.0, false},
      {"wall_velocity", "m/s", &P::wz, c, 2, 0.0, false},
      {"acceleration", "m/s^2", &P::ax, c, 0, 0.0, false},
      {"acceleration", "m/s^2", &P::ay, c, 1, 0.0, false},
      {"acceleration", "m/s^2", &P::az, c, 2, 0.0, false},
      {"density", "kg/m^3", &P::rho, s | c | h, -1, 0.0, false},
      {"density_rate", "kg/(m^3 s)", &P::drho, c, -1, 0.0, false},
      {"internal_energy", "J/kg", &P::e, s | c, -1, 0.0, true},
      {"internal_energy_rate", "W/kg", &P::de, c, -1, 0.0, false},
      {"pressure", "Pa", &P::p, s | c, -1, 0.0, false},
      {"mass", "kg", &P::mass, c, -1, 0.0, false},
      {"viscosity", "Pa s", &P::mu, s | c, -1, 0.0, false},
      {"shear_rate", "1/s", &P::shear_rate, s | c, -1, 0.0, false},
      {"laplacian_scale", "1", &P::laplacian_scale, c, -1, 1.0, false},
      {"gradient_scale", "1", &P::gradient_scale, c, -1, 1.0, false},
      {"guided_until", "s", &P::guided_until, c, -1, 0.0, false},
  };
  return fields;
}

void ParticleArrays::resize(std::size_t n) {
  for_each_array([n](std::vector<double>& v, double) { v.assign(n, 0.0); });
  id.assign(n, 0);
}

void ParticleArrays::reserve(std::size_t n) {
  for_each_array([n](std::vector<double>& v, double) { v.reserve(n); });
  id.reserve(n);
}

void ParticleArrays::add_wall(const Vec3& r, double density, double m, std::int64_t new_id) {
  for_each_array([](std::vector<double>& v, double added) { v.push_back(added); });
  const std::size_t w = size();
  x[w] = r.x(), y[w] = r.y(), z[w] = r.z();
  rho[w] = density, mass[w] = m;
  id.push_back(new_id);
  ++wall;
}

void ParticleArrays::add_fluid(const std::array<double, 6>& s, double density, double m, std::int64_t new_id,
                               double guided) {
  const std::size_t at = fluid;
  // Every field grows by one; the first wall particle moves to the end to make room at `at`.
  for_each_array([&](std::vector<double>& v, double added) {
    v.push_back(0.0);
    if (wall > 0) v.back() = v[at];
    v[at] = added;  // 0, or 1 for the renormalisations (no correction yet)
  });
  x[at] = s[0], y[at] = s[1], z[at] = s[2];
  vx[at] = s[3], vy[at] = s[4], vz[at] = s[5];
  wx[at] = s[3], wy[at] = s[4], wz[at] = s[5];  // the release velocity, kept while guided
  guided_until[at] = guided;
  rho[at] = density, mass[at] = m;
  id.push_back(0);
  if (wall > 0) id.back() = id[at];
  id[at] = new_id;
  ++fluid;
}

void ParticleArrays::permute(const std::vector<std::uint32_t>& order, std::vector<double>& scratch,
                             std::vector<std::int64_t>& scratch_id) {
  const std::size_t n = size();
  const long nl = static_cast<long>(n);
  scratch.resize(n);
  // Each element its own gather: in parallel (every 25 steps some 30 arrays over fluid and walls).
  for_each_array([&](std::vector<double>& v, double) {
    double* out = scratch.data();
    const double* in = v.data();
#pragma omp parallel for schedule(static) if (nl > parallel_loop_min)
    for (long i = 0; i < nl; ++i) out[i] = in[order[static_cast<std::size_t>(i)]];
    v.swap(scratch);
  });
  scratch_id.resize(n);
  std::int64_t* out_id = scratch_id.data();
#pragma omp parallel for schedule(static) if (nl > parallel_loop_min)
  for (long i = 0; i < nl; ++i) out_id[i] = id[order[static_cast<std::size_t>(i)]];
  id.swap(scratch_id);
}

std::size_t ParticleArrays::remove_fluid(const std::vector<char>& gone) {
  SPHFDEM_VERIFY(gone.size() == fluid, "remove_fluid: one flag per fluid particle");
  // Kept fluid in order, then every wall (gone covers the fluid block only).
  for_each_array([&](std::vector<double>& v, double) { erase_flagged(v, gone); });
  const std::size_t removed = erase_flagged(id, gone);
  fluid -= removed;
  return removed;
}

namespace {
std::string field_key(const std::string& prefix, const ParticleField& f) {
  static const char* axis[] = {"x", "y", "z"};
  return prefix + f.name + (f.component >= 0 ? std::string(".") + axis[f.component] : std::string());
}
}  // namespace

void ParticleArrays::save_state(StateArchive& a, const std::string& prefix) const {
  a.put_integer(prefix + "fluid", static_cast<std::int64_t>(fluid));
  a.put_integer(prefix + "wall", static_cast<std::int64_t>(wall));
  a.put(prefix + "id", std::span<const std::int64_t>(id));
  for (const auto& f : particle_fields())
    if (f.use & field_checkpoint) a.put(field_key(prefix, f), std::span<const double>(this->*f.member));
  for (const auto& m : material)
    if (m.spec.use & field_checkpoint) a.put(prefix + "material." + m.spec.name, std::span<const double>(m.values));
}

void ParticleArrays::restore_state(const StateArchive& a, const std::string& prefix) {
  const auto nf = a.integer(prefix + "fluid"), nw = a.integer(prefix + "wall");
  SPHFDEM_REQUIRE(input, nf >= 0 && nw >= 0, a.source << ": negative particle counts");
  SPHFDEM_REQUIRE(input, static_cast<std::size_t>(nw) == wall,
                  a.source << ": " << nw << " wall particles; this scene builds " << wall);
  const std::size_t n = static_cast<std::size_t>(nf + nw);
  std::vector<std::int64_t> ids = a.integers(prefix + "id");
  SPHFDEM_REQUIRE(input, ids.size() == n, a.source << ": " << ids.size() << " particle ids for " << n << " particles");
  fluid = static_cast<std::size_t>(nf);
  // Assigning into the existing arrays keeps their reserved capacity (no allocation when
  // inflow particles join later).
  id.assign(ids.begin(), ids.end());
  for (const auto& f : particle_fields()) {
    std::vector<double>& v = this->*f.member;
    if (f.use & field_checkpoint) {
      const std::vector<double> saved = a.doubles(field_key(prefix, f));
      SPHFDEM_REQUIRE(input, saved.size() == n, a.source << ": field " << field_key(prefix, f) << " has "
                                                         << saved.size() << " values for " << n << " particles");
      v.assign(saved.begin(), saved.end());
    } else {
      v.assign(n, f.added_wall);
    }
  }
  for (auto& m : material) {
    if (m.spec.use & field_checkpoint) {
      const std::vector<double> saved = a.doubles(prefix + "material." + m.spec.name);
      SPHFDEM_REQUIRE(input, saved.size() == n, a.source << ": field material." << m.spec.name << " has "
                                                         << saved.size() << " values for " << n << " particles");
      m.values.assign(saved.begin(), saved.end());
    } else {
      m.values.assign(n, m.spec.initial);
    }
  }
}

std::size_t ParticleArrays::add_material_field(const MaterialFieldSpec& spec) {
  material.push_back({spec, std::vector<double>(size(), spec.initial)});
  material.back().values.reserve(x.capacity());
  return material.size() - 1;
}

}  // namespace sphfdem
