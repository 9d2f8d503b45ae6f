// Scene reader: good files parse to the declared values with defaults filled in; bad files
// fail with Error(input) whose message names the file, the line and the key.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"
#include "test_support.hpp"

namespace sphfdem {
namespace {

const char* good_bar = R"([run]
end_time = 0.01      # s
threads = 1

[bar]
length = 2.0
density = 2500
youngs_modulus = 3.8e10
elements = 10
fixed_end = "both"
)";

TEST(SceneReader, GoodSceneHasDeclaredValuesAndDefaults) {
  const Scene s = read_scene_string(good_bar, "good.toml");
  ASSERT_TRUE(s.bar.has_value());
  EXPECT_FALSE(s.spring_mass.has_value());
  EXPECT_FALSE(s.material.has_value());
  EXPECT_DOUBLE_EQ(s.run.end_time, 0.01);
  EXPECT_EQ(s.run.threads, 1);
  EXPECT_DOUBLE_EQ(s.run.dt_safety, 0.9);  // default
  EXPECT_DOUBLE_EQ(s.bar->length, 2.0);
  EXPECT_DOUBLE_EQ(s.bar->density, 2500.0);  // an integer is accepted for a real
  EXPECT_EQ(s.bar->elements, 10);
  EXPECT_EQ(s.bar->fixed_end, BarFixedEnd::both);
  EXPECT_DOUBLE_EQ(s.bar->area, 1e-4);  // default
  EXPECT_EQ(s.run.name, "good");       // from the file stem
  EXPECT_EQ(s.lines.at("bar.elements"), 9);
  // The echo holds every key of every present section, defaults included.
  EXPECT_EQ(s.echo["bar"]["area"], 1e-4);
  EXPECT_EQ(s.echo["run"]["max_steps"], 100000000);
  EXPECT_TRUE(s.echo["output"].contains("snapshot_interval"));
  EXPECT_FALSE(s.echo.contains("spring_mass"));
}

TEST(SceneReader, MaterialOnlyFileNeedsNoRunSection) {
  const Scene s = read_scene_string("[material]\nreference_density = 1000\nsound_speed = 1480\nus_up_slope = 1.79\n",
                                    "water.toml", SceneUse::material_only);
  ASSERT_TRUE(s.material.has_value());
  EXPECT_EQ(s.material->eos, EosModel::us_up);
  EXPECT_DOUBLE_EQ(s.material->gruneisen_gamma0, 0.0);
}

TEST(SceneReader, SchemaDeclaresUnitAndDocForEveryKey) {
  for (const auto& section : scene_schema()) {
    EXPECT_FALSE(section.doc.empty()) << section.name;
    for (const auto& p : section.params) {
      EXPECT_FALSE(p.doc.empty()) << section.name << "." << p.key;
      if (p.type == ParamType::real || p.type == ParamType::integer) {
        EXPECT_FALSE(p.unit.empty()) << section.name << "." << p.key << " has no unit";
      }
    }
  }
}

struct BadCase {
  const char* name;
  const char* text;
  int line;
  const char* key;       // must appear in the message
  const char* problem;   // must appear in the message
};

// Each bad scene must fail before any work with a message naming file, line and key.
const BadCase bad_cases[] = {
    {"syntax_error", "[run\nend_time = 1\n", 1, "TOML syntax error", "TOML"},
    {"duplicate_key", "[run]\nend_time = 1\nend_time = 2\n", 3, "end_time", "TOML syntax error"},
    {"unknown_section", "[rnu]\nend_time = 1\n", 1, "rnu", "did you mean \"run\""},
    {"unknown_key", "[run]\nend_tme = 1.0\n[spring_mass]\nmass = 1\nstiffness = 1\n", 2, "end_tme",
     "did you mean \"end_time\""},
    {"wrong_type_string", "[run]\nend_time = \"fast\"\n", 2, "end_time", "wrong type, a string was given"},
    {"negative_time", "[run]\nend_time = -1.0\n", 2, "end_time", "out of range"},
    {"float_for_integer", "[run]\nend_time = 1\n[bar]\nlength = 1\ndensity = 1\nyoungs_modulus = 1\nelements = 2.5\n",
     7, "elements", "wrong type, a real number was given"},
    {"zero_elements", "[run]\nend_time = 1\n[bar]\nlength = 1\ndensity = 1\nyoungs_modulus = 1\nelements = 0\n", 7,
     "elements", "out of range"},
    {"bad_choice", "[run]\nend_time = 1\n[bar]\nlength = 1\ndensity = 1\nyoungs_modulus = 1\nelements = 2\nfixed_end = \"lft\"\n",
     8, "fixed_end", "did you mean \"left\""},
    {"missing_required", "[run]\nend_time = 1\n\n[spring_mass]\nmass = 1.0\n", 4, "stiffness", "missing required key"},
    {"missing_file",
     "[run]\nend_time = 1\n[bar]\nlength = 1\ndensity = 1\nyoungs_modulus = 1\nelements = 2\ninitial_displacement = "
     "\"file\"\ninitial_file = \"no_such_file.csv\"\n",
     9, "initial_file", "file not found"},
    {"nan_value", "[run]\nend_time = 1\n[spring_mass]\nmass = nan\nstiffness = 1\n", 4, "mass", "not a finite number"},
    {"array_for_real", "[run]\nend_time = 1\n[spring_mass]\nmass = [1, 2]\nstiffness = 1\n", 4, "mass",
     "wrong type, an array was given"},
    {"boolean_wrong_type", "[run]\nend_time = 1\nallow_unstable_dt = 1\n", 3, "allow_unstable_dt", "wrong type"},
    {"section_as_value", "run = 5\n", 1, "run", "must be a section"},
    {"nothing_to_simulate", "[run]\nend_time = 1\n", 1, "[spring_mass]", "nothing to simulate"},
    {"two_structures",
     "[run]\nend_time = 1\n[spring_mass]\nmass = 1\nstiffness = 1\n[bar]\nlength = 1\ndensity = 1\nyoungs_modulus = "
     "1\nelements = 2\n",
     6, "[bar]", "exclusive in one scene"},
    {"file_without_choice",
     "[run]\nend_time = 1\n[bar]\nlength = 1\ndensity = 1\nyoungs_modulus = 1\nelements = 2\ninitial_file = "
     "\"good.toml\"\n",
     8, "initial_file", "initial_displacement"},
    {"choice_without_file",
     "[run]\nend_time = 1\n[bar]\nlength = 1\ndensity = 1\nyoungs_modulus = 1\nelements = 2\ninitial_displacement = "
     "\"file\"\n",
     8, "initial_file", "needs"},
    {"snapshot_after_end", "[run]\nend_time = 1\n[spring_mass]\nmass = 1\nstiffness = 1\n[output]\nsnapshot_interval = 5\n",
     7, "snapshot_interval", "exceeds"},
    {"missing_run", "[spring_mass]\nmass = 1\nstiffness = 1\n", 1, "[run]", "missing section"},
    {"negative_threads", "[run]\nend_time = 1\nthreads = -1\n", 3, "threads", "out of range"},
    {"safety_above_one", "[run]\nend_time = 1\ndt_safety = 1.5\n", 3, "dt_safety", "out of range"},
    {"unstable_flag_without_dt", "[run]\nend_time = 1\nallow_unstable_dt = true\n[spring_mass]\nmass = 1\nstiffness = 1\n",
     3, "allow_unstable_dt", "fixed step"},
    {"implicit_viscosity_with_reported_walls",
     "[run]\nend_time = 1\n[material]\nreference_density = 1000\nsound_speed = 10\n[sph]\ndp = 0.1\n"
     "viscosity_integration = \"implicit\"\n[domain]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n[[fluid_box]]\nmin = [0, 0, 0]\n"
     "max = [0.5, 0.5, 0.5]\n[[wall_box]]\nmin = [0.5, 0, 0]\nmax = [1, 1, 1]\nreport_force = true\n",
     8, "viscosity_integration", "allowed there: \"explicit\""},
    {"slope_out_of_range", "[material]\nreference_density = 1000\nsound_speed = 1480\nus_up_slope = 11\n", 4,
     "us_up_slope", "out of range"},
    // A soil's signal speed follows from E and nu: a second one is refused, as is a missing E.
    {"soil_with_sound_speed",
     "[run]\nend_time = 1\n[material]\nreference_density = 1500\nsound_speed = 50\nrheology = \"drucker_prager\"\n"
     "youngs_modulus = 5e6\n[sph]\ndp = 0.1\n[domain]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n[[fluid_box]]\nmin = [0, 0, 0]\n"
     "max = [0.5, 0.5, 0.5]\n",
     5, "sound_speed", "follows from youngs_modulus"},
    {"soil_without_youngs_modulus",
     "[run]\nend_time = 1\n[material]\nreference_density = 1500\nrheology = \"drucker_prager\"\n[sph]\ndp = 0.1\n"
     "[domain]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n[[fluid_box]]\nmin = [0, 0, 0]\nmax = [0.5, 0.5, 0.5]\n",
     3, "youngs_modulus", "needs youngs_modulus > 0"},
    {"soil_dilatancy_above_friction",
     "[run]\nend_time = 1\n[material]\nreference_density = 1500\nrheology = \"drucker_prager\"\nyoungs_modulus = 5e6\n"
     "friction_angle = 30\ndilatancy_angle = 35\n[sph]\ndp = 0.1\n[domain]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n"
     "[[fluid_box]]\nmin = [0, 0, 0]\nmax = [0.5, 0.5, 0.5]\n",
     8, "dilatancy_angle", "need 0 <= psi <= phi"},
    {"soil_density_unknown",
     "[run]\nend_time = 1\n[material]\nreference_density = 1500\nrheology = \"drucker_prager\"\nyoungs_modulus = 5e6\n"
     "soil_density = \"summation\"\n[sph]\ndp = 0.1\n[domain]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n"
     "[[fluid_box]]\nmin = [0, 0, 0]\nmax = [0.5, 0.5, 0.5]\n",
     7, "soil_density", "\"continuity\""},
    // A soil of constant density (the default) has no density to diffuse: the key is refused
    // where it is written; with soil_density = "continuity" it is accepted.
    {"soil_constant_density_with_diffusion",
     "[run]\nend_time = 1\n[material]\nreference_density = 1500\nrheology = \"drucker_prager\"\nyoungs_modulus = 5e6\n"
     "[sph]\ndp = 0.1\ndensity_diffusion = 0.1\n[domain]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n"
     "[[fluid_box]]\nmin = [0, 0, 0]\nmax = [0.5, 0.5, 0.5]\n",
     9, "density_diffusion", "nothing to diffuse"},
    // A fluid has no stress tensor to diffuse: the key is refused on its line.
    {"stress_diffusion_on_a_fluid",
     "[run]\nend_time = 1\n[material]\nreference_density = 1000\nsound_speed = 10\neos = \"tait\"\nstress_diffusion = 0.1\n"
     "[sph]\ndp = 0.1\n[domain]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n[[fluid_box]]\nmin = [0, 0, 0]\nmax = [0.5, 0.5, 0.5]\n",
     7, "stress_diffusion", "needs rheology = \"drucker_prager\""},
    // Coulomb walls (sph/wall_friction.hpp): a soil's only; friction on a no-slip wall would do
    // nothing; a reported force would leave the friction out.
    {"coulomb_wall_with_a_fluid",
     "[run]\nend_time = 1\n[material]\nreference_density = 1000\nsound_speed = 10\neos = \"tait\"\n[sph]\ndp = 0.1\n"
     "[domain]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n[[fluid_box]]\nmin = [0, 0, 0.5]\nmax = [0.5, 0.5, 1]\n[[wall_box]]\n"
     "min = [0, 0, 0]\nmax = [1, 1, 0.3]\nslip = \"coulomb\"\nfriction = 0.5\n",
     18, "slip", "rheology = \"drucker_prager\""},
    {"friction_on_a_no_slip_wall",
     "[run]\nend_time = 1\n[material]\nreference_density = 1500\nrheology = \"drucker_prager\"\nyoungs_modulus = 5e6\n"
     "[sph]\ndp = 0.1\n[domain]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n[[fluid_box]]\nmin = [0, 0, 0.5]\n"
     "max = [0.5, 0.5, 1]\n[[wall_box]]\nmin = [0, 0, 0]\nmax = [1, 1, 0.3]\nfriction = 0.5\n",
     18, "friction", "set slip = \"coulomb\""},
    {"coulomb_wall_reporting_its_force",
     "[run]\nend_time = 1\n[material]\nreference_density = 1500\nrheology = \"drucker_prager\"\nyoungs_modulus = 5e6\n"
     "[sph]\ndp = 0.1\n[domain]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n[[fluid_box]]\nmin = [0, 0, 0.5]\n"
     "max = [0.5, 0.5, 1]\n[[wall_box]]\nmin = [0, 0, 0]\nmax = [1, 1, 0.3]\nslip = \"coulomb\"\nfriction = 0.5\n"
     "report_force = true\n",
     20, "report_force", "leave out the friction"},
    {"fluid_without_sound_speed",
     "[run]\nend_time = 1\n[material]\nreference_density = 1000\n[sph]\ndp = 0.1\n[domain]\nmin = [0, 0, 0]\n"
     "max = [1, 1, 1]\n[[fluid_box]]\nmin = [0, 0, 0]\nmax = [0.5, 0.5, 0.5]\n",
     3, "sound_speed", "needs sound_speed > 0"},
};

// With soil_density = "continuity" the soil's density evolves, and a diffusion of it is accepted.
TEST(SceneReader, ContinuitySoilAcceptsDensityDiffusion) {
  const Scene s = read_scene_string(
      "[run]\nend_time = 1\n[material]\nreference_density = 1500\nrheology = \"drucker_prager\"\n"
      "youngs_modulus = 5e6\nsoil_density = \"continuity\"\n[sph]\ndp = 0.1\ndensity_diffusion = 0.1\n[domain]\n"
      "min = [0, 0, 0]\nmax = [1, 1, 1]\n[[fluid_box]]\nmin = [0, 0, 0]\nmax = [0.5, 0.5, 0.5]\n",
      "continuity_soil.toml");
  EXPECT_EQ(s.material->soil_density, SoilDensity::continuity);
  EXPECT_DOUBLE_EQ(s.sph->density_diffusion, 0.1);
}

// A soil's sound speed is its P-wave speed, derived and echoed.
TEST(SceneReader, SoilDerivesItsWaveSpeed) {
  const Scene s = read_scene_string(
      "[run]\nend_time = 1\n[material]\nreference_density = 1500\nrheology = \"drucker_prager\"\n"
      "youngs_modulus = 5e6\npoisson_ratio = 0.3\nfriction_angle = 30\n[sph]\ndp = 0.1\n[domain]\nmin = [0, 0, 0]\n"
      "max = [1, 1, 1]\n[[fluid_box]]\nmin = [0, 0, 0]\nmax = [0.5, 0.5, 0.5]\n",
      "soil.toml");
  const double K = 5e6 / (3.0 * 0.4), G = 5e6 / 2.6;
  EXPECT_NEAR(s.material->sound_speed, std::sqrt((K + 4.0 * G / 3.0) / 1500.0), 1e-12);
  EXPECT_EQ(s.echo["material"]["sound_speed"], s.material->sound_speed);
  EXPECT_EQ(s.material->rheology, RheologyModel::drucker_prager);
  EXPECT_EQ(s.material->soil_density, SoilDensity::constant);  // the default (moriguchi_flume README)
}

// Shown by GoogleTest instead of the struct's bytes.
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadScene : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScene, FailsWithFileLineAndKey) {
  const BadCase& c = GetParam();
  test::TempDir dir("bad");
  test::write_file(dir / "good.toml", good_bar);  // a file that exists, for path keys
  const auto file = dir / "bad.toml";
  const SceneUse use = std::string(c.name) == "slope_out_of_range" ? SceneUse::material_only : SceneUse::run;
  try {
    (void)read_scene_string(c.text, file, use);
    FAIL() << c.name << ": no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input) << c.name;
    EXPECT_EQ(e.exit_code(), 2);
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file.string() + ":" + std::to_string(c.line) + ":"), std::string::npos)
        << c.name << ": message does not name line " << c.line << ": " << msg;
    EXPECT_NE(msg.find(c.key), std::string::npos) << c.name << ": message does not name " << c.key << ": " << msg;
    EXPECT_NE(msg.find(c.problem), std::string::npos) << c.name << ": " << msg;
  }
}

