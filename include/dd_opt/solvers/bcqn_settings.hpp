#pragma once
/// @file
/// The options BCQN adds to L-BFGS's (the method is in solvers/bcqn.hpp): what a problem's own
/// options struct names without including the solver.

#include "dd_opt/core/option_record.hpp"

#include <cmath>
#include <optional>
#include <string>
#include <string_view>

namespace dd_opt {

/// How the secant pairs are blended with the proxy.
enum class BcqnBlend {
  kAdaptive,  ///< β = clamp(blend_scale · yᵀLs, 0, 1) (BCQN)
  kLbfgs,     ///< β ≡ 0: L-BFGS with the proxy as initial Hessian
  kSobolev,   ///< β ≡ 1: Sobolev gradient descent, p = −L⁻¹g
};

inline const char* to_string(BcqnBlend b) {
  switch (b) {
    case BcqnBlend::kAdaptive: return "adaptive";
    case BcqnBlend::kLbfgs: return "lbfgs";
    case BcqnBlend::kSobolev: return "sobolev";
  }
  return "unknown";
}

/// Parses "adaptive", "lbfgs", "sobolev"; nullopt otherwise.
inline std::optional<BcqnBlend> bcqn_blend_from_string(std::string_view name) {
  for (BcqnBlend b : {BcqnBlend::kAdaptive, BcqnBlend::kLbfgs, BcqnBlend::kSobolev})
    if (name == to_string(b)) return b;
  return std::nullopt;
}

/// The fields BCQN adds to L-BFGS's.
struct BcqnSettings {
  bool cure = true;                        ///< the barrier-aware direction filter
  BcqnBlend blend = BcqnBlend::kAdaptive;
  double blend_scale = 0.0;                ///< > 0 for the adaptive blend (`bcqn_blend_scale`)
  int cure_sweeps = 20;                    ///< projected Jacobi sweeps per direction
  double cure_relaxation = 0.5;            ///< ω ∈ (0, 1]
  double cure_tolerance = 1e-6;            ///< stop when the Fischer–Burmeister residual is below this
  double cure_stall = 1e-3;                ///< ... or changes by less than this fraction in a sweep

  bool validate(std::string* error) const {
    auto fail = [&](const char* m) { if (error) *error = m; return false; };
    if (blend == BcqnBlend::kAdaptive && !(blend_scale > 0.0 && std::isfinite(blend_scale)))
      return fail("bcqn.blend_scale must be finite and > 0 for the adaptive blend");
    if (!(blend_scale >= 0.0 && std::isfinite(blend_scale))) return fail("bcqn.blend_scale must be finite and >= 0");
    if (cure_sweeps < 0) return fail("bcqn.cure_sweeps must be >= 0");
    if (!(cure_relaxation > 0.0 && cure_relaxation <= 1.0)) return fail("bcqn.cure_relaxation must be in (0, 1]");
    if (!(cure_tolerance >= 0.0 && std::isfinite(cure_tolerance))) return fail("bcqn.cure_tolerance must be finite and >= 0");
    if (!(cure_stall >= 0.0 && cure_stall < 1.0)) return fail("bcqn.cure_stall must be in [0, 1)");
    return true;
  }

  /// Every field, named as here.
  OptionRecord record() const {
    OptionRecord r;
    r.add("cure", cure);
    r.add("blend", to_string(blend));
    r.add("blend_scale", blend_scale);
    r.add("cure_sweeps", cure_sweeps);
    r.add("cure_relaxation", cure_relaxation);
    r.add("cure_tolerance", cure_tolerance);
    r.add("cure_stall", cure_stall);
    return r;
  }
};

}  // namespace dd_opt
