// Fuzzes the slab-rule parser (one rule per line, 2D and 3D) and applies the accepted rules to a
// small point set. Every rejection must be a DeformError.
#include "fuzz_support.hpp"

#include "dd_opt/deform/handles.hpp"

#include <Eigen/Core>

#include <string_view>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dd_opt::deform;
  const std::string_view text = dd_opt::fuzz::as_text(data, size);
  for (int dim : {2, 3}) {
    std::vector<SlabRule> rules;
    for (std::size_t start = 0; start <= text.size();) {
      std::size_t end = text.find('\n', start);
      if (end == std::string_view::npos) end = text.size();
      try {
        rules.push_back(parse_slab_rule(text.substr(start, end - start), dim));
      } catch (const DeformError&) {
      }
      start = end + 1;
    }
    Eigen::MatrixXd rest(27, dim);
    for (int i = 0; i < 27; ++i)
      for (int k = 0; k < dim; ++k) rest(i, k) = (i / (k == 0 ? 1 : k == 1 ? 3 : 9)) % 3 * 0.5;
    try {
      (void)handles_from_rules(rest, rules);
    } catch (const DeformError&) {
    }
  }
  return 0;
}
