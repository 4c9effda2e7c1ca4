#pragma once
/// @file
/// Simplicial energies Σ_e w_e Ψ(F_e) from a density Ψ written once for automatic
/// differentiation: `make_auto_simplex_energy(V, T, density)` is a `dd_opt::AutoElementEnergy`
/// whose variables are the entries of each element's deformation gradient F = D_s D_m⁻¹
/// (column-major), so derivatives are taken with respect to d² variables and the PSD projection
/// acts on ∂²Ψ/∂F², as `SimplexEnergy`'s analytic projection does.
///
/// ```cpp
/// auto neo_hookean = [mu, lambda](const auto& F) {       // Eigen::Matrix<T, 3, 3>
///   const auto J = F.determinant();
///   return 0.5 * mu * (F.squaredNorm() - 3.0) - mu * log(J) + 0.5 * lambda * log(J) * log(J);
/// };
/// auto energy = dd_opt::isotropic::make_auto_simplex_energy<3>(V, T, neo_hookean);
/// ```
///
/// The weight w_e is the rest measure |det D_m| / d! (F = I at rest either way). The density is
/// called with an `Eigen::Matrix<T, d, d>` for `T = double` and the dual types of
/// `dd_opt/diff/dual.hpp`; a non-finite value marks a state outside the domain.

#include "dd_opt/core/types.hpp"
#include "dd_opt/diff/dual.hpp"
#include "dd_opt/diff/auto_element_energy.hpp"

#include <Eigen/Core>
#include <Eigen/LU>

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace dd_opt::isotropic {

/// The value function of `make_auto_simplex_energy`: w_e Ψ(F) with F unpacked from u = vec(F).
template <int d, class Density>
struct WeightedDensity {
  Density density;
  std::vector<double> weights;

  template <class T>
  T value(const Eigen::Matrix<T, d * d, 1>& u, Index e) const {
    const Eigen::Matrix<T, d, d> F = Eigen::Map<const Eigen::Matrix<T, d, d>>(u.data());
    return weights[static_cast<std::size_t>(e)] * T(density(F));
  }
};

template <int d, class Density>
using AutoSimplexEnergy = AutoElementEnergy<d + 1, d, WeightedDensity<d, Density>, d * d>;

/// Σ_e |rest measure_e| Ψ(F_e) over the simplices of a rest mesh (`rest_vertices` n×d,
/// `simplices` m×(d+1)).
/// @throws std::invalid_argument for wrong shapes, indices out of range, or a degenerate or
///         non-finite rest element (naming the element).
template <int d, class Density>
AutoSimplexEnergy<d, Density> make_auto_simplex_energy(const Eigen::MatrixXd& rest_vertices,
                                                       const Eigen::MatrixXi& simplices, Density density,
                                                       AutoEnergyOptions options = {}) {
  static_assert(d == 2 || d == 3, "simplices are triangles (d = 2) or tetrahedra (d = 3)");
  if (rest_vertices.cols() != d || simplices.cols() != d + 1)
    throw std::invalid_argument("make_auto_simplex_energy: need " + std::to_string(d) + " vertex columns and " +
                                std::to_string(d + 1) + " simplex columns, got " +
                                std::to_string(rest_vertices.cols()) + " and " + std::to_string(simplices.cols()));
  using Map = Eigen::Matrix<double, d * d, (d + 1) * d>;
  const Index m = static_cast<Index>(simplices.rows());
  std::vector<std::array<Index, d + 1>> elements(static_cast<std::size_t>(m));
  std::vector<Map> maps(static_cast<std::size_t>(m));
  std::vector<double> weights(static_cast<std::size_t>(m));
  const double factorial = d == 2 ? 2.0 : 6.0;
  for (Index e = 0; e < m; ++e) {
    Eigen::Matrix<double, d, d> Dm;
    for (int a = 0; a <= d; ++a) {
      const Index v = simplices(e, a);
      if (v < 0 || v >= rest_vertices.rows())
        throw std::invalid_argument("make_auto_simplex_energy: element " + std::to_string(e) + " has vertex index " +
                                    std::to_string(v) + " out of range");
      elements[static_cast<std::size_t>(e)][static_cast<std::size_t>(a)] = v;
    }
    for (int j = 0; j < d; ++j) Dm.col(j) = (rest_vertices.row(simplices(e, j + 1)) - rest_vertices.row(simplices(e, 0))).transpose();
    const double det = Dm.determinant();
    if (!std::isfinite(det) || det == 0.0)
      throw std::invalid_argument("make_auto_simplex_energy: element " + std::to_string(e) +
                                  " is degenerate or not finite at rest");
    const Eigen::Matrix<double, d, d> G = Dm.inverse();  // F(r, c) = Σ_j (x_{j+1} − x_0)_r G(j, c)
    Map& A = maps[static_cast<std::size_t>(e)];
    A.setZero();
    for (int c = 0; c < d; ++c)
      for (int r = 0; r < d; ++r)
        for (int j = 0; j < d; ++j) {
          A(r + d * c, (j + 1) * d + r) += G(j, c);
          A(r + d * c, r) -= G(j, c);
        }
    weights[static_cast<std::size_t>(e)] = std::abs(det) / factorial;
  }
  return {std::move(elements), std::move(maps), WeightedDensity<d, Density>{std::move(density), std::move(weights)},
          options};
}

/// σ₁ + σ₂ + σ₃ of a 3×3 F in the signed convention (σ₃ < 0 when det F < 0), for densities
/// written for automatic differentiation: the sum is the largest root of
/// s⁴ − 2I₁s² − 8Js + I₁² − 4I₂ = 0 (I₁ = ‖F‖², I₂ = ‖cof F‖², J = det F), found by Newton's
/// method on values from above, where the quartic is convex and increasing, then polished by two
/// Newton steps in T, which make its first and second derivatives exact. Not differentiable
/// where that root is double (σ₂ = −σ₃, an inverted element's twist singularity).
template <class T>
T signed_singular_value_sum(const Eigen::Matrix<T, 3, 3>& F) {
  const Eigen::Matrix<T, 3, 3> C = F.transpose() * F;
  const T I1 = C.trace();
  const T I2 = 0.5 * (I1 * I1 - C.squaredNorm());
  const T J = F.determinant();
  auto f = [&](const T& s) { return T(((s * s - 2.0 * I1) * s - 8.0 * J) * s + I1 * I1 - 4.0 * I2); };
  auto df = [&](const T& s) { return T((4.0 * s * s - 4.0 * I1) * s - 8.0 * J); };
  const double i1 = value_of(I1), i2 = value_of(I2), j = value_of(J);
  double s = std::sqrt(3.0 * i1);  // ≥ Σ|σᵢ| ≥ the largest root
  for (int k = 0; k < 100; ++k) {
    const double step = (((s * s - 2.0 * i1) * s - 8.0 * j) * s + i1 * i1 - 4.0 * i2) / ((4.0 * s * s - 4.0 * i1) * s - 8.0 * j);
    if (!std::isfinite(step)) break;
    s -= step;
    if (std::abs(step) <= 1e-15 * std::abs(s)) break;
  }
  T root(s);
  for (int k = 0; k < 2; ++k) root -= f(root) / df(root);
  return root;
}

}  // namespace dd_opt::isotropic
