#include "dd_opt/elastodynamics/warm_start.hpp"

namespace dd_opt::elastodynamics {

namespace {
constexpr std::string_view kWarmStartNames[] = {"previous", "explicit_euler", "predictor", "predictor_elastic",
                                                "predictor_half_elastic", "jacobi"};
}  // namespace

std::string_view to_string(WarmStart w) {
  const int i = to_original(w);
  return i >= 0 && i < 6 ? kWarmStartNames[i] : std::string_view("invalid");
}

std::optional<WarmStart> parse_warm_start(std::string_view s) {
  for (int i = 0; i < 6; ++i)
    if (kWarmStartNames[i] == s) return static_cast<WarmStart>(i);
  return std::nullopt;
}

std::optional<WarmStart> warm_start_from_original(long long value) {
  if (value < 0 || value > 5) return std::nullopt;
  return static_cast<WarmStart>(value);
}

}  // namespace dd_opt::elastodynamics
