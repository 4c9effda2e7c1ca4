#pragma once
/// @file
/// Largest non-inverting step of a simplex (Smith & Schaefer 2015).
///
/// Along x + t·dx the signed measure of a simplex, det(E + tQ) (E, Q the edge matrices of x and
/// dx), is a polynomial of degree ≤ d in t. `max_non_inverting_step` returns the first t > 0 at
/// which it reaches 0, or +∞.
///
/// **Robustness.** No closed-form root formula is trusted. The polynomial's critical points (the
/// roots of its derivative, by the cancellation-free quadratic formula) split (0, ∞) into at most
/// three monotone pieces; the first piece whose end is non-positive brackets the root, which a
/// safeguarded Newton/bisection iteration narrows to a few ulps. "Non-positive" means below the
/// polynomial's own rounding level (8ε × Σ|c_k| t^k), so a tangential touch of zero within rounding
/// counts as a root. The returned t is the lower end of the final bracket: the measure is positive
/// on [0, t) and ~0 at t; the result never overestimates (up to that rounding level). Degenerate
/// leading coefficients (a linear or constant polynomial, tiny cubic terms) need no special case.

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace dd_opt::isotropic {

/// Coefficients c₀ + c₁t + c₂t² + c₃t³ of det(E + tQ) for 2×2 (c₃ = 0) or 3×3 matrices.
inline std::array<double, 4> determinant_polynomial(const Eigen::Matrix2d& E, const Eigen::Matrix2d& Q) {
  auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a[0] * b[1] - a[1] * b[0]; };
  const Eigen::Vector2d e1 = E.col(0), e2 = E.col(1), q1 = Q.col(0), q2 = Q.col(1);
  return {cross(e1, e2), cross(e1, q2) + cross(q1, e2), cross(q1, q2), 0.0};
}

inline std::array<double, 4> determinant_polynomial(const Eigen::Matrix3d& E, const Eigen::Matrix3d& Q) {
  auto det = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - b[0] * (a[1] * c[2] - a[2] * c[1]) + c[0] * (a[1] * b[2] - a[2] * b[1]);
  };
  const Eigen::Vector3d e1 = E.col(0), e2 = E.col(1), e3 = E.col(2), q1 = Q.col(0), q2 = Q.col(1), q3 = Q.col(2);
  return {det(e1, e2, e3), det(q1, e2, e3) + det(e1, q2, e3) + det(e1, e2, q3),
          det(e1, q2, q3) + det(q1, e2, q3) + det(q1, q2, e3), det(q1, q2, q3)};
}

namespace detail {

struct Cubic {
  std::array<double, 4> c;
  double value(double t) const { return c[0] + t * (c[1] + t * (c[2] + t * c[3])); }
  double slope(double t) const { return c[1] + t * (2.0 * c[2] + t * 3.0 * c[3]); }
  /// Value minus its rounding level: ≤ 0 means "reached zero".
  double margin(double t) const {
    const double at = std::abs(t);
    const double level = std::abs(c[0]) + at * (std::abs(c[1]) + at * (std::abs(c[2]) + at * std::abs(c[3])));
    return value(t) - 8.0 * std::numeric_limits<double>::epsilon() * level;
  }
};

/// Narrows a bracket lo < hi with margin(lo) > 0 ≥ margin(hi); returns lo.
inline double narrow_bracket(const Cubic& f, double lo, double hi) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  double t = hi;
  for (int it = 0; it < 300 && hi - lo > 4.0 * eps * hi; ++it) {
    // Newton from the current point; bisection (geometric for wide brackets) if it leaves the bracket.
    const double slope = f.slope(t);
    double next = slope != 0.0 ? t - f.value(t) / slope : lo;
    if (!(next > lo && next < hi)) next = (lo > 0.0 && hi > 4.0 * lo) ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
    // Guarantee progress: never closer than a small fraction of the bracket to its ends.
    const double w = hi - lo;
    next = std::clamp(next, lo + 1e-3 * w, hi - 1e-3 * w);
    if (!(next > lo && next < hi)) break;
    if (f.margin(next) > 0.0) {
      lo = next;
    } else {
      hi = next;
    }
    t = next;
  }
  return lo;
}

}  // namespace detail

