#pragma once
/// @file
/// Distortion energies for UV parameterization and 2D/3D deformation:
/// symmetric Dirichlet, ARAP, MIPS, AMIPS and BCQN's "conformal".
///
/// All except ARAP are barriers: `kNeedsPositiveDeterminant = true`, Ψ = +∞ for det F ≤ 0, and
/// their σ-functions are only called with every σ > 0. Their flip/twist eigenvalues are written
/// in closed form, so nothing is evaluated as a difference quotient.
///
/// Values are per unit rest measure, un-normalised (the minimum of 2D symmetric Dirichlet is 4).

#include "dd_opt/isotropic/model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dd_opt::isotropic {

/// Symmetric Dirichlet: Ψ = Σ σ_i² + σ_i⁻² = ‖F‖² + ‖F⁻¹‖²; minimum 2d at rotations.
struct SymmetricDirichlet {
  static constexpr bool kNeedsPositiveDeterminant = true;

  template <int d>
  double psi(const Vec<d>& s) const {
    return (s.array().square() + s.array().square().inverse()).sum();
  }
  template <int d>
  Vec<d> dpsi(const Vec<d>& s) const {
    return (2.0 * s.array() - 2.0 * s.array().cube().inverse()).matrix();
  }
  template <int d>
  Mat<d> d2psi(const Vec<d>& s) const {
    return (2.0 + 6.0 * s.array().square().square().inverse()).matrix().asDiagonal();
  }
  /// 2 + 2(σ_i² + σ_iσ_j + σ_j²)/(σ_iσ_j)³.
  template <int d>
  double flip_eigenvalue(int i, int j, const Vec<d>& s) const {
    const double a = s[i], b = s[j], ab = a * b;
    return 2.0 + 2.0 * (a * a + ab + b * b) / (ab * ab * ab);
  }
  /// 2 − 2(σ_i² − σ_iσ_j + σ_j²)/(σ_iσ_j)³.
  template <int d>
  double twist_eigenvalue(int i, int j, const Vec<d>& s) const {
    const double a = s[i], b = s[j], ab = a * b;
    return 2.0 - 2.0 * (a * a - ab + b * b) / (ab * ab * ab);
  }
};

/// As-rigid-as-possible: Ψ = Σ (σ_i − 1)² = ‖F − R‖². Finite for inverted elements (no barrier;
/// BCQN skips the inversion check for ARAP), so `kNeedsPositiveDeterminant = false`.
struct Arap {
  static constexpr bool kNeedsPositiveDeterminant = false;

  template <int d>
  double psi(const Vec<d>& s) const {
    return (s.array() - 1.0).square().sum();
  }
  template <int d>
  Vec<d> dpsi(const Vec<d>& s) const {
    return (2.0 * (s.array() - 1.0)).matrix();
  }
  template <int d>
  Mat<d> d2psi(const Vec<d>&) const {
    return 2.0 * Mat<d>::Identity();
  }
  /// 2.
  template <int d>
  double flip_eigenvalue(int, int, const Vec<d>&) const {
    return 2.0;
  }
  /// 2 − 4/(σ_i + σ_j), the denominator guarded (`guarded_sum`).
  template <int d>
  double twist_eigenvalue(int i, int j, const Vec<d>& s) const {
    return 2.0 - 4.0 / guarded_sum(s[i] + s[j]);
  }
};

/// MIPS, the conformal distortion. 2D: Ψ = σ₀/σ₁ + σ₁/σ₀ = ‖F‖²/det F (minimum 2).
/// 3D: Ψ = Σσ_i² / (3 J^{2/3}) = ‖F‖² / (3 det F^{2/3}) (minimum 1).
struct Mips {
  static constexpr bool kNeedsPositiveDeterminant = true;

  template <int d>
  double psi(const Vec<d>& s) const {
    if constexpr (d == 2) {
      return s[0] / s[1] + s[1] / s[0];
    } else {
      return s.squaredNorm() * jm23(s) / 3.0;
    }
  }
  template <int d>
  Vec<d> dpsi(const Vec<d>& s) const {
    if constexpr (d == 2) {
      return Vec<2>(1.0 / s[1] - s[1] / (s[0] * s[0]), 1.0 / s[0] - s[0] / (s[1] * s[1]));
    } else {
      const double c = jm23(s), I = s.squaredNorm();
      return ((2.0 / 3.0) * c * (s.array() - I / (3.0 * s.array()))).matrix();
    }
  }
  template <int d>
  Mat<d> d2psi(const Vec<d>& s) const {
    Mat<d> H;
    if constexpr (d == 2) {
      const double a = s[0], b = s[1];
      H(0, 0) = 2.0 * b / (a * a * a);
      H(1, 1) = 2.0 * a / (b * b * b);
      H(0, 1) = H(1, 0) = -(1.0 / (a * a) + 1.0 / (b * b));
    } else {
      const double c = jm23(s), I = s.squaredNorm();
      for (int i = 0; i < 3; ++i) H(i, i) = c * (-2.0 / 9.0 + (10.0 / 27.0) * I / (s[i] * s[i]));
      for (const auto& [i, j] : kPairs<3>)
        H(i, j) = H(j, i) = c * ((-4.0 / 9.0) * (s[i] / s[j] + s[j] / s[i]) + (4.0 / 27.0) * I / (s[i] * s[j]));
    }
    return H;
  }
  /// 2D: (σ₀ + σ₁)²/(σ₀σ₁)². 3D: (2/3) J^{−2/3} (1 + I/(3σ_iσ_j)), I = Σσ².
  template <int d>
  double flip_eigenvalue(int i, int j, const Vec<d>& s) const {
    if constexpr (d == 2) {
      const double p = s[0] * s[1], q = s[0] + s[1];
      return q * q / (p * p);
    } else {
      return (2.0 / 3.0) * jm23(s) * (1.0 + s.squaredNorm() / (3.0 * s[i] * s[j]));
    }
  }
  /// 2D: −(σ₀ − σ₁)²/(σ₀σ₁)² ≤ 0. 3D: (2/3) J^{−2/3} (1 − I/(3σ_iσ_j)).
  template <int d>
  double twist_eigenvalue(int i, int j, const Vec<d>& s) const {
    if constexpr (d == 2) {
      const double p = s[0] * s[1], q = s[0] - s[1];
      return -q * q / (p * p);
    } else {
      return (2.0 / 3.0) * jm23(s) * (1.0 - s.squaredNorm() / (3.0 * s[i] * s[j]));
    }
  }

