// Fuzzes the JSON scene reader (parse, key/type checks, validation). Every rejection must be a
// SceneError; an accepted scene must survive to_json / scene_from_json unchanged.
#include "fuzz_support.hpp"

#include "dd_opt/elastodynamics/scene.hpp"

#include <nlohmann/json.hpp>

#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dd_opt::elastodynamics;
  Scene scene;
  try {
    scene = scene_from_json_text(dd_opt::fuzz::as_text(data, size), "fuzz.json", dd_opt::fuzz::scratch_dir());
  } catch (const SceneError&) {
    return 0;
  }
  if (!(scene_from_json(to_json(scene), "fuzz.json (written back)", dd_opt::fuzz::scratch_dir()) == scene))
    std::abort();
  return 0;
}
