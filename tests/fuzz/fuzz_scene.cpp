// Fuzz harness of the scene reader (solver/scene/scene_reader.cpp) through its public API,
// read_scene_string, in both uses (a run, a material-only file). Lines after a line "#--set"
// are overrides, as the CLI's --set passes them, so the override path is fuzzed as well; the
// mark is a TOML comment, so a seed without it is a plain scene file.
#include <cstdint>
#include <sstream>
#include <string>

#include "fuzz_support.hpp"
#include "scene/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sphfdem;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  std::string text = bytes;
  SceneOverrides overrides;
  const std::string mark = "#--set\n";
  std::size_t at = bytes.rfind(mark, 0) == 0 ? 0 : bytes.find("\n" + mark);
  if (at != std::string::npos && at > 0) ++at;  // past the newline that ends the scene text
  if (at != std::string::npos) {
    text = bytes.substr(0, at);
    std::istringstream rest(bytes.substr(at + mark.size()));
    for (std::string line; std::getline(rest, line);)
      if (!line.empty()) overrides.push_back(line);
  }
  for (SceneUse use : {SceneUse::run, SceneUse::material_only}) {
    fuzz::expect_input_errors_only([&] {
      const Scene s = read_scene_string(text, "fuzz.toml", use, overrides);
      // What the rest of the program takes on trust: the echo serialises (run.json), and
      // every section the reader accepted is in it.
      fuzz::check(s.echo.is_object(), "the scene echo is a JSON object");
      (void)s.echo.dump();
      fuzz::check(!s.sph || s.echo.contains("sph"), "an [sph] section is echoed");
    });
  }
  return 0;
}