 private:
  static double jm23(const Vec<3>& s) {  // J^{−2/3}
    const double c = std::cbrt(s.prod());
    return 1.0 / (c * c);
  }
};

/// AMIPS (BCQN's variant of Fu et al. 2015): Ψ = exp(s · Ψ_MIPS) with the MIPS of the same
/// dimension; minimum e^{2s} in 2D, e^{s} in 3D. Overflows to +∞ for extreme distortion.
struct Amips {
  static constexpr bool kNeedsPositiveDeterminant = true;
  double s = 1.0;  ///< exponent scale, > 0

  Amips() = default;
  /// @throws std::invalid_argument unless s is finite and > 0.
  explicit Amips(double s_) : s(s_) {
    if (!(s_ > 0.0) || !std::isfinite(s_))
      throw std::invalid_argument("Amips: the exponent scale s must be finite and > 0, got " + std::to_string(s_));
  }

  template <int d>
  double psi(const Vec<d>& x) const {
    return std::exp(s * Mips{}.psi<d>(x));
  }
  template <int d>
  Vec<d> dpsi(const Vec<d>& x) const {
    return (s * psi<d>(x)) * Mips{}.dpsi<d>(x);
  }
  template <int d>
  Mat<d> d2psi(const Vec<d>& x) const {
    const Vec<d> m1 = Mips{}.dpsi<d>(x);
    return (s * psi<d>(x)) * (Mips{}.d2psi<d>(x) + s * m1 * m1.transpose());
  }
  template <int d>
  double flip_eigenvalue(int i, int j, const Vec<d>& x) const {
    return s * psi<d>(x) * Mips{}.flip_eigenvalue<d>(i, j, x);
  }
  template <int d>
  double twist_eigenvalue(int i, int j, const Vec<d>& x) const {
    return s * psi<d>(x) * Mips{}.twist_eigenvalue<d>(i, j, x);
  }
};

/// BCQN's "conf" energy (2D only): Ψ = (σ₀/σ₁)², σ₀ ≥ σ₁ > 0; minimum 1 at similarities.
///
/// **Not smooth at σ₀ = σ₁** (its own minimum set): it is not a symmetric function of σ, so the
/// gradient jumps there and the flip eigenvalue 2σ₀(σ₀+σ₁)/(σ₁³(σ₀−σ₁)) is unbounded. The flip
/// denominator is therefore guarded, σ₀ − σ₁ ≥ 1e-6 σ₀, which keeps Hessians finite (and very
/// stiff) near conformal maps; derivatives are only meaningful away from σ₀ = σ₁.
struct Conformal {
  static constexpr bool kNeedsPositiveDeterminant = true;
  static constexpr double kFlipGuard = 1e-6;

  template <int d>
    requires(d == 2)
  double psi(const Vec<d>& s) const {
    const double r = s[0] / s[1];
    return r * r;
  }
  template <int d>
    requires(d == 2)
  Vec<2> dpsi(const Vec<d>& s) const {
    const double a = s[0], b = s[1];
    return Vec<2>(2.0 * a / (b * b), -2.0 * a * a / (b * b * b));
  }
  template <int d>
    requires(d == 2)
  Mat<2> d2psi(const Vec<d>& s) const {
    const double a = s[0], b = s[1], b2 = b * b;
    Mat<2> H;
    H(0, 0) = 2.0 / b2;
    H(1, 1) = 6.0 * a * a / (b2 * b2);
    H(0, 1) = H(1, 0) = -4.0 * a / (b2 * b);
    return H;
  }
  /// 2σ₀(σ₀ + σ₁)/(σ₁³ (σ₀ − σ₁)), with σ₀ − σ₁ ≥ 1e-6 σ₀.
  template <int d>
    requires(d == 2)
  double flip_eigenvalue(int, int, const Vec<d>& s) const {
    const double a = s[0], b = s[1];
    return 2.0 * a * (a + b) / (b * b * b * std::max(a - b, kFlipGuard * a));
  }
  /// 2σ₀(σ₁ − σ₀)/(σ₁³ (σ₀ + σ₁)) ≤ 0.
  template <int d>
    requires(d == 2)
  double twist_eigenvalue(int, int, const Vec<d>& s) const {
    const double a = s[0], b = s[1];
    return 2.0 * a * (b - a) / (b * b * b * (a + b));
  }
};

}  // namespace dd_opt::isotropic
