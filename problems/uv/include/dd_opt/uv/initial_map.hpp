#pragma once
/// @file
/// Locally injective starting maps: harmonic maps of a disk onto a circle.

#include <dd_opt/core/types.hpp>
#include <dd_opt/mesh/mesh.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace dd_opt::uv {

enum class InitialWeights {
  kCotan,    ///< cotangent (harmonic) weights
  kUniform,  ///< uniform graph weights (Tutte): bijective onto the convex circle
};

inline const char* to_string(InitialWeights w) { return w == InitialWeights::kCotan ? "cotan" : "uniform"; }

struct InitialMap {
  Eigen::MatrixXd uv;  ///< n × 2
  InitialWeights weights = InitialWeights::kCotan;
  Index cotan_flipped = 0;  ///< faces the cotan map flipped (0 when it was used)
};

/// The boundary loop `boundary` is mapped to a circle of radius √(Σ areas / π) (the disk's area is
/// the surface's), vertices placed by cumulative 3D arc length; interior vertices solve the
/// Laplace equation, each coordinate separately (one sparse Cholesky factorization). The cotan map
/// is tried first; if any face is flipped (non-positive UV area) the uniform-weight (Tutte) map
/// is used instead. The circle is traversed so that faces come out positively oriented
/// (counter-clockwise in UV).
/// @param weights `kCotan` to try cotan first (the default), `kUniform` to go straight to Tutte.
/// @throws std::runtime_error if the Laplace system cannot be factorized or the Tutte map still
///         has a flipped face (only possible for degenerate input).
InitialMap harmonic_initial_map(const mesh::SurfaceMesh& mesh, const std::vector<Index>& boundary,
                                InitialWeights weights = InitialWeights::kCotan);

}  // namespace dd_opt::uv
