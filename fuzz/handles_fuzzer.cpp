// Fuzzes the handle-file reader (2D and 3D, a 50-vertex mesh). Every rejection must be a DeformError.
#include "fuzz_support.hpp"

#include "dd_opt/deform/handles.hpp"

#include <sstream>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dd_opt::deform;
  const std::string text(dd_opt::fuzz::as_text(data, size));
  for (int dim : {2, 3}) {
    std::istringstream in(text);
    try {
      (void)parse_handles(in, "fuzz_handles.txt", 50, dim);
    } catch (const DeformError&) {
    }
  }
  return 0;
}
