// Fuzzes the importer of the original DOT scripts. The mesh directory holds (empty) files named
// like the shared scenes' meshes so that `shape input` lines can succeed. Every rejection must be
// a SceneError.
#include "fuzz_support.hpp"

#include "dd_opt/elastodynamics/dot_script.hpp"
#include "dd_opt/elastodynamics/scene.hpp"

#include <string>
#include <vector>

namespace {
const std::filesystem::path& mesh_dir() {
  static const std::filesystem::path dir = [] {
    for (const char* name : {"bunny5K.msh", "horse7K.msh", "monkey18K.msh", "bar17K.msh", "kingkong18K.msh",
                             "Armadillo13K_ipc.msh", "m.node", "m.ele", "m.msh"})
      dd_opt::fuzz::write_file(name, "");
    return dd_opt::fuzz::scratch_dir();
  }();
  return dir;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dd_opt::elastodynamics;
  std::vector<std::string> warnings;
  try {
    (void)import_dot_script_text(dd_opt::fuzz::as_text(data, size), "fuzz_DOT.txt", mesh_dir(), &warnings);
  } catch (const SceneError&) {
  }
  return 0;
}
