// Fuzzes the TetGen / Triangle .node + .ele reader. The input is the .node file, then a line
// "#--ele--", then the .ele file (without that line the .ele file is empty). Every rejection
// must be a MeshError.
#include "fuzz_support.hpp"

#include "dd_opt/mesh/tetgen.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = dd_opt::fuzz::as_text(data, size);
  constexpr std::string_view kSeparator = "#--ele--\n";
  const std::size_t cut = text.find(kSeparator);
  const std::string_view node = text.substr(0, cut);
  const std::string_view ele = cut == std::string_view::npos ? std::string_view{} : text.substr(cut + kSeparator.size());
  const auto path = dd_opt::fuzz::write_file("input.node", node);
  dd_opt::fuzz::write_file("input.ele", ele);
  try {
    (void)dd_opt::mesh::read_tetgen(path);
  } catch (const dd_opt::mesh::MeshError&) {
  }
  try {
    (void)dd_opt::mesh::read_tetgen(path, {.allow_inverted = true, .allow_degenerate = true});
  } catch (const dd_opt::mesh::MeshError&) {
  }
  return 0;
}
