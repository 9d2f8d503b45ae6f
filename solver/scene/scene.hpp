#pragma once
// The typed, validated scene: what a run is told. Sections that a scene leaves out are absent
// (std::nullopt), and the model builds nothing for them ("skip what a scene does not need").
// Every key is declared once, in scene.cpp, with unit, range, default and doc.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fdem/cohesive_law.hpp"
#include "scene/parameter.hpp"
#include "sph/flow_params.hpp"

namespace sphfdem {

// The scene's choices, as the reader decides them once (scene.cpp names them).
enum class BarFixedEnd { left, right, both, none };
enum class BarInitialDisplacement { random, first_mode, file };
enum class BlockGenerator { voronoi, box_grid, gmsh };
enum class StructureFixed { none, base };
enum class FluidBoundary { contact, particles };
enum class SurfaceKind { file, rectangle, box };

struct RunParams {
  std::string name;
  double end_time = 0.0;
  double dt = 0.0;
  double dt_safety = 0.9;
  bool allow_unstable_dt = false;
  long threads = 0;
  long max_steps = 0;
  double displacement_limit = 0.0;
};

struct OutputParams {
  double series_interval = 0.0;
  double snapshot_interval = 0.0;
  bool snapshots = true;
  double checkpoint_interval = 0.0;       // [s] simulated; 0: off
  double checkpoint_wall_interval = 0.0;  // [s] wall clock; 0: off
};

struct SpringMassParams {
  double mass = 0.0;
  double stiffness = 0.0;
  double initial_displacement = 0.0;
  double initial_velocity = 0.0;
};

struct BarParams {
  double length = 0.0;
  double area = 0.0;
  double density = 0.0;
  double youngs_modulus = 0.0;
  long elements = 0;
  BarFixedEnd fixed_end = BarFixedEnd::left;
  BarInitialDisplacement initial_displacement = BarInitialDisplacement::random;
  double amplitude = 0.0;
  long seed = 0;
  std::string initial_file;
};

// [structure]: an FDEM structure of rock blocks (Section 3.2 of the paper).
struct StructureParams {
  BlockGenerator blocks = BlockGenerator::voronoi;
  std::string mesh_file;       // Gmsh mesh, with blocks = "gmsh"
  Real3 min{}, max{};          // the box the blocks fill [m]
  double block_size = 0.0;     // target block size [m]
  long seed = 0;
  long lloyd_iterations = 0;
  double merge_fraction = 0.1;  // of block_size: Voronoi corners closer than this are merged
  double density = 0.0;
  double youngs_modulus = 0.0;
  double poisson_ratio = 0.0;
  StructureFixed fixed = StructureFixed::base;  // base: nodes on the box's lowest face
  Real3 gravity{};
  bool contact = true;
  double contact_stiffness = 0.0;
  double friction = 0.6;
  double restitution = 0.5;
  double fluid_friction = 0.0;          // Coulomb mu between the flow and the blocks [1]
  double fluid_contact_stiffness = 0.0; // k_p [N/m]; 0: as the rigid surfaces
  double fluid_contact_damping = 0.0;   // normal dashpot ratio zeta [1]
  bool fluid_subcycling = false;        // blocks by substeps within the flow's step
  FluidBoundary fluid_boundary = FluidBoundary::contact; // faces only, or also carried wall particles
};

// [cohesive]: the interfaces between blocks (Eq. 22-27).
struct CohesiveParams {
  double stiffness = 0.0;
  double normal_strength = 0.0;
  double shear_strength = 0.0;
  double mode_I_energy = 0.0;
  double mode_II_energy = 0.0;
  MixedModeCriterion criterion = MixedModeCriterion::power_law;
  double exponent = 2.0;
};

// [[surface]]: a rigid surface the SPH particles contact (Eq. 8-9).
struct SurfaceParams {
  std::string name;
  SurfaceKind kind = SurfaceKind::file;
  std::string file;            // STL or OBJ, with kind = "file"
  double scale = 1.0;          // coordinates in the file times this give metres
  Real3 corner{}, edge1{}, edge2{};  // rectangle: corner and two edges; normal edge1 x edge2
  Real3 min{}, max{};          // box
  double friction = 0.0;       // Coulomb mu
  double stiffness = 0.0;      // k_p [N/m]; 0: automatic
  double damping = 0.0;        // normal dashpot ratio zeta
  bool two_sided = false;      // a thin plate: particles on either side pushed away from it
};

// [terrain]: the ground the flow runs on, a DEM raster read through GDAL and used as a height
// field (bilinear between cell centres) with the penalty contact and friction of Eq. 8-9.
struct TerrainParams {
  std::string file;            // .asc (ESRI ASCII grid) or .tif (GeoTIFF)
  bool crop = false;           // read only the cells whose centres lie in [x_min, x_max] x [y_min, y_max]
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;  // [m], the raster's coordinates
  double friction = 0.3;       // Coulomb mu [1]
  double stiffness = 0.0;      // k_p [N/m]; 0: automatic
  double damping = 0.0;        // normal dashpot ratio zeta [1]
};

struct Scene {
  std::filesystem::path file;  // where it was read from
  RunParams run;
  OutputParams output;
  std::optional<SpringMassParams> spring_mass;
  std::optional<BarParams> bar;
  std::optional<MaterialParams> material;
  std::optional<SphParams> sph;
  std::optional<DomainParams> domain;
  std::vector<BoxParams> fluid_boxes;  // [[fluid_box]]
  std::vector<BoxParams> wall_boxes;   // [[wall_box]]
  std::vector<InflowParams> inflows;   // [[inflow]]
  std::vector<SurfaceParams> surfaces; // [[surface]]
  std::optional<TerrainParams> terrain;
  std::optional<StructureParams> structure;
  std::optional<CohesiveParams> cohesive;
  std::map<std::string, int> lines;  // "section.key" and "section" -> source line
  nlohmann::json echo;               // every key of every present section, defaults filled in

  // "file:line: " for a key, for messages about combinations of keys.
  std::string where(const std::string& section_key) const;
};

// The schema of every section, in the order `sphfdem schema` prints them.
std::vector<SectionSchema> scene_schema();

// How a scene is used: a run needs something to simulate; a material-only file serves checks
// that evaluate a material model directly.
enum class SceneUse { run, material_only };

// Reads, type-checks and validates a scene file. Throws Error(ErrorKind::input) with
// "file:line: [section] key = value: problem; allowed: ..." for any bad input.
// Overrides replace or add keys before validation, as "section.key=TOML value", e.g.
// "sph.dp=0.01" or "domain.max=[1, 1, 0.5]" (repeated sections: "fluid_box.0.max=[...]"). They
// are validated like the file's own keys; their messages say "(override)" instead of a line.
using SceneOverrides = std::vector<std::string>;

Scene read_scene(const std::filesystem::path& file, SceneUse use = SceneUse::run,
                 const SceneOverrides& overrides = {});
Scene read_scene_string(const std::string& text, const std::filesystem::path& pretend_file,
                        SceneUse use = SceneUse::run, const SceneOverrides& overrides = {});

}  // namespace sphfdem
