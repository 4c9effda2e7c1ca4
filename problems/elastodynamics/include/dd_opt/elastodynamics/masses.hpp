#pragma once
/// @file
/// Lumped (diagonal) masses of a simplicial rest mesh, the inertia of every time step.

#include <Eigen/Core>

namespace dd_opt::elastodynamics {

/// Lumped masses: barycentric ρ|Vₑ|/4 per tet corner in 3D; circumcentric Voronoi areas (with
/// the ½, ¼, ¼ split for obtuse triangles) times ρ in 2D. `rest` is n × d, `elements` m × (d+1).
/// Each node's mass is a sum of per-element shares, so the masses of a subset of the elements
/// (a subdomain's own) add up, over a partition of the elements, to the global ones.
Eigen::VectorXd lumped_masses(const Eigen::MatrixXd& rest, const Eigen::MatrixXi& elements, double density);

}  // namespace dd_opt::elastodynamics
