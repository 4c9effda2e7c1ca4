// Fuzzes the gmsh MSH reader (2.2, 4.0, 4.1; ASCII and binary). Every rejection must be a MeshError.
#include "fuzz_support.hpp"

#include "dd_opt/mesh/msh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = dd_opt::fuzz::write_file("input.msh", dd_opt::fuzz::as_text(data, size));
  try {
    (void)dd_opt::mesh::read_msh(path, 3);
  } catch (const dd_opt::mesh::MeshError&) {
  }
  try {
    (void)dd_opt::mesh::read_msh(path, 2, {.allow_inverted = true, .allow_degenerate = true});
  } catch (const dd_opt::mesh::MeshError&) {
  }
  return 0;
}
