// terrain_contact: the terrain path (issue 18, item 2). A nearly rigid block of Bingham material
// on an inclined plane z = -tan(theta) x with Coulomb friction mu = 0.3, the ground given as a
// height field ([terrain], an ESRI ASCII raster: bilinear z(x, y), contact against the tangent
// plane, the penalty of Bao et al. 2023 Eq. 8 and the friction of Eq. 9), and the same plane given
// as an STL [[surface]] (nearest point on its triangles), an independent geometric path.
// Four runs, {10, 35 deg} x {height field, STL}. At 10 deg (tan 10 deg = 0.176 < mu) the block
// stays: the normal reaction carries W cos(theta) and the tangential one W sin(theta), and its
// centre of mass does not move down the slope by more than dp / 4. At 35 deg it slides at
// a = g (sin(theta) - mu cos(theta)) under the friction mu W cos(theta). The STL runs agree with
// the height field's. See README.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "harness/case.hpp"
#include "harness/case_tools.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"

namespace sphfdem::verification {

namespace {

constexpr double mu = 0.3;           // Coulomb friction of the ground [1]
constexpr double cell = 0.1;          // m, the raster's cells (as tests/data/plane_10deg.asc)
// The ground's extent (raster cell corners, STL corners), beyond the scene's domain in x and y.
constexpr double ground_lo[2] = {-0.6, -0.4}, ground_hi[2] = {1.4, 0.6};

struct Slope {
  double deg, end_time;
};
// 10 deg to 0.5 s, 35 deg to 0.4 s: the gates use the second half of each run (see README.md);
// the four runs take about 4 minutes on 2 threads.
constexpr Slope slopes[] = {{10.0, 0.5}, {35.0, 0.4}};

double radians(double deg) { return deg * M_PI / 180.0; }
double ground_z(double theta, double x) { return -std::tan(theta) * x; }

// The plane as an ESRI ASCII grid, heights at the cell centres, north row first.
void write_raster(const std::filesystem::path& file, double theta) {
  const long nx = std::lround((ground_hi[0] - ground_lo[0]) / cell), ny = std::lround((ground_hi[1] - ground_lo[1]) / cell);
  std::ofstream out(file);
  char line[128];
  std::snprintf(line, sizeof line, "ncols %ld\nnrows %ld\nxllcorner %.17g\nyllcorner %.17g\ncellsize %.17g\n", nx, ny,
                ground_lo[0], ground_lo[1], cell);
  out << line << "NODATA_value -9999\n";
  for (long j = 0; j < ny; ++j) {
    for (long i = 0; i < nx; ++i) {
      std::snprintf(line, sizeof line, "%s%.17g", i ? " " : "", ground_z(theta, ground_lo[0] + (i + 0.5) * cell));
      out << line;
    }
    out << "\n";
  }
  SPHFDEM_VERIFY(out.good(), file.string() << ": could not write the raster");
}

// The same plane as two triangles of an ASCII STL over the raster's extent, normal up.
void write_stl(const std::filesystem::path& file, double theta) {
  const double x0 = ground_lo[0], x1 = ground_hi[0], y0 = ground_lo[1], y1 = ground_hi[1];
  const double corners[4][3] = {{x0, y0, ground_z(theta, x0)},
                                {x1, y0, ground_z(theta, x1)},
                                {x1, y1, ground_z(theta, x1)},
                                {x0, y1, ground_z(theta, x0)}};
  const int faces[2][3] = {{0, 1, 2}, {0, 2, 3}};  // counter-clockwise seen from above
  std::ofstream out(file);
  char line[160];
  out << "solid plane\n";
  for (const auto& f : faces) {
    std::snprintf(line, sizeof line, "  facet normal %.17g 0 %.17g\n    outer loop\n", std::sin(theta), std::cos(theta));
    out << line;
    for (int k : f) {
      std::snprintf(line, sizeof line, "      vertex %.17g %.17g %.17g\n", corners[k][0], corners[k][1], corners[k][2]);
      out << line;
    }
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid plane\n";
  SPHFDEM_VERIFY(out.good(), file.string() << ": could not write the STL");
}

// The block: a slab of the template box's plan, and its z extent as thickness along the plane's
// normal, on the fluid's lattice (sites (i + 1/2) dp), its lowest sites at least dp/2 above the
// plane, as a [[fluid_box]] over a terrain fills them (model/sph_setup.cpp). As one box per
// lattice column along x, so that the STL run, which trims nothing, starts from the same
// particles as the height field's. Returns the columns' (min, max).
std::vector<std::pair<Real3, Real3>> block_columns(const BoxParams& block, double theta, double dp) {
  std::vector<std::pair<Real3, Real3>> columns;
  const double thickness = block.max[2] - block.min[2];
  const long n = std::lround((block.max[0] - block.min[0]) / dp);
  for (long i = 0; i < n; ++i) {
    const double x = block.min[0] + (i + 0.5) * dp;
    // Height of site k above the plane along its normal: (z_k - z_g(x)) cos(theta).
    auto height = [&](long k) { return ((k + 0.5) * dp - ground_z(theta, x)) * std::cos(theta); };
    long lo = static_cast<long>(std::floor(ground_z(theta, x) / dp)) - 2;
    while (height(lo) < 0.5 * dp) ++lo;
    long hi = lo;
    while (height(hi + 1) < 0.5 * dp + thickness) ++hi;
    columns.push_back({Real3{x - 0.5 * dp, block.min[1], lo * dp}, Real3{x + 0.5 * dp, block.max[1], (hi + 1) * dp}});
  }
  return columns;
}

struct BlockRun {
  double deg = 0.0, theta = 0.0, end_time = 0.0, from = 0.0, g = 0.0, dp = 0.0;
  bool stl = false;
  std::string tag, hash;
  long particles = 0, steps = 0;
  int threads = 0;
  double mass = 0.0, dt = 0.0, wall_s = 0.0, contacts = 0.0;
  double normal = 0.0, tangential = 0.0;  // window means of the ground's reactions [N]
  double acceleration = 0.0, speed = 0.0;  // fitted slope and mean of the downslope speed [m/s^2], [m/s]
  double displacement = 0.0;               // of the centre of mass down the slope over the window [m]
  double first_layer = 0.0, second_layer = 0.0, interior = 0.0;  // mean density / rho0 at the end [1]
  std::vector<double> time, v, n, t;       // series: downslope speed, normal and tangential reactions
};

// Centre of mass of the fluid particles in a snapshot (equal masses: no hydrostatic start).
Vec3 centre_of_mass(const std::filesystem::path& snapshot) {
  const Hdf5Array x = read_hdf5_dataset(snapshot, "/nodes/position");
  Vec3 c = Vec3::Zero();
  const std::size_t n = x.values.size() / 3;
  for (std::size_t i = 0; i < n; ++i) c += Vec3(x.values[3 * i], x.values[3 * i + 1], x.values[3 * i + 2]);
  return c / static_cast<double>(n);
}

BlockRun run_block(const CaseContext& ctx, const Slope& slope, bool stl) {
  BlockRun b;
  b.deg = slope.deg, b.theta = radians(slope.deg), b.end_time = slope.end_time, b.stl = stl;
  b.from = 0.5 * slope.end_time;
  char tag[32], ground[32];
  std::snprintf(tag, sizeof tag, "%s_%gdeg", stl ? "stl" : "hf", slope.deg);
  std::snprintf(ground, sizeof ground, "plane_%gdeg.%s", slope.deg, stl ? "stl" : "asc");
  b.tag = tag;
  const auto runs = ctx.report_dir / "runs";
  std::filesystem::create_directories(runs);
  if (stl) write_stl(runs / ground, b.theta);
  else write_raster(runs / ground, b.theta);
  // The scene: the case's scene, the block's columns (the first replaces the template box) and
  // the ground; then this run's end time and snapshots at the window's start and end.
  const auto base = ctx.case_dir / "block.toml";
  const Scene template_scene = read_scene(base);
  const double dp = template_scene.sph->dp;
  const BoxParams& block = template_scene.fluid_boxes.at(0);
  SPHFDEM_REQUIRE(input, template_scene.fluid_boxes.size() == 1 && block.name == "block",
                  template_scene.where("fluid_box.0") << "terrain_contact needs one [[fluid_box]], named \"block\"");
  SPHFDEM_REQUIRE(input, template_scene.domain->min[2] < ground_z(b.theta, template_scene.domain->max[0]),
                  template_scene.where("domain.min") << "the domain must reach below the " << slope.deg
                                                      << "-degree plane at its far end");
  const auto columns = block_columns(block, b.theta, dp);
  const SceneOverrides overrides = {
      "fluid_box.0.min=" + toml_vec3(columns[0].first[0], columns[0].first[1], columns[0].first[2]),
      "fluid_box.0.max=" + toml_vec3(columns[0].second[0], columns[0].second[1], columns[0].second[2]),
      "run.end_time=" + toml_number(slope.end_time), "output.snapshot_interval=" + toml_number(b.from)};
  std::ifstream in(base);
  SPHFDEM_REQUIRE(input, in.good(), base.string() << ": cannot open the scene file");
  std::string text = "# " + b.tag + ": verification/terrain_contact/block.toml and what check.cpp adds. Run it with\n"
                     "#   sphfdem run " + b.tag + ".toml";
  for (const std::string& o : overrides) text += " --set '" + o + "'";
  text += "\n" + std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text += "\n# The block's other columns (fluid_box.0 is the first, by the overrides above).\n";
  for (std::size_t k = 1; k < columns.size(); ++k) {
    const auto& [lo, hi] = columns[k];
    text += "[[fluid_box]]\nmin = " + toml_vec3(lo[0], lo[1], lo[2]) + "\nmax = " + toml_vec3(hi[0], hi[1], hi[2]) + "\n";
  }
  text += stl ? "\n[[surface]]\nname = \"ground\"\nkind = \"file\"\nfile = \"" + std::string(ground) +
                    "\"\nfriction = " + toml_number(mu) + "\n"
              : "\n[terrain]\nfile = \"" + std::string(ground) + "\"\nfriction = " + toml_number(mu) + "\n";
  const auto scene_file = runs / (b.tag + ".toml");
  {
    std::ofstream out(scene_file);
    out << text;
    SPHFDEM_VERIFY(out.good(), scene_file.string() << ": could not write the scene");
  }
  const Scene scene = read_scene(scene_file, SceneUse::run, overrides);
  const Real3& body = scene.sph->body_acceleration;
  SPHFDEM_REQUIRE(input, body[0] == 0.0 && body[1] == 0.0 && body[2] < 0.0,
                  scene.where("sph.body_acceleration") << "terrain_contact tilts the ground, not gravity: "
                                                          "body_acceleration must point down z");
  SPHFDEM_REQUIRE(input, !scene.sph->hydrostatic_start,
                  scene.where("sph.hydrostatic_start") << "terrain_contact takes the particles' masses as rho0 dp^3");
  b.g = -body[2], b.dp = dp;
  // One thread whatever the harness's count (the results are the same, DESIGN.md §4): 500
  // particles are too few to share, and the implicit solve's ~2000 BiCGSTAB iterations a step
  // are each a parallel region. Two threads took 98 s for hf_10deg against 23 s on one, and
  // beside another job on a 2-core machine over 400 s.
  RunOptions opt = case_run_options(ctx, runs / b.tag);
  opt.threads = 1;
  const RunSummary run = run_scene(scene, opt);
  b.hash = run.state_hash, b.steps = run.steps, b.threads = run.threads, b.wall_s = run.wall_s, b.dt = run.dt;
  b.particles = run.record["fluid_particles"].get<long>();
  const double rho0 = scene.material->reference_density;
  b.mass = static_cast<double>(b.particles) * rho0 * dp * dp * dp;

  // Series: the ground's reaction resolved on n = (sin, 0, cos), the plane's upward normal, and
  // t = (cos, 0, -sin), down the slope; force_<ground>_* is the force on the ground.
  const CsvTable s = read_csv(opt.out_dir / "series.csv");
  const std::string name = stl ? "ground" : "terrain";
  const auto time = s.values("time [s]"), vx = s.values("mean_vx [m/s]"), contacts = s.values("surface_contacts");
  const auto fx = s.values("force_" + name + "_x [N]"), fz = s.values("force_" + name + "_z [N]");
  const auto jx = s.values("impulse_" + name + "_x [N s]"), jz = s.values("impulse_" + name + "_z [N s]");
  const double sn = std::sin(b.theta), cs = std::cos(b.theta);
  std::size_t first = time.size();
  // Window: the run's second half, after the landing on the penalty springs (see README.md).
  double sum_t = 0.0, sum_v = 0.0, sum_tt = 0.0, sum_tv = 0.0, rows = 0.0;
  for (std::size_t i = 0; i < time.size(); ++i) {
    // The centre of mass moves along the plane: its downslope speed is mean_vx / cos(theta).
    b.time.push_back(time[i]), b.v.push_back(vx[i] / cs);
    b.n.push_back(-(fx[i] * sn + fz[i] * cs)), b.t.push_back(fx[i] * cs - fz[i] * sn);
    if (time[i] < b.from * (1.0 - 1e-9)) continue;
    first = std::min(first, i);
    b.contacts += contacts[i];
    sum_t += time[i], sum_v += b.v.back(), sum_tt += time[i] * time[i], sum_tv += time[i] * b.v.back();
    rows += 1.0;
  }
  SPHFDEM_VERIFY(rows >= 10.0, "terrain_contact: only " << rows << " series rows in the window of " << b.tag);
  // The window's mean reactions from the contact's impulse, summed over every step: the rows'
  // instantaneous forces sample a contact that rings on its penalty springs, and their mean was
  // off by up to 3 % of W sin(theta) where the steps did not fall on the rows.
  const std::size_t end_row = time.size() - 1;
  const double span = time[end_row] - time[first];
  const double ix = (jx[end_row] - jx[first]) / span, iz = (jz[end_row] - jz[first]) / span;
  b.normal = -(ix * sn + iz * cs), b.tangential = ix * cs - iz * sn;
  b.contacts /= rows, b.speed = sum_v / rows;
  // Least-squares line through the downslope speed over the window: its slope is the acceleration.
  b.acceleration = (rows * sum_tv - sum_t * sum_v) / (rows * sum_tt - sum_t * sum_t);

  // Snapshots at the window's ends: the centre of mass's displacement down the slope, and the
  // density by layer above the ground at the end.
  const auto snaps = snapshots_by_time(opt.out_dir);
  const Vec3 down(cs, 0.0, -sn);
  b.displacement = down.dot(centre_of_mass(snapshot_at(snaps, b.end_time)) - centre_of_mass(snapshot_at(snaps, b.from)));
  const auto last = snapshot_at(snaps, b.end_time);
  const Hdf5Array x = read_hdf5_dataset(last, "/nodes/position"), rho = read_hdf5_dataset(last, "/nodes/density");
  double layer[3] = {0, 0, 0}, count[3] = {0, 0, 0};
  for (std::size_t i = 0; i < rho.values.size(); ++i) {
    const double h = (x.values[3 * i + 2] - ground_z(b.theta, x.values[3 * i])) * cs;  // height along the normal
    const int k = h < dp ? 0 : (h < 2.0 * dp ? 1 : 2);
    layer[k] += rho.values[i] / rho0, count[k] += 1.0;
  }
  b.first_layer = layer[0] / std::max(count[0], 1.0);
  b.second_layer = layer[1] / std::max(count[1], 1.0);
  b.interior = layer[2] / std::max(count[2], 1.0);
  return b;
}

}  // namespace

CaseResult run_terrain_contact(const CaseContext& ctx) {
  CaseResult r;
  r.description = "a rigid block on a 10 and a 35 deg plane with friction 0.3, the plane as a height field and as "
                  "an STL: normal and friction reactions, rest, sliding acceleration";
  std::vector<BlockRun> runs;
  for (const Slope& s : slopes)
    for (bool stl : {false, true}) runs.push_back(run_block(ctx, s, stl));
  const BlockRun &hf10 = runs[0], &stl10 = runs[1], &hf35 = runs[2], &stl35 = runs[3];
  const double g = hf10.g, dp = hf10.dp;
  for (std::size_t k = 1; k < runs.size(); k += 2)
    SPHFDEM_VERIFY(runs[k].particles == runs[k - 1].particles,
                   "terrain_contact: the STL run " << runs[k].tag << " has " << runs[k].particles
                                                   << " particles, the height field's " << runs[k - 1].particles);
  const auto weight_n = [&](const BlockRun& b) { return b.mass * g * std::cos(b.theta); };
  const auto weight_t = [&](const BlockRun& b) { return b.mass * g * std::sin(b.theta); };
  const double a_ref = g * (std::sin(hf35.theta) - mu * std::cos(hf35.theta));
  SPHFDEM_VERIFY(std::tan(hf10.theta) < mu && a_ref > 0.0, "terrain_contact: one slope must hold, one must slide");

  char note[720];
  auto window = [&](const BlockRun& b) {
    std::snprintf(note, sizeof note, "%g deg, height field: mean over [%g, %g] s", b.deg, b.from, b.end_time);
    return std::string(note);
  };
  r.metrics.push_back({"normal_force_10deg", hf10.normal, weight_n(hf10), 0.0, 0.01, "rel", "N", "analytic",
                       window(hf10) + " of the ground's normal reaction, against W cos(theta)"});
  r.metrics.push_back({"tangential_force_10deg", hf10.tangential, weight_t(hf10), 0.0, 0.01, "rel", "N", "analytic",
                       window(hf10) + " of the friction reaction (the step's friction impulse over the step), "
                                      "against W sin(theta): the momentum balance of a block at rest"});
  // A block released at t = 0 that slides at a moves a (t1 w + w^2 / 2) over the window [t1, t1 + w]:
  // the bound fails every slide faster than a_fail, i.e. every friction below mu_fail.
  const double rest_bound = 0.25 * dp, w = hf10.end_time - hf10.from;
  const double a_fail = rest_bound / (hf10.from * w + 0.5 * w * w);
  const double mu_fail = std::tan(hf10.theta) - a_fail / (g * std::cos(hf10.theta));
  std::snprintf(note, sizeof note,
                ": displacement of the centre of mass down the slope between the snapshots at the window's ends, "
                "at most dp/4 (any slide at a > %.3g m/s^2, i.e. mu < %.4g, moves more; frictionless: %.3g m)",
                a_fail, mu_fail, g * std::sin(hf10.theta) * (hf10.from * w + 0.5 * w * w));
  const std::string rest_note = note;
  r.metrics.push_back({"rest_displacement_10deg", hf10.displacement, 0.0, 0.0, rest_bound, "max", "m", "analytic",
                       window(hf10) + rest_note});
  r.metrics.push_back({"normal_force_35deg", hf35.normal, weight_n(hf35), 0.0, 0.01, "rel", "N", "analytic",
                       window(hf35) + " of the ground's normal reaction while sliding, against W cos(theta)"});
  r.metrics.push_back({"friction_force_35deg", hf35.tangential, mu * weight_n(hf35), 0.0, 0.01, "rel", "N", "analytic",
                       window(hf35) + " of the friction reaction while sliding, against mu W cos(theta) (Eq. 9)"});
  r.metrics.push_back({"acceleration_35deg", hf35.acceleration, a_ref, 0.0, 0.02, "rel", "m/s^2", "analytic",
                       window(hf35) + ": slope of the least-squares line through the centre of mass's downslope "
                                      "speed, against g (sin(theta) - mu cos(theta))"});
  r.metrics.push_back({"stl_normal_force_10deg", stl10.normal, hf10.normal, 0.0, 0.01, "rel", "N", "exact",
                       "10 deg: the mean normal reaction with the plane as two STL triangles, against the height "
                       "field's (the same plane through the other contact path)"});
  r.metrics.push_back({"stl_normal_force_35deg", stl35.normal, hf35.normal, 0.0, 0.01, "rel", "N", "exact",
                       "35 deg: the same, while sliding"});
  r.metrics.push_back({"stl_acceleration_35deg", stl35.acceleration, hf35.acceleration, 0.0, 0.01, "rel", "m/s^2",
                       "exact", "35 deg: the fitted acceleration with the STL plane, against the height field's"});

  // Tables and plots, one table per slope: the downslope speeds, the reactions over their
  // analytic values.
  for (std::size_t k = 0; k < runs.size(); k += 2) {
    const BlockRun &hf = runs[k], &tw = runs[k + 1];
    SPHFDEM_VERIFY(hf.time.size() == tw.time.size(), "terrain_contact: the series of " << hf.tag << " and " << tw.tag
                                                                                      << " do not line up");
    const double a = g * (std::sin(hf.theta) - mu * std::cos(hf.theta));  // < 0: held, no analytic slide
    std::vector<std::vector<double>> rows;
    for (std::size_t i = 0; i < hf.time.size(); ++i)
      rows.push_back({hf.time[i], hf.v[i], tw.v[i], std::max(a, 0.0) * hf.time[i], hf.n[i] / weight_n(hf),
                      tw.n[i] / weight_n(tw), hf.t[i] / (a > 0.0 ? mu * weight_n(hf) : weight_t(hf)),
                      tw.t[i] / (a > 0.0 ? mu * weight_n(tw) : weight_t(tw))});
    std::snprintf(note, sizeof note, "slope_%gdeg.csv", hf.deg);
    write_csv(ctx.report_dir / note,
              {"time_s", "speed_hf_m_s", "speed_stl_m_s", "speed_analytic_m_s", "normal_hf", "normal_stl",
               "tangential_hf", "tangential_stl"},
              rows);
  }
  const auto curve = [](double deg, const char* column, const std::string& label) {
    char csv[32];
    std::snprintf(csv, sizeof csv, "slope_%gdeg.csv", deg);
    return PlotSeries{csv, "time_s", column, label, "lines"};
  };
  r.plots.push_back({"downslope_speed.png", "downslope speed of the block's centre of mass", "time [s]", "speed [m/s]",
                     false, false,
                     {curve(slopes[0].deg, "speed_hf_m_s", "10 deg, height field"), curve(slopes[0].deg, "speed_stl_m_s", "10 deg, STL"),
                      curve(slopes[1].deg, "speed_hf_m_s", "35 deg, height field"), curve(slopes[1].deg, "speed_stl_m_s", "35 deg, STL"),
                      curve(slopes[1].deg, "speed_analytic_m_s", "35 deg: g (sin - mu cos) t")},
                     {}});
  r.plots.push_back({"reactions.png", "the ground's reactions over their analytic values", "time [s]",
                     "reaction / analytic [1]", false, false,
                     {curve(slopes[0].deg, "normal_hf", "10 deg normal / W cos, height field"),
                      curve(slopes[0].deg, "normal_stl", "10 deg normal / W cos, STL"),
                      curve(slopes[0].deg, "tangential_hf", "10 deg friction / W sin, height field"),
                      curve(slopes[0].deg, "tangential_stl", "10 deg friction / W sin, STL"),
                      curve(slopes[1].deg, "normal_hf", "35 deg normal / W cos, height field"),
                      curve(slopes[1].deg, "normal_stl", "35 deg normal / W cos, STL"),
                      curve(slopes[1].deg, "tangential_hf", "35 deg friction / mu W cos, height field"),
                      curve(slopes[1].deg, "tangential_stl", "35 deg friction / mu W cos, STL")},
                     {"set yrange [0.8:1.2]"}});  // the landing's spikes would hide the window's 1 %

  for (const BlockRun& b : runs) {
    std::snprintf(note, sizeof note,
                  "%s: %ld particles, mass %.5g kg, %ld steps of %.3g s, %.1f s on %d threads; over [%g, %g] s: "
                  "%.1f particles touch the ground, normal %.6g N (W cos = %.6g N, %+.3f %%), friction %.6g N "
                  "(W sin = %.6g N, mu W cos = %.6g N), downslope speed %.4g m/s, fitted acceleration %.5g m/s^2, "
                  "centre of mass moved %.3g m down the slope; density / rho0 at the end: first layer (within dp "
                  "of the ground) %.4f, second %.4f, above %.4f",
                  b.tag.c_str(), b.particles, b.mass, b.steps, b.dt, b.wall_s, b.threads, b.from, b.end_time,
                  b.contacts, b.normal, weight_n(b), 100.0 * (b.normal / weight_n(b) - 1.0), b.tangential,
                  weight_t(b), mu * weight_n(b), b.speed, b.acceleration, b.displacement, b.first_layer,
                  b.second_layer, b.interior);
    r.notes.push_back(note);
  }
  std::snprintf(note, sizeof note,
                "at 10 deg the block creeps at %.3g m/s (window mean of the downslope speed; STL %.3g m/s): "
                "friction stops only the particles that touch the ground at each kick, and the implicit viscous solve "
                "then spreads the block's momentum back onto them, so the creep is of order "
                "(M / m_contact) g sin(theta) dt (see README.md, Deviations)",
                hf10.speed, stl10.speed);
  r.notes.push_back(note);

  // Regression: each run's measured numbers at 1e-9, so a change shows even inside the gates.
  std::vector<std::vector<double>> keys;
  for (const BlockRun& b : runs)
    keys.push_back({b.deg, b.stl ? 1.0 : 0.0, static_cast<double>(b.particles), static_cast<double>(b.steps), b.normal,
                    b.tangential, b.acceleration, b.speed, b.displacement, b.first_layer});
  write_csv(ctx.report_dir / "regression" / "block_runs.csv",
            {"slope [deg]", "stl [1]", "particles [1]", "steps [1]", "normal [N]", "tangential [N]",
             "acceleration [m/s^2]", "speed [m/s]", "displacement [m]", "first_layer_density [1]"},
            keys);
  r.regression.push_back({"block_runs", 1e-9, 1e-12});
  r.state_hash = hf10.hash;
  r.threads = hf10.threads;
  r.particles = hf10.particles;
  for (const BlockRun& b : runs) r.steps += b.steps;
  return r;
}

}  // namespace sphfdem::verification
