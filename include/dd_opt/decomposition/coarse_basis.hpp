#pragma once
/// @file
/// Near-kernel vectors for a coarse level (`DecomposedInverseOptions::coarse_basis`): the
/// motions of a cloud of points, as DOF vectors in node-major order (node v's coordinate c at
/// row v·d + c).

#include "dd_opt/core/types.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace dd_opt {

enum class MotionSpace {
  kRigid,   ///< d translations and the rotations (1 in 2D, 3 in 3D), linearized
  kAffine,  ///< d translations and the d² linear maps x ↦ A x
};

/// The motions of the n points `points` (n × d, d = 2 or 3) as the columns of a (n·d) × k matrix:
/// first the d translations, then (kRigid) the linearized rotations ω × x or (kAffine) the
/// linear maps, one per matrix entry A(r, c) in row-major order. The points are centred on their
/// mean and scaled by their largest coordinate distance from it, so every column has entries of
/// order one (a well-conditioned ZᵀHZ whatever the units).
/// @throws std::invalid_argument for d other than 2 or 3, or non-finite points.
inline Eigen::MatrixXd motion_basis(const Eigen::MatrixXd& points, MotionSpace space) {
  const Index n = points.rows();
  const int d = static_cast<int>(points.cols());
  if (d != 2 && d != 3)
    throw std::invalid_argument("motion_basis: points must have 2 or 3 columns, got " + std::to_string(d));
  if (!points.allFinite()) throw std::invalid_argument("motion_basis: the points are not finite");
  const Eigen::RowVectorXd centre = n > 0 ? Eigen::RowVectorXd(points.colwise().mean()) : Eigen::RowVectorXd::Zero(d);
  const double scale = n > 0 ? std::max(1e-300, (points.rowwise() - centre).cwiseAbs().maxCoeff()) : 1.0;
  const int rotations = d == 2 ? 1 : 3;
  const int columns = d + (space == MotionSpace::kRigid ? rotations : d * d);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n * d, columns);
  for (Index v = 0; v < n; ++v) {
    const Eigen::RowVectorXd p = (points.row(v) - centre) / scale;
    for (int c = 0; c < d; ++c) B(v * d + c, c) = 1.0;
    if (space == MotionSpace::kAffine) {
      for (int r = 0; r < d; ++r)
        for (int c = 0; c < d; ++c) B(v * d + r, d + r * d + c) = p[c];
    } else if (d == 2) {
      B(v * d, 2) = -p[1];
      B(v * d + 1, 2) = p[0];
    } else {
      // ω = e_k: ω × p.
      B(v * d + 1, 3) = -p[2];
      B(v * d + 2, 3) = p[1];
      B(v * d + 0, 4) = p[2];
      B(v * d + 2, 4) = -p[0];
      B(v * d + 0, 5) = -p[1];
      B(v * d + 1, 5) = p[0];
    }
  }
  return B;
}

}  // namespace dd_opt
