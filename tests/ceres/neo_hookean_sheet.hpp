#pragma once
// A 2D triangle sheet with a compressible neo-Hookean energy, written for the Ceres reference
// check. Per triangle (rest area A, rest edge matrix Dm, F = Ds Dm⁻¹, J = det F):
//
//     A · ψ(F),   ψ = μ/2 (‖F‖² − 2) − μ log J + λ/2 (log J)²,   +∞ for J ≤ 0.
//
// dd_opt side: hand-written first Piola stress and its derivative, chained through the constant
// 4×6 map x ↦ vec(F); the 6×6 element Hessian is made PSD by dd_opt::project_psd (eigenvalues
// clamped at zero).

#include "dd_opt/diff/psd_projection.hpp"
#include "dd_opt/energy/element_energy.hpp"
#include "dd_opt/energy/nodal_quadratic.hpp"

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace ceres_check {
using dd_opt::Index;

/// The stress-free sheet: an nx × ny grid of spacing h, each square split into two triangles
/// (diagonals alternating), the top row pinned.
struct SheetMesh {
  int nx, ny;
  double h;
  Eigen::VectorXd rest;                      // node-major, 2 per node
  std::vector<std::array<Index, 3>> triangles;

  SheetMesh(int nx_, int ny_, double h_) : nx(nx_), ny(ny_), h(h_) {
    rest.resize(2 * nx * ny);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        rest[2 * node(i, j)] = i * h;
        rest[2 * node(i, j) + 1] = j * h;
      }
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        const Index a = node(i, j), b = node(i + 1, j), c = node(i + 1, j + 1), d = node(i, j + 1);
        if ((i + j) % 2 == 0) {
          triangles.push_back({a, b, c});
          triangles.push_back({a, c, d});
        } else {
          triangles.push_back({a, b, d});
          triangles.push_back({b, c, d});
        }
      }
  }
  Index num_nodes() const { return nx * ny; }
  Index node(int i, int j) const { return j * nx + i; }
  bool pinned(Index v) const { return v / nx == ny - 1; }
  std::vector<std::uint8_t> fixed_mask() const {
    std::vector<std::uint8_t> mask(2 * num_nodes(), 0);
    for (Index v = 0; v < num_nodes(); ++v)
      if (pinned(v)) mask[2 * v] = mask[2 * v + 1] = 1;
    return mask;
  }
  /// Targets of the per-node pull: the rest positions shifted by (dx, dy).
  Eigen::VectorXd shifted(double dx, double dy) const {
    Eigen::VectorXd t = rest;
    for (Index v = 0; v < num_nodes(); ++v) {
      t[2 * v] += dx;
      t[2 * v + 1] += dy;
    }
    return t;
  }
};

/// The dd_opt element energy.
class NeoHookeanTriangles {
 public:
  static constexpr int kNodes = 3;
  static constexpr int kDofsPerNode = 2;
  using Vec6 = dd_opt::LocalVector<3, 2>;
  using Mat6 = dd_opt::LocalMatrix<3, 2>;

  NeoHookeanTriangles(const SheetMesh& mesh, double mu, double lambda) : mu_(mu), lambda_(lambda) {
    for (const auto& t : mesh.triangles) {
      Eigen::Matrix2d Dm;
      for (int c = 0; c < 2; ++c) Dm.col(c) = mesh.rest.segment<2>(2 * t[c + 1]) - mesh.rest.segment<2>(2 * t[0]);
      tris_.push_back(t);
      area_.push_back(0.5 * std::abs(Dm.determinant()));
      // vec(F) = D x: column i is vec(dDs_i Dm⁻¹) for the unit change of local DOF i.
      const Eigen::Matrix2d Dm_inv = Dm.inverse();
      Eigen::Matrix<double, 4, 6> D;
      for (int i = 0; i < 6; ++i) {
        Eigen::Matrix2d dDs = Eigen::Matrix2d::Zero();
        const int a = i / 2, k = i % 2;
        if (a == 0) dDs.row(k).setConstant(-1.0);
        else dDs(k, a - 1) = 1.0;
        const Eigen::Matrix2d dF = dDs * Dm_inv;
        D.col(i) = Eigen::Map<const Eigen::Vector4d>(dF.data());
      }
      D_.push_back(D);
    }
  }

  Index num_elements() const { return static_cast<Index>(tris_.size()); }
  std::array<Index, 3> element_nodes(Index e) const { return tris_[e]; }

  double eval(Index e, const Vec6& x, Vec6* g, Mat6* H) const {
    Eigen::Vector4d P;
    Eigen::Matrix4d C;
    const double psi = stress(e, x, g ? &P : nullptr, H ? &C : nullptr);
    if (!std::isfinite(psi)) return psi;
    if (g) *g = area_[e] * D_[e].transpose() * P;
    if (H) {
      const Mat6 He = area_[e] * D_[e].transpose() * C * D_[e];
      Mat6 projected = He;
      dd_opt::project_psd(projected);
      *H = projected;
    }
    return area_[e] * psi;
  }

  void exact_hessian(Index e, const Vec6& x, Mat6& H) const {
    Eigen::Vector4d P;
    Eigen::Matrix4d C;
    stress(e, x, &P, &C);
    H = area_[e] * D_[e].transpose() * C * D_[e];
  }

 private:
  /// ψ(F); P = vec(∂ψ/∂F) and C = ∂ vec(P) / ∂ vec(F) when asked for.
  double stress(Index e, const Vec6& x, Eigen::Vector4d* P, Eigen::Matrix4d* C) const {
    const Eigen::Vector4d f = D_[e] * x;
    const Eigen::Matrix2d F = Eigen::Map<const Eigen::Matrix2d>(f.data());
    const double J = F.determinant();
    if (!(J > 0.0)) return std::numeric_limits<double>::infinity();
    const double logJ = std::log(J);
    const Eigen::Matrix2d FinvT = F.inverse().transpose();
    if (P) {
      const Eigen::Matrix2d Pm = mu_ * F + (lambda_ * logJ - mu_) * FinvT;
      *P = Eigen::Map<const Eigen::Vector4d>(Pm.data());
    }
    if (C) {
      // dP = μ dF + (μ − λ log J) F⁻ᵀ dFᵀ F⁻ᵀ + λ tr(F⁻¹ dF) F⁻ᵀ
      for (int j = 0; j < 4; ++j) {
        Eigen::Matrix2d dF = Eigen::Matrix2d::Zero();
        dF(j % 2, j / 2) = 1.0;
        const Eigen::Matrix2d dP = mu_ * dF + (mu_ - lambda_ * logJ) * FinvT * dF.transpose() * FinvT +
                                   lambda_ * (FinvT.transpose() * dF).trace() * FinvT;
        C->col(j) = Eigen::Map<const Eigen::Vector4d>(dP.data());
      }
    }
    return 0.5 * mu_ * (F.squaredNorm() - 2.0) - mu_ * logJ + 0.5 * lambda_ * logJ * logJ;
  }

  double mu_, lambda_;
  std::vector<std::array<Index, 3>> tris_;
  std::vector<double> area_;
  std::vector<Eigen::Matrix<double, 4, 6>> D_;
};

}  // namespace ceres_check
