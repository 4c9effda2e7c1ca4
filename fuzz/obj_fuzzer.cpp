// Fuzzes the OBJ readers: triangle surfaces (read_obj_surface) and planar triangle meshes
// (read_planar_obj). Every rejection must be a MeshError.
#include "fuzz_support.hpp"

#include "dd_opt/mesh/obj.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = dd_opt::fuzz::write_file("input.obj", dd_opt::fuzz::as_text(data, size));
  try {
    (void)dd_opt::mesh::read_obj_surface(path);
  } catch (const dd_opt::mesh::MeshError&) {
  }
  try {
    (void)dd_opt::mesh::read_planar_obj(path);
  } catch (const dd_opt::mesh::MeshError&) {
  }
  try {
    (void)dd_opt::mesh::read_planar_obj(path, {.allow_inverted = true, .allow_degenerate = true});
  } catch (const dd_opt::mesh::MeshError&) {
  }
  return 0;
}