INSTANTIATE_TEST_SUITE_P(AllBadInputs, BadScene, ::testing::ValuesIn(bad_cases),
                         [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

TEST(SceneReader, OutOfRangeMessageSaysWhatIsAllowed) {
  try {
    (void)read_scene_string("[run]\nend_time = 1\n[spring_mass]\nmass = -2\nstiffness = 1\n", "s.toml");
    FAIL();
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("mass = -2"), std::string::npos) << msg;  // the value given
    EXPECT_NE(msg.find("> 0"), std::string::npos) << msg;        // what is allowed
    EXPECT_NE(msg.find("[kg]"), std::string::npos) << msg;       // the unit
  }
}

TEST(SceneReader, FixedStepAboveStableEstimateIsRejectedBeforeRunning) {
  const Scene s = read_scene_string("[run]\nend_time = 1\ndt = 0.5\n[spring_mass]\nmass = 1\nstiffness = 100\n", "s.toml");
  try {
    (void)build_model(s);  // estimate 2 sqrt(m/k) = 0.2 s
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("s.toml:3:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("dt"), std::string::npos) << msg;
    EXPECT_NE(msg.find("allow_unstable_dt"), std::string::npos) << msg;
  }
}

TEST(SceneReader, InitialFileWithWrongNodeCountIsRejected) {
  test::TempDir dir("init");
  test::write_file(dir / "u.csv", "displacement\n0\n0.001\n");
  test::write_file(dir / "s.toml",
                   "[run]\nend_time = 1e-3\n[bar]\nlength = 1\ndensity = 1\nyoungs_modulus = 1\nelements = 4\n"
                   "initial_displacement = \"file\"\ninitial_file = \"u.csv\"\n");
  const Scene s = read_scene(dir / "s.toml");
  try {
    (void)build_model(s);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("5 nodes"), std::string::npos) << e.what();
  }
}

// Found by fuzzing the scene reader with overrides (tests/fuzz/, issue 14): an index that is not
// a number threw std::invalid_argument past the Error facility, and an override into an array
// of values ("a = [1, 2]", then a.0.name=...) wrote through a null table.
TEST(SceneReader, OverridesWithABadIndexOrIntoValuesAreInputErrors) {
  auto message = [](const std::string& text, const std::string& override_text) {
    try {
      (void)read_scene_string(text, "o.toml", SceneUse::run, {override_text});
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::input) << e.what();
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string boxes = std::string(good_bar) + "\n[[fluid_box]]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n";
  std::string m = message(boxes, "fluid_box.x.name=\"a\"");
  EXPECT_NE(m.find("must be a whole number counting from 0"), std::string::npos) << m;
  m = message(boxes, "fluid_box.-1.name=\"a\"");
  EXPECT_NE(m.find("must be a whole number counting from 0"), std::string::npos) << m;
  m = message(boxes, "fluid_box.99999999999999999999.name=\"a\"");
  EXPECT_NE(m.find("must be a whole number counting from 0"), std::string::npos) << m;
  m = message(boxes, "fluid_box.1.name=\"a\"");
  EXPECT_NE(m.find("no [[fluid_box]] number 1"), std::string::npos) << m;
  m = message("a = [1, 2]\n", "a.0.name=1");
  EXPECT_NE(m.find("is not a list of sections"), std::string::npos) << m;
  // A good index still reaches the section (the box then fails later, for want of [sph]).
  m = message(boxes, "fluid_box.0.name=\"a\"");
  EXPECT_NE(m.find("no [sph] section"), std::string::npos) << m;
}

}  // namespace
}  // namespace sphfdem