/// The smallest t > 0 at which the polynomial c₀ + c₁t + c₂t² + c₃t³ (with c₀ > 0) reaches zero
/// (within its rounding level), or +∞ if it stays positive; 0 if c₀ ≤ 0 or a coefficient is not
/// finite.
inline double smallest_positive_root(const std::array<double, 4>& coeffs) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const detail::Cubic f{coeffs};
  for (double c : coeffs)
    if (!std::isfinite(c)) return 0.0;
  if (!(f.margin(0.0) > 0.0)) return 0.0;
  // Critical points: roots of 3c₃t² + 2c₂t + c₁, by the stable quadratic formula.
  std::array<double, 2> crit{kInf, kInf};
  int ncrit = 0;
  {
    const double A = 3.0 * coeffs[3], B = 2.0 * coeffs[2], C = coeffs[1];
    auto keep = [&](double r) {
      if (r > 0.0 && std::isfinite(r)) crit[ncrit++] = r;
    };
    if (A == 0.0) {
      if (B != 0.0) keep(-C / B);
    } else {
      const double disc = B * B - 4.0 * A * C;
      if (disc >= 0.0) {
        const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
        keep(q / A);
        if (q != 0.0) keep(C / q);
      }
    }
    if (ncrit == 2 && crit[1] < crit[0]) std::swap(crit[0], crit[1]);
  }
  // Monotone pieces [lo, crit...], the last one unbounded.
  double lo = 0.0;
  for (int k = 0; k < ncrit; ++k) {
    const double hi = crit[k];
    if (!(hi > lo)) continue;
    if (f.margin(hi) <= 0.0) return detail::narrow_bracket(f, lo, hi);
    lo = hi;
  }
  // Last piece [lo, ∞): the sign at infinity is that of the leading nonzero coefficient.
  int deg = 3;
  while (deg > 0 && coeffs[deg] == 0.0) --deg;
  if (deg == 0 || coeffs[deg] > 0.0) return kInf;
  // Cauchy bound on the roots: 1 + max_k |c_k / c_deg|.
  double bound = 0.0;
  for (int k = 0; k < deg; ++k) bound = std::max(bound, std::abs(coeffs[k] / coeffs[deg]));
  double hi = std::max(lo, 1.0 + bound);
  if (!std::isfinite(hi)) hi = std::numeric_limits<double>::max();
  // The rounding margin grows with t; double until the end is really non-positive.
  for (int it = 0; it < 64 && f.margin(hi) > 0.0 && hi < 1e300; ++it) hi *= 2.0;
  if (f.margin(hi) > 0.0) return kInf;
  return detail::narrow_bracket(f, lo, hi);
}

namespace detail {
/// Zeroes the coefficients c₁…c₃ that are at the rounding level of their own terms (bounded by
/// products of column norms, Hadamard), e.g. the cubic term of a rotation velocity, which would
/// otherwise put a spurious root near t ~ 1/ε.
template <int d>
void drop_rounding_noise(const Eigen::Matrix<double, d, d>& E, const Eigen::Matrix<double, d, d>& Q,
                         std::array<double, 4>& c) {
  constexpr double tol = 64.0 * std::numeric_limits<double>::epsilon();
  std::array<double, 4> m{};
  if constexpr (d == 2) {
    const double e1 = E.col(0).norm(), e2 = E.col(1).norm(), q1 = Q.col(0).norm(), q2 = Q.col(1).norm();
    m = {e1 * e2, e1 * q2 + q1 * e2, q1 * q2, 0.0};
  } else {
    const double e1 = E.col(0).norm(), e2 = E.col(1).norm(), e3 = E.col(2).norm();
    const double q1 = Q.col(0).norm(), q2 = Q.col(1).norm(), q3 = Q.col(2).norm();
    m = {e1 * e2 * e3, q1 * e2 * e3 + e1 * q2 * e3 + e1 * e2 * q3, e1 * q2 * q3 + q1 * e2 * q3 + q1 * q2 * e3,
         q1 * q2 * q3};
  }
  for (int k = 1; k < 4; ++k)
    if (std::abs(c[k]) <= tol * m[k]) c[k] = 0.0;
}
}  // namespace detail

/// Largest step t such that det(E + sQ) keeps the sign of det E for all s in [0, t): the first
/// positive root of the determinant polynomial (coefficients at their rounding level dropped),
/// +∞ if none; 0 if det E is 0 or not finite.
template <int d>
double max_non_inverting_step(const Eigen::Matrix<double, d, d>& E, const Eigen::Matrix<double, d, d>& Q) {
  std::array<double, 4> c = determinant_polynomial(E, Q);
  detail::drop_rounding_noise<d>(E, Q, c);
  if (c[0] < 0.0)
    for (double& x : c) x = -x;
  return smallest_positive_root(c);
}

}  // namespace dd_opt::isotropic
