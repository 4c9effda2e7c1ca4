#pragma once
// Shared helpers of the isotropic tests: random rotations and deformation gradients, and a
// single-element SimplexEnergy whose local DOFs realise a prescribed F.

#include "dd_opt/isotropic/isotropic.hpp"

#include <Eigen/Geometry>

#include <random>
#include <vector>

namespace iso_test {

using namespace dd_opt::isotropic;

struct Rng {
  std::mt19937_64 gen;
  explicit Rng(unsigned long long seed = 12345) : gen(seed) {}
  double uniform(double a = -1.0, double b = 1.0) { return std::uniform_real_distribution<double>(a, b)(gen); }
  template <int d>
  Mat<d> matrix(double a = -1.0, double b = 1.0) {
    Mat<d> M;
    for (int i = 0; i < d * d; ++i) M(i) = uniform(a, b);
    return M;
  }
  template <int d>
  Mat<d> rotation() {
    if constexpr (d == 2) {
      return Eigen::Rotation2Dd(uniform(-3.14159, 3.14159)).toRotationMatrix();
    } else {
      Eigen::Quaterniond q(uniform(), uniform(), uniform(), uniform());
      while (q.norm() < 1e-3) q = Eigen::Quaterniond(uniform(), uniform(), uniform(), uniform());
      return q.normalized().toRotationMatrix();
    }
  }
  /// R₁ diag(s) R₂ with random rotations.
  template <int d>
  Mat<d> with_singular_values(const Vec<d>& s) {
    return rotation<d>() * s.asDiagonal() * rotation<d>();
  }
};

/// A single-element energy on a random well-shaped rest simplex, and local DOFs with a given F.
template <class Model, int d>
struct OneElement {
  SimplexEnergy<Model, d> energy;
  Mat<d> Dm;
  Vec<d> origin;

  static OneElement make(const Model& model, Rng& rng) {
    Mat<d> Dm = Mat<d>::Identity() + 0.3 * rng.matrix<d>();
    if (Dm.determinant() < 0.0) Dm.col(0) *= -1.0;
    std::vector<std::array<dd_opt::Index, d + 1>> simplices(1);
    for (int a = 0; a <= d; ++a) simplices[0][a] = a;
    SimplexEnergy<Model, d> energy(simplices, std::vector<Mat<d>>{Dm}, std::vector<double>{0.7}, model);
    Vec<d> origin;
    for (int k = 0; k < d; ++k) origin[k] = rng.uniform();
    return OneElement{std::move(energy), Dm, origin};
  }
  /// Local DOFs x with F(x) = F.
  typename SimplexEnergy<Model, d>::ElementVector dofs(const Mat<d>& F) const {
    typename SimplexEnergy<Model, d>::ElementVector x;
    x.template head<d>() = origin;
    const Mat<d> Ds = F * Dm;
    for (int k = 0; k < d; ++k) x.template segment<d>((k + 1) * d) = origin + Ds.col(k);
    return x;
  }
};

}  // namespace iso_test
